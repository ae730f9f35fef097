"""``auv param``, ``auv topic`` and ``auv node`` against a real plant and depth controller (DDS).

One vehicle for the whole module, in the namespace ``/auv7`` on its own domain; the CLI runs
with ``ROS_DOMAIN_ID`` of *another* domain in its environment and reaches the vehicle only
through ``--domain-id`` (so the option is what makes it work). The plant publishes at 50 Hz, not
its default 100, so ``hz`` is checked against a rate that was chosen here.
"""
import math
import os
import re
import subprocess
import sys
import time

import pytest
import yaml

from auv_bringup_scripts.launch.procutil import allocate_domain, isolated_env, release_domain, \
    start_process, stop_process

pytestmark = [pytest.mark.ros, pytest.mark.slow]
BIN = os.path.dirname(sys.executable)
AUV = os.path.join(BIN, 'auv')
NS = '/auv7'
CTL = f'{NS}/depth_controller'


class Vehicle:
    def __init__(self, domain, other_domain, log_dir):
        self.domain, self.other = domain, other_domain
        self.log_dir = log_dir
        self.procs = {}

    def start(self, name, argv):
        path = os.path.join(self.log_dir, f'{name}.log')
        with open(path, 'wb') as out:
            p = start_process(argv, env=isolated_env(self.domain), stdout=out, stderr=out)
        p.log_path = path
        self.procs[name] = p

    def log(self, name):
        with open(self.procs[name].log_path, 'rb') as f:
            return f.read().decode(errors='replace')

    def auv(self, *args, timeout=60):
        """Run ``auv ARGS --domain-id <vehicle's>`` with another domain in the environment."""
        r = subprocess.run([AUV, *args, '--domain-id', str(self.domain)],
                           env=isolated_env(self.other), capture_output=True, text=True,
                           timeout=timeout)
        return r.returncode, r.stdout, r.stderr


@pytest.fixture(scope='module')
def vehicle(tmp_path_factory):
    dom, other = allocate_domain(), allocate_domain()
    v = Vehicle(dom, other, str(tmp_path_factory.mktemp('ros_verbs')))
    ros = ['--ros-args', '-r', f'__ns:={NS}']
    try:
        v.start('depth_controller', [os.path.join(BIN, 'depth_controller'), *ros])
        v.start('plant', [os.path.join(BIN, 'plant'), *ros, '-p', 'publish_rate:=50.0',
                          '-p', 'initial_speed:=1.5'])
        code, out, err = v.auv('topic', 'echo', 'odom', '--ns', NS, '--once', '--timeout', '60',
                               '--field', 'header.frame_id')
        assert code == 0 and out.startswith('world_ned'), (out, err, v.log('plant'))
        yield v
    finally:
        for p in reversed(list(v.procs.values())):
            stop_process(p)
        release_domain(dom)
        release_domain(other)


def wait_log(v, name, pattern, timeout=20.0):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        m = re.search(pattern, v.log(name))
        if m:
            return m
        time.sleep(0.1)
    raise AssertionError(f'{pattern!r} not in the log of {name}:\n{v.log(name)[-3000:]}')


