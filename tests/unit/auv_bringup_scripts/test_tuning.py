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
                                             'ladrc': 'LinearTD'}[family]


def test_tuned_overrides_refuses_unknown_family():
    with pytest.raises(ValueError, match='unknown family'):
        tuning.tuned_overrides('lqr', 'depth')


def test_tuning_with_noise_runs_the_compiled_loop_and_matches_python():
    """--noise-from: the tuning runs get the scenario's noise and G-M current on the compiled
    backend, and a run costs the same on both backends."""
    from auv_bringup_scripts import sim
    from auv_bringup_scripts.verbs.sim import resolve
    env = tuning.environment_of(sim.load_scenario(resolve('disturbed_step_10m')))
    env['current'] = {'gm_sigma': 0.05, 'gm_tau': 20.0}
    assert env['noise'] and env['seed'] == 7
    scn = tuning.tuning_scenario('heading', SHORT_HEADING, env)
    assert scn.noise == env['noise'] and scn.current['gm_sigma'] == 0.05
    ov = {k: dict(tuning.FAMILIES['adrc_improved']) for k in ('speed', 'depth', 'heading')}
    J = {b: tuning.cost(tuning.run_scenario(scn, ov, b), 'heading')[0]
         for b in ('compiled', 'python')}
    assert J['compiled'] == pytest.approx(J['python'], rel=1e-9, abs=1e-9)
    quiet = tuning.cost(tuning.run_scenario(tuning.tuning_scenario('heading', SHORT_HEADING),
                                            ov, 'compiled'), 'heading')[0]
    assert abs(J['compiled'] - quiet) > 1e-3 * quiet        # the noise changed the cost
    r = tuning.tune_loop('adrc_improved', 'heading', budget=6, scenario=SHORT_HEADING,
                         environment=env, backend='compiled')
    assert r['evaluations'] >= 6 and r['cost'] <= r['start_cost'] < 1e6


def test_tuning_backend_is_explicit(tmp_path, capsys):
    with pytest.raises(SystemExit):
        tuning.main(['--out', str(tmp_path / 'x.yaml'), '--backend', 'fast'])
    assert 'invalid choice' in capsys.readouterr().err


def test_the_tuning_conditions_are_recorded_as_data(tmp_path):
    """tuned_gains.yaml says what the gains were tuned in (issue 12); build_loop reads its u0."""
    from auv_adrc_controller.runtime import DEFAULT_U0, tuned_conditions
    shipped = tuned_conditions()
    assert shipped['u0'] == DEFAULT_U0 and shipped['model'] == 'nominal'
    assert shipped['weights'] == tuning.WEIGHTS and shipped['budget'] == tuning.DEFAULT_BUDGET
    res = {'ladrc': {'speed': {'parts': {'iae': 1.0, 'tv': 2.0, 'overshoot_pct': 0.0},
                               'start_cost': 3.0, 'cost': 2.0, 'evaluations': 5,
                               'values': {'omega_c': 0.4}}}}
    out = tmp_path / 'tuned.yaml'
    env = {'noise': {'depth_std': 0.05}, 'seed': 3}
    tuning.write_yaml(res, str(out), 'python -m auv_bringup_scripts.sim.tuning', 5, 'compiled', 1.0,
                      env)
    cond = tuned_conditions(str(out))
    assert cond == {'u0': DEFAULT_U0, 'model': 'nominal', 'backend': 'compiled', 'budget': 5,
                    'weights': tuning.WEIGHTS,
                    'scenarios': {k: v['name'] for k, v in tuning.TUNING_SCENARIOS.items()},
                    'environment': env}
    assert tuning.load_tuned(str(out)) == {'ladrc': {'speed': {
        'controller': 'adrc', 'td': 'linear', 'eso': 'linear', 'law': 'linear', 'omega_c': 0.4}}}
