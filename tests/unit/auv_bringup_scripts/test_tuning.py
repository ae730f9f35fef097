"""Fair tuning: the procedure lowers the cost from its start point; the committed file builds."""
import math

import pytest

from auv_bringup_scripts.sim import tuning
from auv_adrc_controller.runtime import build_loop, loop_parameters

SHORT_HEADING = {'name': 'tune_heading_short', 'duration': 25.0,
                 'initial': {'depth': 5.0, 'speed': 1.5},
                 'setpoints': [{'t': 0.0, 'speed': 1.5, 'depth': 5.0, 'heading_deg': 30.0}]}


@pytest.mark.parametrize('family', ['adrc_improved', 'pid'])
def test_tuning_improves_cost_from_start(family):
    r = tuning.tune_loop(family, 'heading', budget=15, scenario=SHORT_HEADING)
    assert r['evaluations'] <= 15 + 2
    assert math.isfinite(r['start_cost']) and r['start_cost'] < 1e6
    assert r['cost'] < r['start_cost']
    # the tuned values are valid loop parameters and build
    values = {**tuning.FAMILIES[family], **r['values']}
    build_loop('heading', values)


def test_cost_penalises_unstable_run():
    class R:
        stable = False
    assert tuning.cost(R(), 'depth')[0] == 1e6


def test_committed_tuned_gains_load_and_build():
    doc = tuning.load_tuned()
    assert set(doc) == set(tuning.FAMILIES)
    for family, loops in doc.items():
        assert set(loops) == {'speed', 'depth', 'heading'}
        for kind in loops:
            values = tuning.tuned_overrides(family, kind)
            names = {s[0] for s in loop_parameters(kind)}
            assert set(values) <= names, set(values) - names
            for k, v in tuning.FAMILIES[family].items():
                assert values[k] == v
            loop = build_loop(kind, values)
            assert loop.controller == tuning.FAMILIES[family]['controller']
            if family.startswith('adrc') or family == 'ladrc':
                td = (loop.outer if kind == 'depth' else loop.core).td
                assert type(td).__name__ == {'adrc_improved': 'ImprovedTD', 'adrc_fhan': 'FhanTD',
                                             'ladrc': 'LinearTD', 'adrc_rate': 'ImprovedTD'}[family]


def test_tuned_overrides_refuses_unknown_family():
    with pytest.raises(ValueError, match='unknown family'):
        tuning.tuned_overrides('lqr', 'depth')


def test_tuning_conditions_reach_the_compiled_loop_and_match_python():
    """Each tuning condition's noise, seed, mismatch and current reach the runs on the compiled
    backend, and a run costs the same on both backends."""
    env = tuning.TUNING_CONDITIONS[1]
    scn = tuning.tuning_scenario('heading', SHORT_HEADING, env)
    assert scn.noise == env['noise'] and scn.seed == env['seed'] and scn.mismatch == 1.25
    assert scn.current['east'] == -0.2 and scn.current['gm_sigma'] == 0.03
    ov = {k: dict(tuning.FAMILIES['adrc_improved']) for k in ('speed', 'depth', 'heading')}
    J = {b: tuning.cost(tuning.run_scenario(scn, ov, b), 'heading')[0]
         for b in ('compiled', 'python')}
    assert J['compiled'] == pytest.approx(J['python'], rel=1e-9, abs=1e-9)
    quiet = tuning.cost(tuning.run_scenario(tuning.tuning_scenario('heading', SHORT_HEADING),
                                            ov, 'compiled'), 'heading')[0]
    assert abs(J['compiled'] - quiet) > 1e-3 * quiet        # the conditions changed the cost
    r = tuning.tune_loop('adrc_improved', 'heading', budget=6, scenario=SHORT_HEADING,
                         environments=tuning.TUNING_CONDITIONS, backend='compiled',
                         weights=tuning.TRACKING_WEIGHTS, ratio=tuning.OBSERVER_RATIO)
    assert r['evaluations'] >= 6 and r['cost'] <= r['start_cost'] < 1e6


