"""The scenario file as tables (``sim/scenario.py``): one row per key validates and documents it."""
import math
import pathlib

from hypothesis import given, settings, strategies as st
import pytest

from auv_bringup_scripts import sim
from auv_bringup_scripts.sim import scenario as sc
from auv_model.parameters import PLANT_PARAMETERS

ROOT = pathlib.Path(__file__).resolve().parents[3]
PLANT = {row[0]: row for row in PLANT_PARAMETERS}


def test_scenario_reference_is_the_generated_text():
    """docs/scenario_file.md is the tables, so no default, range or meaning can go stale there
    (regenerate with ``python -m auv_bringup_scripts.sim.scenario > docs/scenario_file.md``)."""
    assert (ROOT / 'docs' / 'scenario_file.md').read_text() == sc.reference()


def test_every_key_of_the_shipped_scenarios_is_a_table_row():
    for path in sorted((ROOT / 'auv_bringup_scripts' / 'config' / 'scenarios').glob('*.yaml')):
        scn = sim.load_scenario(str(path))      # validates against the tables
        assert scn.duration > 0, path


def test_the_plant_rows_take_the_plant_parameters_range():
    """A scenario cannot ask for what ``auv bringup --set plant.X:=...`` refuses."""
    for section, prefix in ((sc.CURRENT, 'current_'), (sc.INITIAL, 'initial_')):
        for row in section:
            name = prefix + row.name
            if name in PLANT:
                assert (row.low, row.high) == PLANT[name][3:5], name
    for row in sc.NOISE:
        assert (row.low, row.high) == PLANT[f'noise_{row.name}_std'][3:5], row.name
        assert row.default == 0.0      # a sensor a scenario does not name is exact


def test_every_problem_of_a_file_is_reported_with_its_line(tmp_path):
    path = tmp_path / 's.yaml'
    path.write_text('scenario:\n  duration: 5\n  dt: 0.01\n  period: 0.015\n'
                    '  current: {down: 2.0, gm_tau: 0}\n  bogus: 1\n')
    with pytest.raises(sim.ScenarioError) as exc:
        sim.load_scenario(str(path))
    assert [(line, key) for line, key, _ in exc.value.errors] == [
        (4, 'scenario.period'), (5, 'scenario.current.down'), (5, 'scenario.current.gm_tau'),
        (6, 'scenario.bogus')]
    assert str(exc.value).splitlines()[0] == f'{path}:4: scenario.period: 0.015 is not a ' \
        'multiple of dt 0.01'


def test_a_mission_inside_a_scenario_reports_its_own_lines(tmp_path):
    path = tmp_path / 's.yaml'
    path.write_text('scenario:\n  mission:\n    - set: {depth: 2}\n    - wait: speed\n')
    with pytest.raises(sim.ScenarioError) as exc:
        sim.load_scenario(str(path))
    assert exc.value.errors == [(4, 'scenario.mission.steps[1].wait',
                                 'waits for speed but no earlier step sets it')]


@settings(max_examples=200, deadline=None)
@given(key=st.sampled_from([('duration',), ('cmd_timeout',), ('initial', 'depth'),
                            ('initial', 'speed'), ('current', 'down'), ('noise', 'rate'),
                            ('mismatch', 'spread')]),
       value=st.one_of(st.floats(allow_nan=True, allow_infinity=True), st.floats(-2.0, 2.0),
                       st.integers(-10**7, 10**7),
                       st.text(max_size=3), st.booleans(), st.none()))
def test_a_value_is_accepted_exactly_when_its_row_allows_it(key, value):
    """Property: any value of any number row is accepted exactly when it is a finite number in
    the row's range, and a refusal names the key."""
    table = {('duration',): sc.TOP, ('cmd_timeout',): sc.TOP,
             ('initial',): sc.INITIAL, ('current',): sc.CURRENT, ('noise',): sc.NOISE,
             ('mismatch',): sc.MISMATCH}[key[:-1] or key]
    row = next(r for r in table if r.name == key[-1])
    d = {key[0]: value} if len(key) == 1 else {key[0]: {key[1]: value}}
    ok = (isinstance(value, (int, float)) and not isinstance(value, bool)
          and math.isfinite(value) and row.low <= value <= row.high)
    try:
        scn = sim.scenario_from_dict(d)
    except sim.ScenarioError as err:
        assert not ok, (d, err)
        assert f'scenario.{".".join(key)}' in str(err)
        return
    assert ok, d
    got = getattr(scn, key[0]) if len(key) == 1 else getattr(scn, key[0])[key[1]]
    assert got == pytest.approx(float(value))


def test_a_setpoint_current_that_is_not_a_mapping_is_refused_once():
    """The check of an empty current entry once asked for the mapping a second time, and a value
    that is not one was reported twice."""
    with pytest.raises(sim.ScenarioError) as exc:
        sim.scenario_from_dict({'setpoints': [{'t': 1.0, 'current': 0.3}]})
    assert [key for _, key, _ in exc.value.errors] == ['scenario.setpoints[0].current']
    with pytest.raises(sim.ScenarioError, match='name at least one of north, east, down'):
        sim.scenario_from_dict({'setpoints': [{'t': 1.0, 'current': None}]})
