"""``auv bringup`` and ``auv setpoint`` with real processes over DDS.

The node processes here are small real rclpy nodes (``bringup_fixtures/fake_node.py``: a
first-order "plant" that follows the setpoints and publishes odom, and a publisher that can crash
on purpose), so these tests check the orchestration itself: readiness, log prefixes, respawn
with the reason, giving up on a required node, Ctrl-C cleanup by pid, the recorder's file,
missions, and the setpoint CLI's messages. ``test_bringup_real.py`` runs the real plant and controllers.
"""
import json
import math
import os
import re
import signal
import sys
import time

import pytest

from auv_bringup_scripts.launch.procutil import pid_alive

pytestmark = pytest.mark.ros

HERE = os.path.dirname(os.path.abspath(__file__))
FIXTURES = os.path.join(HERE, 'bringup_fixtures')
FAKE = os.path.join(FIXTURES, 'fake_node.py')
ECHO = os.path.join(FIXTURES, 'echo_float.py')
AUV = os.path.join(os.path.dirname(sys.executable), 'auv')

#: How long a test lets ``auv bringup`` stop its nodes after SIGINT before escalating: each
#: stop waits for a Python process to exit, seconds apiece on a busy machine (a stop
#: needing SIGKILL after an assumed 5 s was seen with four nodes).
STOP_S = 60.0


def wait_for(procs, name, pattern, timeout=20.0):
    """Wait until ``pattern`` (regex) appears in the log of ``name``; return the match."""
    deadline = time.monotonic() + timeout
    rx = re.compile(pattern)
    while time.monotonic() < deadline:
        m = rx.search(procs.log(name))
        if m:
            return m
        if procs.procs[name].poll() is not None:
            m = rx.search(procs.log(name))
            if m:
                return m
            break
        time.sleep(0.1)
    raise AssertionError(f'{pattern!r} not in the log of {name} within {timeout} s:\n'
                         + procs.log(name)[-4000:])


def child_pids(log):
    return [int(p) for p in re.findall(r'(?:started|respawned) \S+ \(pid (\d+)\)', log)]


def system_file(tmp_path, nodes, defaults=''):
    text = ('defaults:\n  respawn_delay: 0.3\n  max_respawns: 2\n  required: true\n'
            '  ready_timeout: 25.0\n  stop_timeout: 3.0\n' + defaults + 'nodes:\n' + nodes)
    path = tmp_path / 'system.yaml'
    path.write_text(text)
    return str(path)


PLANT = f"""  plant:
    command: ['$(python)', '{FAKE}', '--plant', '--rate', '20', '--tau', '0.7']
    ready_topic: odom
    initial_position: true
"""
#: The fake plant with three fake controllers in its process that confirm every setpoint.
PLANT_CONFIRMING = PLANT.replace("'--plant'", "'--plant', '--controllers'")


def controller(extra='', name='depth_controller', policy=''):
    return (f"  {name}:\n    command: ['$(python)', '{FAKE}', '--topic', 'actuators/cmd_float', "
            f"'--type', 'float', '--rate', '10'{extra}]\n    ready_topic: actuators/cmd_float\n"
            + policy)


def test_kill_9_is_respawned_and_logged_then_ctrl_c_ends_everything(procs, tmp_path):
    nodes = PLANT + controller()
    bringup = procs.start('bringup', [AUV, 'bringup', system_file(tmp_path, nodes)])
    wait_for(procs, 'bringup', r'all 2 processes ready')
    log = procs.log('bringup')
    assert re.search(r'\[plant\]\s+fake node /plant pid \d+ up', log)  # prefixed output
    pid = int(re.search(r'started depth_controller \(pid (\d+)\)', log).group(1))
    os.kill(pid, signal.SIGKILL)
    wait_for(procs, 'bringup', r'depth_controller died: killed by SIGKILL \(-9\) after [\d.]+ s; '
                               r'respawning in 0.3 s \(respawn 1/2\)')
    wait_for(procs, 'bringup', r'respawned depth_controller \(pid \d+\)')
    wait_for(procs, 'bringup', r'(?s)respawned depth_controller.*depth_controller ready after')
    pids = child_pids(procs.log('bringup'))
    assert len(pids) == 3 and not pid_alive(pid)
    t0 = time.monotonic()
    code = procs.stop('bringup', sigint_timeout=10.0)
    elapsed = time.monotonic() - t0
    assert code == 0, procs.log('bringup')[-3000:]
    assert elapsed < 5.0
    assert not [p for p in pids if pid_alive(p)]
    assert 'stopped depth_controller' in procs.log('bringup')
    assert bringup.returncode == 0


