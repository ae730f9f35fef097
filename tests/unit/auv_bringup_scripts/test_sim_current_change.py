"""``auv sim`` scenarios switch a current on mid-run (issue 13 part 6): a ``current`` entry in the
setpoint schedule changes the mean current from its ``t`` on, on both backends alike."""
import numpy as np
import pytest

from auv_bringup_scripts import sim

BASE = {'duration': 12.0, 'initial': {'depth': 5.0, 'speed': 1.5}, 'seed': 3,
        'setpoints': [{'t': 0.0, 'depth': 5.0, 'speed': 1.5, 'heading_deg': 0.0},
                      {'t': 4.0, 'current': {'east': 0.3}}]}


def test_a_mid_run_current_step_drifts_the_vehicle_on_both_backends_alike():
    scn = sim.scenario_from_dict({**BASE, 'current': {'gm_sigma': 0.02, 'gm_tau': 20.0},
                                  'noise': {'depth': 0.02, 'attitude': 0.002}})
    assert scn.current_changes == ((4.0, (0.0, 0.3, 0.0)),)
    assert all('current' not in vals for _, vals in scn.setpoints)
    diff, py, comp = sim.compare(scn)
    bad = {k: v for k, v in diff.items() if not v <= 1e-9}
    assert not bad, bad
    still = sim.run(sim.Scenario(**{**scn.__dict__, 'current_changes': ()}), backend='python')
    t = py.t
    # identical until the change, then the water carries the vehicle east (~0.3 m/s)
    np.testing.assert_array_equal(py.position[t < 4.0], still.position[t < 4.0])
    drift = (py.position[-1, 1] - still.position[-1, 1])
    assert drift == pytest.approx(0.3 * 8.0, rel=0.35), drift


def test_partial_changes_keep_the_other_components_and_bad_ones_are_named():
    scn = sim.scenario_from_dict({**BASE, 'current': {'north': 0.1},
                                  'setpoints': BASE['setpoints'] + [
                                      {'t': 6.0, 'current': {'down': 0.05}}]})
    assert scn.current_changes == ((4.0, (0.1, 0.3, 0.0)), (6.0, (0.1, 0.3, 0.05)))
    for entry, words in (({'t': 1.0, 'current': {'esat': 0.3}},
                          'current.esat: unknown key (did you mean east?)'),
                         ({'t': 1.0, 'current': {'east': 5.0}}, 'outside the allowed range'),
                         ({'t': 1.0, 'current': {}}, 'name at least one'),
                         ({'t': 1.0, 'current': {'east': float('nan')}}, 'not finite')):
        with pytest.raises(sim.ScenarioError, match='setpoints\\[1\\].current') as exc:
            sim.scenario_from_dict({**BASE, 'setpoints': BASE['setpoints'][:1] + [entry]})
        assert words in str(exc.value)