def test_param_list_get_set_describe_dump_load_round_trip(vehicle, tmp_path):
    v = vehicle
    code, out, err = v.auv('param', 'list', 'depth_controller', '--ns', NS)
    assert code == 0, err
    names = [x.strip() for x in out.splitlines()]
    assert {'omega_c', 'omega_o', 'max_depth', 'controller'} <= set(names)

    code, out, err = v.auv('param', 'set', CTL, 'omega_c', '0.35')
    assert (code, out.strip()) == (0, 'Set parameter successful'), err
    wait_log(v, 'depth_controller', r'loop reconfigured \(omega_c=0\.35\)')

    # refused by the node's own check, with the parameter's table (a gain is auto or a number:
    # its range is its own check's, not a descriptor range): NaN, a number outside the range,
    # a string other than auto; the value stays 0.35 (dump)
    for value, reason in (('nan', 'omega_c: nan is not finite'),
                          ('-1', 'omega_c: -1 is outside the allowed range [0.001, 100] rad/s'),
                          ('150.0', 'omega_c: 150 is outside the allowed range [0.001, 100] '
                                    'rad/s'),
                          ('abc', "omega_c: expected auto or a finite number [rad/s], got 'abc'")):
        code, out, err = v.auv('param', 'set', CTL, 'omega_c', value)
        assert code == 1 and err.startswith('Setting parameter failed: ') and reason in err, \
            (value, out, err)
    code, out, err = v.auv('param', 'set', CTL, 'max_depth', '150')
    assert code == 1 and 'Setting parameter failed: ' in err and 'max_depth' in err, err

    code, out, err = v.auv('param', 'describe', CTL, 'max_depth')
    assert code == 0, err
    assert out.splitlines() == [
        'Parameter name: max_depth', '  Type: double',
        '  Description: deepest accepted depth setpoint [m]', '  Constraints:',
        '    Min value: 0.0', '    Max value: 100.0']
    # a gain that is auto or a number carries its range too (issue 12: the gains had none)
    code, out, err = v.auv('param', 'describe', CTL, 'omega_c')
    assert code == 0 and out.splitlines()[-1] == (
        '    Additional constraints: auto, or a number in [0.001, 100] rad/s'), (out, err)

    code, out, err = v.auv('param', 'dump', CTL)
    assert code == 0, err
    dumped = yaml.safe_load(out)
    params = dumped[CTL]['ros__parameters']
    assert params['omega_c'] == 0.35 and params['controller'] == 'adrc'
    assert params['max_depth'] == 100.0
    params['omega_c'] = 0.4
    f = tmp_path / 'depth.yaml'
    f.write_text(yaml.safe_dump(dumped))
    code, out, err = v.auv('param', 'load', CTL, str(f))
    assert code == 0 and 'Set parameter omega_c successful' in out, (out, err)
    assert v.auv('param', 'get', CTL, 'omega_c')[1].strip() == 'Double value is: 0.4'
    # the dump holds the gains left at auto as the string, and they load back as it
    assert params['omega_o'] == 'auto' and 'Set parameter omega_o successful' in out, (out, err)
    assert v.auv('param', 'get', CTL, 'omega_o')[1].strip() == 'String value is: auto'
    # a file can put a gain that holds a number back to auto
    f.write_text(yaml.safe_dump({CTL: {'ros__parameters': {'omega_c': 'auto'}}}))
    code, out, err = v.auv('param', 'load', CTL, str(f))
    assert code == 0 and 'Set parameter omega_c successful' in out, (out, err)
    assert v.auv('param', 'get', CTL, 'omega_c')[1].strip() == 'String value is: auto'

    f.write_text(yaml.safe_dump({'/**': {'ros__parameters': {'omega_c': 9.0}}}))
    code, out, err = v.auv('param', 'load', CTL, str(f))
    assert code == 1 and 'Set parameter omega_c failed: ' in err and 'omega_o' in err, err
    # a typo in the node's own section is named with the file's line, and the rest loads
    f.write_text(f'{CTL}:\n  ros__parameters:\n    omega_c: 0.3\n    omega_cc: 0.3\n')
    code, out, err = v.auv('param', 'load', CTL, str(f))
    assert code == 1 and 'Set parameter omega_c successful' in out, (out, err)
    assert (f'Set parameter omega_cc failed: not declared on {CTL} (did you mean omega_c?) '
            f'({f}:4)') in err, err
    f.write_text('just text\n')
    code, out, err = v.auv('param', 'load', CTL, str(f))
    assert code == 1 and f'{f}: not a ROS parameter file' in err, err


def test_param_unknown_node_and_parameter(vehicle):
    code, out, err = vehicle.auv('param', 'get', '/depth_controller', 'omega_c', '--timeout', '2')
    assert code == 1 and 'Node not found: /depth_controller' in err, err
    code, out, err = vehicle.auv('param', 'get', CTL, 'omega_x')
    assert code == 1 and "parameter 'omega_x' is not declared" in err, err
    # without --domain-id the CLI looks at its own (empty) domain
    r = subprocess.run([AUV, 'param', 'list', CTL, '--timeout', '2'], capture_output=True,
                       text=True, env=isolated_env(vehicle.other), timeout=60)
    assert r.returncode == 1 and 'Node not found' in r.stderr, r.stderr