def test_required_node_that_keeps_crashing_ends_bringup_non_zero(procs, tmp_path):
    nodes = PLANT + controller(", '--crash-after', '0.3', '--exit-code', '3'")
    bringup = procs.start('bringup', [AUV, 'bringup', system_file(tmp_path, nodes)])
    assert bringup.wait(timeout=40) == 1, procs.log('bringup')
    log = procs.log('bringup')
    assert 'depth_controller died: exit code 3' in log
    assert 'respawn 2/2' in log
    assert ('error: required depth_controller died for good (exit code 3, gave up after '
            '2 respawns); shutting down') in log
    assert 'stopped plant' in log
    assert not [p for p in child_pids(log) if pid_alive(p)]


def test_optional_node_that_dies_is_not_restarted_and_bringup_goes_on(procs, tmp_path):
    nodes = PLANT + controller(", '--crash-after', '0.3', '--exit-code', '-6'",
                               policy='    required: false\n    respawn: false\n')
    procs.start('bringup', [AUV, 'bringup', system_file(tmp_path, nodes)])
    wait_for(procs, 'bringup', r'depth_controller ended \(killed by SIGABRT \(-6\)\); '
                               r'not restarted')
    wait_for(procs, 'bringup', r'plant ready')
    assert procs.procs['bringup'].poll() is None
    pids = child_pids(procs.log('bringup'))
    os.kill(procs.procs['bringup'].pid, signal.SIGTERM)  # SIGTERM shuts down like Ctrl-C
    assert procs.procs['bringup'].wait(timeout=10) == 0
    assert 'SIGTERM received: stopping in reverse order' in procs.log('bringup')
    assert not [p for p in pids if pid_alive(p)]


def test_children_do_not_outlive_a_killed_bringup(procs, tmp_path):
    """Even kill -9 of bringup (no cleanup possible) leaves no node behind: the children get
    SIGTERM from the kernel (PR_SET_PDEATHSIG) and exit."""
    procs.start('bringup', [AUV, 'bringup', system_file(tmp_path, PLANT + controller())])
    wait_for(procs, 'bringup', r'all 2 processes ready')
    pids = child_pids(procs.log('bringup'))
    os.kill(procs.procs['bringup'].pid, signal.SIGKILL)
    deadline = time.monotonic() + 5.0
    while any(pid_alive(p) for p in pids) and time.monotonic() < deadline:
        time.sleep(0.05)
    assert not [p for p in pids if pid_alive(p)]


def test_ctrl_c_with_recorder_two_vehicles_and_a_stubborn_node(procs, tmp_path):
    """Every child is gone once bringup has exited after Ctrl-C (checked by pid), in reverse
    order, the stubborn ones after their SIGINT grace; the MCAP is complete. (The time it takes is
    printed, not bounded: each stop waits for a Python process to exit, seconds on a busy
    machine; the bound that matters, SIGINT grace then SIGTERM, is checked in the log.)"""
    nodes = PLANT + controller(", '--ignore-sigint'", policy='    stop_timeout: 1.0\n')
    out = tmp_path / 'run.mcap'
    procs.start('bringup', [AUV, 'bringup', system_file(tmp_path, nodes), '--vehicles', '2',
                            '--record', str(out)])
    wait_for(procs, 'bringup', r'all 5 processes ready', timeout=40)
    pids = child_pids(procs.log('bringup'))
    assert len(pids) == 5
    wait_for(procs, 'bringup', r'recorder: subscribed to /auv2/odom')
    os.kill(procs.procs['bringup'].pid, signal.SIGINT)
    t0 = time.monotonic()
    assert procs.procs['bringup'].wait(timeout=60) == 0, procs.log('bringup')[-3000:]
    print(f'Ctrl-C to every child gone: {time.monotonic() - t0:.1f} s')
    assert not [p for p in pids if pid_alive(p)], procs.log('bringup')[-3000:]
    log = procs.log('bringup')
    # reverse order: vehicle 2 first, the recorder (started first) last
    order = re.findall(r'stopped (\S+) \(', log)
    assert order == ['auv2/depth_controller', 'auv2/plant', 'auv1/depth_controller',
                     'auv1/plant', 'recorder']
    # the stubborn node needed SIGTERM, after its 1 s SIGINT grace
    assert re.search(r'stopped auv2/depth_controller \(exit code 0, \d\.\d s, needed SIGINT then '
                     r'SIGTERM\)', log)
    from mcap.reader import make_reader
    with open(out, 'rb') as f:
        reader = make_reader(f)
        topics = {c.topic for c in reader.get_summary().channels.values()}
        counts = reader.get_summary().statistics.channel_message_counts
    assert {'/auv1/odom', '/auv2/odom'} <= topics
    assert sum(counts.values()) > 20