def test_travel_above_the_budget_is_charged():
    """The same candidate costs BUDGET_PENALTY more per unit of excess travel above a budget
    of half its travel, and the same below a budget of twice it."""
    kw = dict(budget=1, scenario=SHORT_HEADING, weights=tuning.TRACKING_WEIGHTS)
    free = tuning.tune_loop('adrc_improved', 'heading', **kw)
    tv = free['start_parts']['tv']
    tight = tuning.tune_loop('adrc_improved', 'heading', travel_budget=tv / 2, **kw)
    loose = tuning.tune_loop('adrc_improved', 'heading', travel_budget=2 * tv, **kw)
    assert tight['start_cost'] == pytest.approx(free['start_cost'] * (1 + tuning.BUDGET_PENALTY))
    assert loose['start_cost'] == free['start_cost']


def test_start_check_rejects_a_pitch_loop_that_cannot_hold_the_surface():
    """A depth candidate whose pitch observer is too slow for the surface (the loops module's
    surface rule) fails the start and costs 1e6 with the start check; the tuned gains pass."""
    from auv_bringup_scripts import sim
    ov = {k: dict(tuning.FAMILIES['adrc_improved']) for k in ('speed', 'depth', 'heading')}
    start = sim.scenario_from_dict({**tuning.START_SCENARIO, 'seed': tuning.START_SEEDS[0]})
    assert tuning.starts_level(tuning.run_scenario(start, ov))
    wc = tuning.tuned_overrides('adrc_improved', 'depth')['omega_c_pitch']
    slow = {**ov, 'depth': {**ov['depth'], 'omega_o_pitch': 1.1 * wc}}
    assert not tuning.starts_level(tuning.run_scenario(start, slow))
    short = {'name': 'tune_depth_short', 'duration': 20.0, 'initial': {'depth': 2.0, 'speed': 1.5},
             'setpoints': [{'t': 0.0, 'speed': 1.5, 'depth': 4.0, 'heading_deg': 0.0}]}
    slow_only = dict(budget=1, scenario=short, ratio=(1.1, 1.1))   # omega_o = 1.1 omega_c
    assert tuning.tune_loop('adrc_improved', 'depth', **slow_only)['start_cost'] < 1e6
    r = tuning.tune_loop('adrc_improved', 'depth', start_check=True, **slow_only)
    assert r['start_cost'] == 1e6 and r['start_parts']['starts_level'] is False


def test_tuning_backend_is_explicit(tmp_path, capsys):
    with pytest.raises(SystemExit):
        tuning.main(['--out', str(tmp_path / 'x.yaml'), '--backend', 'fast'])
    assert 'invalid choice' in capsys.readouterr().err


def test_the_tuning_conditions_are_recorded_as_data(tmp_path):
    """tuned_gains.yaml says what the gains were tuned in (issues 12 and 13); build_loop reads
    its u0."""
    from auv_adrc_controller.runtime import DEFAULT_U0, tuned_conditions
    shipped = tuned_conditions()
    budget = shipped.pop('actuator_budget')
    expected = tuning.conditions_of(tuning.DEFAULT_BUDGET, tuning.DEFAULT_BACKEND,
                                    {k: {'parts': {'tv': v['travel']}} for k, v in budget.items()})
    assert {k: v['per_minute'] for k, v in expected.pop('actuator_budget').items()} == \
        pytest.approx({k: v['per_minute'] for k, v in budget.items()}, abs=1e-3)
    assert shipped == expected
    assert shipped['environment'] == [dict(c) for c in tuning.TUNING_CONDITIONS]
    res = {'ladrc': {'speed': {'parts': {'iae': 1.0, 'tv': 2.0, 'overshoot_pct': 0.0},
                               'start_cost': 3.0, 'cost': 2.0, 'evaluations': 5,
                               'values': {'omega_c': 0.4}}}}
    out = tmp_path / 'tuned.yaml'
    tuning.write_yaml(res, str(out), 'python -m auv_bringup_scripts.sim.tuning --nominal', 5,
                      'compiled', 1.0)
    cond = tuned_conditions(str(out))
    assert cond == {'u0': DEFAULT_U0, 'model': 'nominal', 'backend': 'compiled', 'budget': 5,
                    'weights': tuning.WEIGHTS,
                    'scenarios': {k: v['name'] for k, v in tuning.TUNING_SCENARIOS.items()},
                    'environment': 'noise-free, no current'}
    assert tuning.load_tuned(str(out)) == {'ladrc': {'speed': {
        'controller': 'adrc', 'td': 'linear', 'eso': 'linear', 'law': 'linear', 'omega_c': 0.4}}}
