"""Mission files: validation (key + line) and the step logic of MissionRunner (pure)."""
import math
import os

import pytest

from auv_bringup_scripts import paths
from auv_bringup_scripts.mission import (DEFAULT_TOL, load_mission, MissionError, MissionRunner,
                                         parse_mission, setpoint_error)


def demo_path():
    return os.path.join(paths.share_dir('auv_bringup_scripts'), 'config', 'missions', 'demo.yaml')


def test_demo_mission_dives_turns_climbs_and_surfaces():
    m = load_mission(demo_path())
    sets = [s.setpoints for s in m.steps if s.action == 'set']
    assert sets[0] == {'speed': 1.5, 'heading': 0.0, 'depth': 10.0}
    assert sets[1] == {'heading': pytest.approx(math.pi / 2)}
    assert [s.get('depth') for s in sets[2:]] == [5.0, 0.0]
    assert all(s.timeout > 0 for s in m.steps if s.action == 'wait')


@pytest.mark.parametrize('text, line, key, words', [
    ('steps:\n  - set: {depth: 150}\n', 2, 'steps[0].set.depth', 'outside the allowed range'),
    ('steps:\n  - set: {depth: .nan}\n', 2, 'steps[0].set.depth', 'not finite'),
    ('steps:\n  - set: {depth: -1}\n', 2, 'steps[0].set.depth', '[0, 100]'),
    ('steps:\n  - set: {heading: 1.0}\n', 2, 'steps[0].set.heading', 'heading_deg'),
    ('steps:\n  - set:\n      altitude: 3\n', 3, 'steps[0].set.altitude', 'unknown quantity'),
    ('steps:\n  - set: {depth: 1}\n  - hold: -2\n', 3, 'steps[1].hold', '>= 0'),
    ('steps:\n  - set: {depth: 1}\n  - wait: depth\n    timout: 3\n', 4, 'steps[1].timout',
     'unknown key'),
    ('steps:\n  - wait: depth\n', 2, 'steps[0].wait', 'no earlier step sets it'),
    ('steps:\n  - set: {depth: 1}\n    hold: 3\n', 2, 'steps[0]', 'exactly one of'),
    ('steps:\n  - set: {depth: 1}\n  - wait: depth\n    tol: {depth: 0}\n', 4,
     'steps[1].tol.depth', '> 0'),
    ('mission:\n  name: x\n', 2, 'mission.steps', 'missing'),
    ('steps: []\n', 1, 'steps', 'non-empty'),
    # plant steps (run-time disturbance, issue 13 part 6)
    ('steps:\n  - plant: {current_esat: 0.3}\n', 2, 'steps[0].plant.current_esat',
     'unknown plant parameter (did you mean current_east?)'),
    ('steps:\n  - plant:\n      current_east: .nan\n', 3, 'steps[0].plant.current_east',
     'nan is not finite'),
    ('steps:\n  - plant: {current_east: 3.5}\n', 2, 'steps[0].plant.current_east',
     '3.5 is outside the allowed range [-3, 3]'),
    ('steps:\n  - plant: {noise: 1}\n', 2, 'steps[0].plant.noise', 'must be true or false'),
    ('steps:\n  - plant: {seed: 3}\n', 2, 'steps[0].plant.seed', 'read-only'),
    ('steps:\n  - plant: {}\n', 2, 'steps[0].plant', 'must map plant parameters'),
    ('steps:\n  - plant: {current_east: 0.3}\n    timeout: 3\n', 3, 'steps[0].timeout',
     'unknown key'),
    ('steps:\n  - plant: {current_east: 0.3}\n    hold: 3\n', 2, 'steps[0]', 'exactly one of'),
    ('steps:\n  - plnt: {current_east: 0.3}\n', 2, 'steps[0]', "unknown key 'plnt' (did you "
     'mean plant?)'),
])
def test_errors_name_the_key_and_the_line(text, line, key, words):
    with pytest.raises(MissionError) as exc:
        parse_mission(text, 'm.yaml')
    first = exc.value.errors[0]
    assert (first[0], first[1]) == (line, key), exc.value.errors
    assert words in first[2]
    assert str(exc.value).startswith(f'm.yaml:{line}: {key}: ')


def test_unreadable_mission_file():
    with pytest.raises(MissionError, match='cannot read'):
        load_mission('/nonexistent/mission.yaml')


MISSION = '''\
mission:
  name: t
  steps:
    - set: {depth: 10.0, speed: 1.0}
    - wait: [depth]
      tol: {depth: 0.5}
      timeout: 20
    - hold: 2.0
    - set: {heading_deg: 90}
      at: 30.0
    - wait: heading_deg
      timeout: 5
      on_timeout: continue
    - set: {depth: 0.0}
'''