def test_setpoint_publishes_what_ros2_topic_pub_would_but_a_subscriber_is_no_controller(procs):
    procs.python('echo', ECHO, 'setpoint/depth', '1', '20')
    wait_for(procs, 'echo', 'subscribed')
    r = procs.start('setpoint', [AUV, 'setpoint', 'depth', '12.5'])
    assert procs.procs['echo'].wait(timeout=20) == 0, procs.log('echo')
    (rec,) = [json.loads(x) for x in procs.log('echo').splitlines() if x.startswith('{')]
    assert rec == {'type': 'std_msgs.msg._float64.Float64', 'data': 12.5}
    # the echo got it, but no depth controller confirmed it: exit 1, naming what is missing
    assert r.wait(timeout=20) == 1, procs.log('setpoint')
    log = procs.log('setpoint')
    assert 'published /setpoint/depth = 12.5 m' in log
    assert f'error: no /depth_controller in ROS domain {procs.domain_id}' in log, log
    assert 'the depth setpoint is not applied' in log and 'Traceback' not in log, log


def test_a_late_subscriber_gets_the_setpoint_and_headings_are_radians(procs):
    procs.start('setpoint', [AUV, 'setpoint', 'heading', '90', '--ns', '/auv3',
                             '--confirm-timeout', '10'])
    wait_for(procs, 'setpoint', 'published /auv3/setpoint/heading')
    time.sleep(1.0)  # the subscriber joins after the message was published
    procs.python('echo', ECHO, '/auv3/setpoint/heading', '1', '15')
    assert procs.procs['echo'].wait(timeout=20) == 0, procs.log('echo')
    (rec,) = [json.loads(x) for x in procs.log('echo').splitlines() if x.startswith('{')]
    assert rec['data'] == pytest.approx(math.pi / 2, abs=1e-12)


def test_bad_cli_values_exit_2_and_publish_nothing(procs):
    procs.python('echo', ECHO, 'setpoint/depth', '1', '8')
    wait_for(procs, 'echo', 'subscribed')
    for i, value in enumerate(['-5', 'nan', '101', 'deep']):
        p = procs.start(f'bad{i}', [AUV, 'setpoint', 'depth', value])
        assert p.wait(timeout=20) == 2
        assert 'error' in procs.log(f'bad{i}') and 'Traceback' not in procs.log(f'bad{i}')
    p = procs.start('unknown', [AUV, 'setpoint', 'altitude', '3'])
    assert p.wait(timeout=20) == 2
    assert procs.procs['echo'].wait(timeout=20) == 1  # timed out: nothing was published
    assert '{' not in procs.log('echo')


