"""
``auv bringup`` respawns a controller with the setpoint it had reported active.

The decision (:class:`~auv_bringup_scripts.launch.supervisor.Supervisor`: which setpoints a respawn
carries) and the argv of a respawn (``respawn_argv``, ``setpoints_yaml``), with and without
composition. Over DDS: ``tests/integration/test_bringup_real.py`` (a killed depth controller).
"""
from auv_bringup_scripts.launch.supervisor import respawn_argv, setpoints_yaml, Start
import pytest
from tests.unit.auv_bringup_scripts.test_supervisor import Run, vehicle_specs
import yaml


def carried(compose, active, namespace=None):
    """Every process of the vehicle dies once: the setpoints and argv of its respawn."""
    specs = vehicle_specs(compose, namespace=namespace)
    run = Run(specs, observed=False)
    run.at(0.0, 'begin')
    for fqn, value in active.items():
        run.at(0.5, 'setpoint_active', fqn, value)
    out = {}
    for s in specs:
        run.at(1.0, 'exited', s.name, -9)
        run.at(1.0 + s.respawn_delay, 'tick')
        (*_, respawn) = [a for a in run.actions if isinstance(a, Start) and a.child == s.name]
        out[s.name] = (s, respawn.setpoints)
    return run, out


def test_a_first_start_carries_nothing():
    run = Run(vehicle_specs(False), observed=False)
    run.at(0.0, 'begin')
    run.at(0.5, 'setpoint_active', '/depth_controller', 10.0)
    assert [a.setpoints for a in run.starts()] == [(), (), ()]


@pytest.mark.parametrize('namespace', [None, '/auv2'])
def test_a_respawned_controller_gets_the_setpoint_it_had_reported(namespace):
    ns = namespace or ''
    run, out = carried(False, {f'{ns}/depth_controller': 10.0, f'{ns}/speed_controller': 1.5},
                       namespace=namespace)
    names = {name.rsplit('/', 1)[-1]: name for name in out}
    spec, setpoints = out[names['depth_controller']]
    assert setpoints == ((f'{ns}/depth_controller', 10.0),)
    argv = respawn_argv(spec, '/tmp/auv_bringup_1_x.yaml')
    assert argv == list(spec.argv) + ['--params-file', '/tmp/auv_bringup_1_x.yaml']
    assert yaml.safe_load(setpoints_yaml(setpoints)) == {
        f'{ns}/depth_controller': {'ros__parameters': {'setpoint': 10.0}}}
    assert out[names['plant']][1] == ()          # nothing reported active: unchanged argv
    assert f'respawning with the active setpoint {ns}/depth_controller 10' in run.text()


def test_a_composed_vehicle_passes_the_file_to_every_member():
    _, out = carried(True, {'/depth_controller': 10.0, '/speed_controller': 1.5})
    ((spec, setpoints),) = out.values()
    path = '/tmp/auv_bringup_1_x.yaml'
    respawn = respawn_argv(spec, path)
    groups = ' '.join(respawn).split(' --node ')[1:]
    assert len(groups) == 3 and all(g.endswith(f'--params-file {path}') for g in groups)
    assert respawn[:respawn.index('--node')] == list(spec.argv[:list(spec.argv).index('--node')])
    assert yaml.safe_load(setpoints_yaml(setpoints)) == {
        '/depth_controller': {'ros__parameters': {'setpoint': 10.0}},
        '/speed_controller': {'ros__parameters': {'setpoint': 1.5}}}
