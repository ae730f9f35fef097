"""
``auv bringup`` respawns a controller with the setpoint it had reported active.

The argv of a respawn (``Orchestrator._carried_setpoints``), with and without composition. Over
DDS: ``tests/integration/test_bringup_real.py`` (a killed depth controller).
"""
import io
import os
import textwrap

from auv_bringup_scripts.orchestrate import Orchestrator
from auv_bringup_scripts.processes import build_specs, load_yaml_with_lines
import pytest
import yaml

VEHICLE = """\
nodes:
  plant: {package: auv_model, executable: plant}
  speed_controller: {package: auv_adrc_controller, executable: speed_controller}
  depth_controller: {package: auv_adrc_controller, executable: depth_controller}
"""


class ActiveSetpoints:
    """The part of BringupMonitor a respawn reads: what each controller reported active."""

    def __init__(self, active):
        self.active = active

    def remember_setpoint(self, spec):
        pass


def carried(compose, active, respawns=1, namespace=None):
    data = load_yaml_with_lines(textwrap.dedent(VEHICLE), 'system.yaml')
    specs = build_specs(data, 'system.yaml', resolver=lambda p, e: [f'/bin/{e}'],
                        share_dir=lambda p: f'/s/{p}', compose=compose, namespace=namespace)
    orch = Orchestrator(specs, out=io.StringIO(), monitor=False)
    orch.monitor = ActiveSetpoints(active)
    out = {}
    for child in orch.children:
        child.respawns = respawns
        out[child.spec.name] = (child.spec.argv, orch._carried_setpoints(child))
    CREATED.extend(orch._carry_files)  # run() removes them at the end; here the fixture does
    return orch, out


CREATED = []


@pytest.fixture(autouse=True)
def _remove_carry_files():
    yield
    while CREATED:
        os.unlink(CREATED.pop())


def param_file(argv):
    (path,) = [argv[i + 1] for i, a in enumerate(argv) if a == '--params-file'
               and argv[i + 1].rsplit('/', 1)[-1].startswith('auv_bringup_')]
    with open(path) as f:
        return yaml.safe_load(f)


@pytest.mark.parametrize('namespace', [None, '/auv2'])
def test_a_respawned_controller_gets_the_setpoint_it_had_reported(namespace):
    ns = namespace or ''
    orch, out = carried(False, {f'{ns}/depth_controller': 10.0, f'{ns}/speed_controller': 1.5},
                        namespace=namespace)
    names = {name.rsplit('/', 1)[-1]: name for name in out}
    argv, respawn = out[names['depth_controller']]
    assert respawn[:len(argv)] == list(argv) and respawn[len(argv)] == '--params-file'
    assert param_file(respawn) == {f'{ns}/depth_controller': {'ros__parameters':
                                                              {'setpoint': 10.0}}}
    plant_argv, plant_respawn = out[names['plant']]
    assert plant_respawn == list(plant_argv)          # nothing reported active: unchanged
    assert f'respawning with the active setpoint {ns}/depth_controller 10' in orch.out.getvalue()


def test_a_composed_vehicle_passes_the_file_to_every_member():
    orch, out = carried(True, {'/depth_controller': 10.0, '/speed_controller': 1.5})
    ((argv, respawn),) = out.values()
    groups = ' '.join(respawn).split(' --node ')[1:]
    assert len(groups) == 3 and all('--params-file /' in g for g in groups)
    path = respawn[-1]
    assert all(g.endswith(path) for g in groups)
    with open(path) as f:
        assert yaml.safe_load(f) == {
            '/depth_controller': {'ros__parameters': {'setpoint': 10.0}},
            '/speed_controller': {'ros__parameters': {'setpoint': 1.5}}}


def test_a_first_start_carries_nothing():
    _, out = carried(False, {'/depth_controller': 10.0}, respawns=0)
    assert all(list(argv) == respawn for argv, respawn in out.values())