def test_setpoint_wait_and_ramp_follow_odom(procs, tmp_path):
    nodes = PLANT_CONFIRMING
    procs.start('bringup', [AUV, 'bringup', system_file(tmp_path, nodes), '--ns', '/auv1'])
    wait_for(procs, 'bringup', r'plant ready')
    p = procs.start('wait', [AUV, 'setpoint', 'depth', '4', '--ns', '/auv1', '--ramp', '2',
                             '--wait', '--tol', '0.2', '--timeout', '30'])
    assert p.wait(timeout=40) == 0, procs.log('wait')
    log = procs.log('wait')
    assert 'ramping /auv1/setpoint/depth from 0.00 m to 4.00 m at 2 m/s' in log
    assert 'confirmed by /auv1/depth_controller: active depth setpoint 4.00 m' in log
    assert re.search(r'reached: depth 3\.[89]\d m \(target 4\.00 m\)', log)
    # the plant saw a ramp (many intermediate values), not a step
    ramp = [float(x) for x in re.findall(r'setpoint depth ([\d.]+)', procs.log('bringup'))]
    assert len(ramp) >= 10 and ramp[-1] == 4.0 and ramp == sorted(ramp)
    # unreachable in time: non-zero with a clear message
    # (the fake plant is first order with tau = 0.7 s: 1e-6 m of 86 m takes ~13 s)
    p = procs.start('timeout', [AUV, 'setpoint', 'depth', '90', '--ns', '/auv1', '--wait',
                                '--tol', '1e-6', '--timeout', '8'])
    assert p.wait(timeout=30) == 1
    assert re.search(r'timed out after 8 s: depth is [\d.]+ m, target 90\.00 m \+- 1e-06 m',
                     procs.log('timeout')), procs.log('timeout')


def test_mission_runs_and_ends_bringup(procs, tmp_path):
    mission = tmp_path / 'm.yaml'
    mission.write_text('mission:\n  name: short\n  steps:\n'
                       '    - set: {speed: 1.0, depth: 3.0}\n'
                       '    - wait: [depth, speed]\n      timeout: 20\n'
                       '    - hold: 0.5\n'
                       '    - set: {heading_deg: 90}\n'
                       '    - wait: heading_deg\n      timeout: 20\n')
    p = procs.start('bringup', [AUV, 'bringup', system_file(tmp_path, PLANT_CONFIRMING),
                                '--mission', str(mission), '--exit-when-done', '--vehicles', '2'])
    assert p.wait(timeout=60) == 0, procs.log('bringup')[-3000:]
    log = procs.log('bringup')
    for v in ('auv1', 'auv2'):
        assert re.search(rf'\[{v}/mission_player\].*mission .short. complete', log)
        assert re.search(rf'\[{v}/mission_player\].*step 4/5: heading 90 deg confirmed by '
                         rf'/{v}/heading_controller', log)
    assert 'mission_player finished (exit code 0); ending bringup' in log
    assert not [q for q in child_pids(log) if pid_alive(q)]

    bad = tmp_path / 'fail.yaml'
    bad.write_text('steps:\n  - set: {depth: 50}\n  - wait: depth\n    timeout: 1\n')
    p = procs.start('failing', [AUV, 'bringup', system_file(tmp_path, PLANT_CONFIRMING),
                                '--mission', str(bad), '--exit-when-done'])
    assert p.wait(timeout=60) == 1, procs.log('failing')[-3000:]
    assert 'mission failed: step 2/2 timed out after 1 s' in procs.log('failing')


def test_bad_system_file_starts_nothing(procs, tmp_path):
    path = tmp_path / 'bad.yaml'
    path.write_text(f"nodes:\n  plant:\n    command: ['$(python)', '{FAKE}']\n"
                    "    max_respawns: many\n")
    p = procs.start('bringup', [AUV, 'bringup', str(path)])
    assert p.wait(timeout=20) == 2
    log = procs.log('bringup')
    assert f'{path}:4: nodes.plant.max_respawns: must be an integer >= 0' in log
    assert 'started' not in log and 'Traceback' not in log


def test_ready_timeout_names_the_node_that_never_came_up(procs, tmp_path):
    nodes = (f"  silent:\n    command: ['$(python)', '{FAKE}']\n    ready_topic: actuators/cmd\n"
             "    required: false\n"
             "  ghost:\n    command: ['$(python)', '-c', 'import time; time.sleep(60)']\n")
    p = procs.start('bringup', [AUV, 'bringup', system_file(tmp_path, nodes),
                                '--ready-timeout', '8'])
    assert p.wait(timeout=30) == 1, procs.log('bringup')
    log = procs.log('bringup')
    assert ('warning: silent not ready after 8 s: it is on the graph but published nothing on '
            '/actuators/cmd') in log
    assert ('error: ghost not ready after 8 s: /ghost never appeared on the ROS graph; it is '
            'required, shutting down') in log
    assert not [q for q in child_pids(log) if pid_alive(q)]
