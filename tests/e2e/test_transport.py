"""The transport of ``auv_msgs_py.transport``: no process of a bringup -- nor this test's probe --
has a Fast DDS shared-memory port, so a kill -9 of one cannot leave a port locked that every
writer to it then blocks on for 1 s (seen before: all three controllers 1-2 s late to fail safe
after a kill -9 of the plant). A process with a profile file of the user's own keeps Fast DDS'
ports, and the same check finds them: it can fail."""
import os

from auv_msgs_py import topics
from tests.e2e.test_faults import start_probe
from tests.e2e.util import AUV, child_pid, CONTROLLERS, STOP_S, wait_for

ECHO = os.path.join(os.path.dirname(__file__), '..', 'integration', 'bringup_fixtures',
                    'echo_float.py')


def shm_ports(pid):
    """The Fast DDS shared-memory port segments mapped by process ``pid``."""
    with open(f'/proc/{pid}/maps') as f:
        return sorted({ln.split()[-1] for ln in f if '/dev/shm/fastrtps_port' in ln})


def test_no_project_process_has_a_shared_memory_port(procs, ros_domain, tmp_path):
    probe = start_probe(ros_domain, {'speed': 1.0, 'depth': 1.0, 'heading': 0.0})
    try:
        procs.start('bringup', [AUV, 'bringup', '--record', str(tmp_path / 'run.mcap')])
        wait_for(procs, 'bringup', r'all 5 processes ready', timeout=90)
        # data flows over what is left: the probe hears the loop and the plant
        assert probe.wait_for(lambda: len(probe.received(topics.ACTUATORS_CMD)) > 100
                              and len(probe.received(topics.ODOM_GROUND_TRUTH)) > 100, 30)
        pids = {n: child_pid(procs, 'bringup', n) for n in ('plant', *CONTROLLERS, 'recorder')}
        pids['auv bringup'] = procs.procs['bringup'].pid
        pids['probe (pytest)'] = os.getpid()
        found = {n: shm_ports(p) for n, p in pids.items()}
        # The control: the same kind of process with a profile file of its own (here none).
        # Started after the count, as it would open its ports in the others too: it announces
        # shared-memory locators, and they reach it there (processes outside the project).
        env = procs.env()
        env['FASTRTPS_DEFAULT_PROFILES_FILE'] = ''
        procs.python('control', ECHO, '/transport_control', '1', '60', env=env)
        wait_for(procs, 'control', r'subscribed', timeout=30)
        control = shm_ports(procs.procs['control'].pid)
    finally:
        probe.close()
    assert not any(found.values()), found
    print(f'shared-memory ports: none in {len(pids)} project processes; the control has '
          f'{len(control)}')
    assert control, 'the control process has no shared-memory port: the check cannot fail'
    assert procs.stop('control', sigint_timeout=STOP_S) in (0, 1, -2)
    assert procs.stop('bringup', sigint_timeout=STOP_S) == 0
