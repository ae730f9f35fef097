"""Missions headless (issue 12: one setpoint-schedule format): ``auv sim MISSION`` runs the mission
player's step logic on the simulated vehicle, and a scenario can hold a mission."""
import json

import numpy as np
import pytest

from auv_bringup_scripts import cli, sim

TIMED = {'initial': {'depth': 5.0, 'speed': 1.5}, 'duration': 40.0, 'seed': 2,
         'noise': {'depth': 0.02, 'attitude': 0.002}}


def test_a_mission_of_set_and_hold_steps_runs_exactly_as_its_timetable():
    """The driver path is the timetable path: same samples, same arithmetic, noise included."""
    mission = sim.scenario_from_dict({**TIMED, 'mission': [
        {'set': {'speed': 1.5, 'depth': 5.0, 'heading_deg': 0.0}}, {'hold': 10.0},
        {'set': {'heading_deg': 30.0, 'depth': 7.0}}, {'hold': 20.0},
        {'plant': {'current_east': 0.2}}, {'hold': 5.0}]})
    timetable = sim.scenario_from_dict({**TIMED, 'setpoints': [
        {'t': 0.0, 'speed': 1.5, 'depth': 5.0, 'heading_deg': 0.0},
        {'t': 10.0, 'heading_deg': 30.0, 'depth': 7.0}, {'t': 30.0, 'current': {'east': 0.2}}]})
    a, b = sim.run(mission), sim.run(timetable, backend='python')
    assert a.mission_status == 'done' and a.t[-1] == pytest.approx(35.0, abs=0.011)
    n = len(a.t)   # the mission ends after its last hold; the timetable runs its duration
    for name, x in sim.signals(a).items():
        np.testing.assert_array_equal(x, sim.signals(b)[name][:n], err_msg=name)
    assert 't=30.0 s: step 5/6: plant current_east 0.2 applied' in a.events


def test_the_shipped_demo_mission_completes_headless_as_the_player_logs_it(capsys):
    assert cli.main(['sim', 'demo']) == 0
    out = capsys.readouterr().out
    assert 't=0.0 s: step 1/11: set speed 1.5 m/s, heading 0 deg, depth 10 m' in out
    assert "mission 'demo' complete" in out
    # a wait ends when the measured value is within its tolerance (the player's rule)
    reached = [float(line.split('reached after ')[1].split(' s')[0])
               for line in out.splitlines() if 'reached after' in line]
    assert len(reached) == 4 and all(0 < r < 90 for r in reached), reached


def test_a_wait_that_times_out_fails_the_run_naming_the_step(tmp_path, capsys):
    path = tmp_path / 'too_fast.yaml'
    path.write_text('mission:\n  name: too_fast\n  steps:\n'
                    '    - set: {speed: 1.5, depth: 30.0}\n'
                    '    - wait: depth\n      timeout: 20\n')
    assert cli.main(['sim', str(path), '--json']) == 1
    doc = json.loads(capsys.readouterr().out)
    assert doc['mission']['status'] == 'failed'
    assert any('mission failed: step 2/2 timed out after 20 s (depth error' in e
               for e in doc['mission']['events']), doc['mission']


def test_a_mission_is_refused_where_it_cannot_run(tmp_path, capsys):
    with pytest.raises(sim.ScenarioError, match='setpoints or a mission, not both'):
        sim.scenario_from_dict({'setpoints': [{'t': 0.0, 'depth': 2.0}],
                                'mission': [{'set': {'depth': 2.0}}]})
    with pytest.raises(sim.ScenarioError, match=r'scenario\.mission.*waits for depth'):
        sim.scenario_from_dict({'mission': [{'wait': 'depth'}]})
    with pytest.raises(sim.ScenarioError, match='current_east'):
        sim.scenario_from_dict({'mission': [{'plant': {'current_east': 9.0}}]})
    assert cli.main(['sim', 'demo', '--backend', 'compiled']) == 2
    assert 'a mission decides its setpoints from the run' in capsys.readouterr().err
    path = tmp_path / 'bad.yaml'
    path.write_text('mission:\n  steps:\n    - hold: -1\n')
    assert cli.main(['sim', str(path)]) == 2
    assert 'bad.yaml:3' in capsys.readouterr().err  # the mission player's file:line errors