def test_runner_publishes_waits_holds_and_finishes():
    r = MissionRunner(parse_mission(MISSION))
    assert sorted(r.update(0.0, {})) == [('depth', 10.0), ('speed', 1.0)]
    assert r.update(1.0, {'depth': 3.0}) == []          # waiting: error 7 m > 0.5 m
    assert r.step.action == 'wait'
    assert r.update(5.0, {'depth': 9.6}) == []          # reached (0.4 m) -> hold starts at 5 s
    assert r.step.action == 'hold'
    assert r.update(6.9, {'depth': 10.0}) == []         # still holding (1.9 s of 2 s)
    assert r.update(7.0, {'depth': 10.0}) == []         # hold over; set waits for at=30 s
    assert r.step.action == 'set'
    out = r.update(30.0, {'depth': 10.0, 'heading': 0.0})
    assert out == [('heading', pytest.approx(math.pi / 2))]
    assert r.update(34.0, {'heading': 0.0}) == []       # heading not reached, 4 s < 5 s
    out = r.update(35.1, {'heading': 0.0})               # timed out -> continue -> last set
    assert out == [('depth', 0.0)]
    assert r.status == 'done'
    events = ' '.join(r.pop_events())
    assert 'reached after 5.0 s' in events and 'timed out after 5 s' in events
    assert 'complete' in events


def test_runner_fails_on_timeout_with_a_reason():
    r = MissionRunner(parse_mission('steps:\n  - set: {depth: 20}\n  - wait: depth\n'
                                    '    timeout: 10\n'))
    r.update(0.0, {})
    r.update(10.0, {'depth': 2.0})
    assert r.status == 'failed'
    assert 'timed out after 10 s' in r.reason and 'depth error 18 m' in r.reason
    r = MissionRunner(parse_mission('steps:\n  - set: {depth: 20}\n  - wait: depth\n'
                                    '    timeout: 1\n'))
    r.update(0.0, {})
    r.update(2.0, {})
    assert r.status == 'failed' and 'no odom' in r.reason


def test_runner_names_the_step_of_each_setpoint_and_fails_from_outside():
    r = MissionRunner(parse_mission(MISSION))
    r.update(0.0, {})
    assert r.set_by == {'speed': 'step 1/6', 'depth': 'step 1/6'}
    r.fail(0.5, 'step 1/6: depth 10 m not applied: no /depth_controller in ROS domain 7')
    assert r.status == 'failed' and 'no /depth_controller' in r.reason
    assert r.pop_events()[-1] == ('t=0.5 s: mission failed: step 1/6: depth 10 m not applied: '
                                  'no /depth_controller in ROS domain 7')
    r.fail(0.6, 'second reason')          # the first failure is the one reported
    assert 'no /depth_controller' in r.reason and r.pop_events() == []
    assert r.update(1.0, {'depth': 10.0}) == []   # a failed mission publishes nothing more


def test_heading_waits_use_the_wrapped_error():
    # 179 deg -> -179 deg is 2 deg apart, not 358
    assert setpoint_error('heading', math.radians(179), math.radians(-179)) == \
        pytest.approx(math.radians(-2))
    r = MissionRunner(parse_mission('steps:\n  - set: {heading_deg: 179}\n'
                                    '  - wait: heading_deg\n'))
    r.update(0.0, {})
    r.update(1.0, {'heading': math.radians(-179)})
    assert r.status == 'done'
    assert DEFAULT_TOL['heading'] == pytest.approx(math.radians(5))


# ---- plant steps (run-time disturbance, issue 13 part 6) -----------------------------------

def current_step_path():
    return os.path.join(paths.share_dir('auv_bringup_scripts'), 'config', 'missions',
                        'current_step.yaml')


def test_current_step_mission_switches_a_cross_current_on_after_the_dive():
    m = load_mission(current_step_path())
    actions = [s.action for s in m.steps]
    assert actions == ['set', 'wait', 'hold', 'plant', 'hold']
    assert m.steps[3].plant == {'current_east': 0.3}
    assert m.steps[3].describe() == 'plant current_east 0.3'


def test_plant_step_values_are_held_as_the_plant_holds_them():
    m = parse_mission('steps:\n  - plant: {current_east: 0, noise: true, noise_depth_std: 0.05}\n'
                      '    at: 12\n')
    step = m.steps[0]
    assert step.plant == {'current_east': 0.0, 'noise': True, 'noise_depth_std': 0.05}
    assert isinstance(step.plant['current_east'], float) and step.at == 12.0
    r = MissionRunner(m)
    assert r.update(5.0, {}) == [] and r.pop_plant_changes() == []   # not before at
    r.update(12.0, {})
    assert r.pop_plant_changes() == [('step 1/1', step.plant)]
    assert r.status == 'done'
    assert 'plant current_east 0, noise true, noise_depth_std 0.05 at t=12 s' in \
        ' '.join(r.pop_events())


def test_mission_reference_is_the_generated_text():
    """docs/mission_file.md is the tables of mission.py (regenerate with ``python -m
    auv_bringup_scripts.mission > docs/mission_file.md``); its plant table is the plant node's
    own parameter rows, so a range changed there shows here."""
    import pathlib
    from auv_bringup_scripts import mission
    from auv_model.parameters import DISTURBANCE_PARAMETERS, PLANT_PARAMETERS
    root = pathlib.Path(__file__).resolve().parents[3]
    assert (root / 'docs' / 'mission_file.md').read_text() == mission.reference()
    plant = {row[0]: row for row in PLANT_PARAMETERS}
    text = mission.reference()
    for name in DISTURBANCE_PARAMETERS:
        low, high = plant[name][3:5]
        if low is not None:
            assert f'| `{name}` | number >= {low:g}, <= {high:g} |' in text, name
