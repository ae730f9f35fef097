"""A controller's design parameters are ``auto`` or a number (issue 12, "parameters as data").

``auto`` resolves as the 0.0 sentinel did (the family's tuned default at u0 = 1.5 m/s, else the
value derived from the decoupled model at u0); an explicit number is used as given, 0 included;
anything else, and a number outside the parameter's range (a typo, a sign error), is refused
with the parameter's name. Each loop reports the value in effect and
where it came from (``in_effect``), as the node's /diagnostics and log do.
"""
import math

from hypothesis import given, settings, strategies as st
import pytest

from auv_adrc_controller.loops import default_design
from auv_adrc_controller.nodes.loop_base import describe
from auv_adrc_controller.runtime import (build_loop, DESIGN_RANGES, FAMILIES, in_effect,
                                         loop_parameters, tuned_overrides)
from auv_msgs_py.param_table import check_value, flatten


def test_auto_takes_the_tuned_value_else_the_derived_one():
    tuned = tuned_overrides('adrc_improved', 'depth')
    derived = flatten(default_design('depth'))
    for values in ({}, {'omega_c': 'auto', 'td_h0': 'auto', 'pid.kd_theta': 'auto'}):
        eff = in_effect(build_loop('depth', values))
        assert eff['omega_c'] == (tuned['omega_c'], 'tuned')        # 0.2335, not 0.254
        assert eff['omega_o_pitch'] == (tuned['omega_o_pitch'], 'tuned')
        assert eff['td_h0'] == (derived['td_h0'], 'derived')        # not among the tuned keys
        assert eff['pid.kd_theta'] == (derived['pid.kd_theta'], 'derived')  # not this family's
    # the tuning ran at u0 = 1.5: at another u0 auto is the value derived there
    eff = in_effect(build_loop('depth', {'u0': 1.2, 'omega_c': 'auto'}))
    assert eff['omega_c'] == (default_design('depth', 1.2)['omega_c'], 'derived')
    # tuned=False: derived everywhere
    eff = in_effect(build_loop('depth', {}, tuned=False))
    assert eff['omega_c'] == (derived['omega_c'], 'derived')
    assert {src for _, src in eff.values()} == {'derived'}


def test_every_declared_design_parameter_is_reported():
    for kind in ('speed', 'depth', 'heading'):
        auto = [row[0] for row in loop_parameters(kind) if row[1] == 'auto']
        assert auto and list(in_effect(build_loop(kind, {}))) == auto
    # speed has no fin-like rate limit: auto is "none", reported so
    assert in_effect(build_loop('speed', {}))['rate_limit'] == (None, 'derived')


def test_an_explicit_zero_is_used_as_given():
    loop = build_loop('depth', {'controller': 'pid', 'pid.kd_theta': 0.0})
    assert loop.core.inner.kd == 0.0                       # the PID block runs without D
    assert in_effect(loop)['pid.kd_theta'] == (0.0, 'set')
    # the family's other tuned gains stay in place
    assert in_effect(loop)['pid.kp_theta'] == (tuned_overrides('pid', 'depth')['pid.kp_theta'],
                                                'tuned')
    assert 'set: pid.kd_theta=0;' in describe(loop)
    # an integer is a number (-p x:=1 reaches rclpy as an INTEGER)
    loop = build_loop('speed', {'omega_o': 3})
    assert loop.design['omega_o'] == 3.0 and in_effect(loop)['omega_o'] == (3.0, 'set')
    # a zero a block cannot take is refused by the block, with the parameter's name
    with pytest.raises(ValueError, match='omega_c'):
        build_loop('depth', {'omega_c': 0.0})


@pytest.mark.parametrize('bad', ['fast', 'Auto', '', True, None, math.nan, -math.inf, [1.0]])
def test_anything_but_auto_or_a_finite_number_is_refused_by_name(bad):
    with pytest.raises(ValueError) as err:
        build_loop('depth', {'controller': 'pid', 'pid.kd_theta': bad})
    assert str(err.value).startswith('pid.kd_theta: ')
    assert 'auto or a finite number' in str(err.value)


def test_describe_groups_the_values_in_effect_by_source():
    """The start-up / reconfigured log line: the same values as in_effect."""
    loop = build_loop('speed', {'omega_o': 3.0})
    text = describe(loop)
    assert text.startswith('set: omega_o=3; tuned: omega_c=')
    for name, (value, src) in in_effect(loop).items():
        shown = 'none' if value is None else f'{value:.6g}'
        section = text[text.index(f'{src}: '):]
        assert f'{name}={shown}' in section.split(';')[0], (name, text)


# ---- ranges (issue 12: "today the gains have none") -------------------------------------------
def test_every_design_parameter_has_a_unit_and_a_range_on_its_declaration():
    for kind in ('speed', 'depth', 'heading'):
        rows = {row[0]: row for row in loop_parameters(kind) if row[1] == 'auto'}
        assert set(rows) == set(DESIGN_RANGES[kind]), kind     # no row without a range
        for name, (unit, low, high) in DESIGN_RANGES[kind].items():
            assert rows[name][3:5] == (low, high) and low < high
            assert rows[name][2].startswith(f'{name} [{unit}]: ')
            assert f'or a number in [{low:g}, {high:g}]' in rows[name][2]


@settings(max_examples=40, deadline=None)
@given(st.floats(0.3, 2.5))
def test_the_derived_and_the_tuned_values_are_inside_their_ranges(u0):
    """The ranges refuse typos and sign errors, never a value the project itself derives."""
    for kind in ('speed', 'depth', 'heading'):
        for key, value in flatten(default_design(kind, u0)).items():
            if key in DESIGN_RANGES[kind] and isinstance(value, float):
                _, low, high = DESIGN_RANGES[kind][key]
                assert low <= value <= high, (kind, key, u0, value)
        for family in FAMILIES:
            for key, value in tuned_overrides(family, kind).items():
                if key in DESIGN_RANGES[kind]:
                    _, low, high = DESIGN_RANGES[kind][key]
                    assert low <= value <= high, (family, kind, key, value)


@pytest.mark.parametrize('kind, name, value, message', [
    ('depth', 'omega_c', 150.0, 'omega_c: 150 is outside the allowed range [0.001, 100] rad/s'),
    ('depth', 'omega_o_pitch', 0.0, 'omega_o_pitch: 0 is outside the allowed range [0.001, 100] '
     'rad/s'),
    ('heading', 'b0', 1.59, 'b0: 1.59 is outside the allowed range [-100, -1e-06] '
     '(rad/s^2)/rad'),                                    # the sign of the rudder's effect
    ('depth', 'u_max', 2.0, 'u_max: 2 is outside the allowed range [0.001, 1.5708] rad'),
    ('speed', 'b0', -0.0015, 'b0: -0.0015 is outside the allowed range [1e-06, 1] '
     '(m/s^2)/(rad/s)'),
    ('depth', 'pid.kd_theta', -1, 'pid.kd_theta: -1 is outside the allowed range [0, 1000] s'),
])
def test_a_number_outside_its_range_is_refused_by_the_node_and_the_command_line(
        kind, name, value, message):
    with pytest.raises(ValueError) as err:          # the node's check (build_loop)
        build_loop(kind, {name: value})
    assert str(err.value) == message
    row = next(r for r in loop_parameters(kind) if r[0] == name)
    assert f'{name}: {check_value(row, value)[1]}' == message   # --set, --dry-run, scenarios