def test_topic_list_info_echo_hz(vehicle):
    v = vehicle
    code, out, err = v.auv('topic', 'list', '-t', '--ns', NS, '--spin-time', '4')
    assert code == 0, err
    lines = out.splitlines()
    assert f'{NS}/odom [nav_msgs/msg/Odometry]' in lines
    assert f'{NS}/setpoint/depth [std_msgs/msg/Float64]' in lines
    assert all(x.startswith(NS + '/') for x in lines), lines

    code, out, err = v.auv('topic', 'info', 'odom', '--ns', NS, '-v', '--spin-time', '4')
    assert code == 0, err
    assert out.startswith('Type: nav_msgs/msg/Odometry\n\nPublisher count: 1\n\n')
    pub_block = out.split('Subscription count:')[0]
    assert 'Node name: plant' in pub_block and f'Node namespace: {NS}' in pub_block
    assert 'Endpoint type: PUBLISHER' in pub_block and 'Reliability: RELIABLE' in pub_block
    assert 'Node name: depth_controller' in out.split('Subscription count:')[1]

    code, out, err = v.auv('topic', 'echo', f'{NS}/odom', '--once', '--timeout', '20')
    assert code == 0, err
    text, sep, rest = out.partition('\n---\n')
    assert sep and rest == ''
    msg = yaml.safe_load(text)
    assert msg['header']['frame_id'] == 'world_ned' and len(msg['pose']['covariance']) == 36
    assert math.isfinite(msg['pose']['pose']['position']['z'])
    code, out, err = v.auv('topic', 'echo', 'odom', '--ns', NS, '--once', '--field', 'pose.nope')
    assert code == 1 and "has no field 'nope'" in err, err

    code, out, err = v.auv('topic', 'hz', 'odom', '--ns', NS, '--duration', '5')
    assert code == 0, err
    rates = [float(x) for x in re.findall(r'average rate: ([0-9.]+)', out)]
    stats = re.findall(r'min: ([0-9.]+)s max: ([0-9.]+)s std dev: ([0-9.]+)s window: (\d+)', out)
    assert rates and stats, out
    # publish_rate is 50 Hz here (100 by default); the band is loose because a plant on a
    # loaded machine falls behind its publish rate (the rate is what arrives, as ros2 topic hz)
    assert 15.0 <= rates[-1] <= 65.0, out
    lo, hi, std, window = stats[-1]
    assert float(lo) <= 1 / rates[-1] <= float(hi) and int(window) > 50


def test_topic_pub_reaches_the_controller_and_bad_input_is_refused(vehicle):
    v = vehicle
    code, out, err = v.auv('topic', 'pub', 'setpoint/depth', 'std_msgs/msg/Float64',
                           '{data: 7.25}', '--once', '--ns', NS)
    assert code == 0, err
    assert 'publishing #1: std_msgs.msg.Float64(data=7.25)' in out
    wait_log(v, 'depth_controller', r'new depth setpoint 7\.25')
    for args, reason in (
            (['std_msgs/msg/Float32', '{data: 1.0}'], 'carries std_msgs/msg/Float64'),
            (['std_msgs/msg/Float64', '{dat: 1.0}'], "has no field 'dat'"),
            (['std_msgs/msg/Float64', '{data: deep}'], 'expected a number'),
            (['std_msgs/msg/Nope', '{}'], "has no message 'Nope'")):
        code, out, err = v.auv('topic', 'pub', 'setpoint/depth', *args, '--once', '--ns', NS)
        assert code == 1 and reason in err, (args, err)
    assert 'new depth setpoint 1' not in v.log('depth_controller')


def test_echo_matches_a_latched_publisher(vehicle):
    """A setpoint published before ``echo`` starts arrives: echo asks for transient local because
    the publisher offers it (with ros2cli's plain sensor_data profile it would not)."""
    v = vehicle
    v.start('setpoint', [AUV, 'setpoint', 'depth', '6.5', '--ns', NS, '--keep-alive', '60'])
    wait_log(v, 'setpoint', r'published /auv7/setpoint/depth = 6\.5')
    code, out, err = v.auv('topic', 'echo', 'setpoint/depth', '--ns', NS, '--once', '--field',
                           'data', '--timeout', '20')
    assert (code, out) == (0, '6.5\n---\n'), err
    stop_process(v.procs['setpoint'])


def test_node_list_and_info(vehicle):
    v = vehicle
    code, out, err = v.auv('node', 'list', '--spin-time', '4')
    assert code == 0, err
    assert out.splitlines() == [CTL, f'{NS}/plant']  # the CLI's own node is hidden
    code, out, err = v.auv('node', 'info', 'depth_controller', '--ns', NS, '--spin-time', '3')
    assert code == 0, err
    sections = {}
    current = None
    for line in out.splitlines()[1:]:
        if line.startswith('  ') and not line.startswith('    '):
            current = line.strip().rstrip(':')
            sections[current] = []
        else:
            sections[current].append(line.strip())
    assert out.splitlines()[0] == CTL
    assert f'{NS}/odom: nav_msgs/msg/Odometry' in sections['Subscribers']
    assert f'{NS}/actuators/cmd: sensor_msgs/msg/JointState' in sections['Publishers']
    assert f'{CTL}/set_parameters: rcl_interfaces/srv/SetParameters' in \
        sections['Service Servers']
    assert list(sections) == ['Subscribers', 'Publishers', 'Service Servers', 'Service Clients',
                              'Action Servers', 'Action Clients']
    code, out, err = v.auv('node', 'info', '/plantx', '--timeout', '1')
    assert code == 1 and "Unable to find node '/plantx'" in err, err
