"""A controller's design parameters are ``auto`` or a number (issue 12, "parameters as data").

``auto`` resolves as the 0.0 sentinel did (the family's tuned default at u0 = 1.5 m/s, else the
value derived from the decoupled model at u0); an explicit number is used as given, 0 included;
anything else is refused with the parameter's name. Each loop reports the value in effect and
where it came from (``in_effect``), as the node's /diagnostics and log do.
"""
import math

import pytest

from auv_adrc_controller.loops import default_design
from auv_adrc_controller.nodes.loop_base import describe
from auv_adrc_controller.runtime import build_loop, in_effect, loop_parameters, tuned_overrides
from auv_msgs_py.param_table import flatten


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
