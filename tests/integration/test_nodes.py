"""The plant and the three controllers as real processes over DDS (issue: ROS 2 nodes)."""
import math
import os
import subprocess
import sys
import time

from diagnostic_msgs.msg import DiagnosticArray
from nav_msgs.msg import Odometry
import numpy as np
import pytest
from sensor_msgs.msg import JointState

from auv_adrc_controller.runtime import format_value, loop_parameters, tuned_overrides
from auv_msgs_py import convert, topics

pytestmark = pytest.mark.ros
BIN = os.path.dirname(sys.executable)
CONTROLLERS = ('speed_controller', 'depth_controller', 'heading_controller')


def exe(name):
    return os.path.join(BIN, name)


def start_vehicle(procs, ns='', plant_args=(), ctl_args=(), prefix=''):
    ros = ['--ros-args'] + (['-r', f'__ns:={ns}'] if ns else [])
    for c in CONTROLLERS:
        procs.start(f'{prefix}{c}', [exe(c), *ros, *ctl_args])
    procs.start(f'{prefix}plant', [exe('plant'), *ros, *plant_args])


def diag_levels(probe, node_name):
    out = []
    for t, arr in probe.received(topics.DIAGNOSTICS):
        for st in arr.status:
            if st.name == node_name:
                out.append((t, st.level, st.message))
    return out


def test_runtime_parameter_change_validated_and_applied(procs, probe):
    start_vehicle(procs, plant_args=['-p', 'initial_speed:=1.5'])
    probe.subscribe(topics.ODOM_GROUND_TRUTH, Odometry)
    assert probe.wait_for(lambda: len(probe.received(topics.ODOM_GROUND_TRUTH)) > 50, 30)
    ok = probe.set_parameters('/depth_controller', {'omega_c': 0.3})
    assert ok == [(True, '')]
    assert probe.get_parameters('/depth_controller', ['omega_c']) == [0.3]
    for bad, why in ((math.nan, 'not finite'), (-1.0, 'omega_c'), ('lqr', 'controller')):
        name = 'controller' if isinstance(bad, str) else 'omega_c'
        res = probe.set_parameters('/depth_controller', {name: bad})
        assert res[0][0] is False and why in res[0][1], res
    assert probe.get_parameters('/depth_controller', ['omega_c', 'controller']) == [0.3, 'adrc']
    # the loop keeps working: commands keep flowing after the refused changes
    probe.subscribe(topics.ACTUATORS_CMD, JointState)
    assert probe.wait_for(lambda: sum(1 for _, m in probe.received(topics.ACTUATORS_CMD)
                                      if m.name[0] == 'stern_plane') > 20, 10)
    for c in CONTROLLERS:
        assert procs.procs[c].poll() is None, procs.log(c)


# -- design parameters: auto or a number, the value in effect on /diagnostics (issue 12) --------
# A controller publishes its status once a second from the start, odom or not, and its parameter
# services answer from the start: these tests start controllers only.

#: The committed tuned values (config/tuned_gains.yaml) as /diagnostics writes them.
TUNED_OMEGA_C = format_value(tuned_overrides('adrc_improved', 'depth')['omega_c'])
TUNED_DEPTH_OMEGA_C = f'{TUNED_OMEGA_C} (tuned)'
TUNED_PID_KPZ = format_value(tuned_overrides('pid', 'depth')['pid.kpz'])
SET_OK = 'Set parameter successful'


def status_values(probe, node_name):
    """The key/value pairs of the latest /diagnostics status of ``node_name`` (or None)."""
    for _, arr in reversed(probe.received(topics.DIAGNOSTICS)):
        for st in arr.status:
            if st.name == node_name:
                return {kv.key: kv.value for kv in st.values}
    return None


def wait_in_effect(probe, node_name, expected, timeout=30.0):
    """Wait until the node reports every ``in_effect.<name>: value`` of ``expected``."""
    def seen():
        values = status_values(probe, node_name) or {}
        return all(values.get(f'in_effect.{k}') == v for k, v in expected.items())
    ok = probe.wait_for(seen, timeout)
    got = {k: v for k, v in (status_values(probe, node_name) or {}).items()
           if k.startswith('in_effect.')}
    assert ok, (expected, got)
    return got


def test_design_parameters_report_the_value_in_effect_and_its_source(procs, probe):
    probe.subscribe(topics.DIAGNOSTICS, DiagnosticArray)
    procs.start('auto', [exe('depth_controller'), '--ros-args', '-r', '__ns:=/a',
                         '-p', 'omega_c:=auto'])
    procs.start('pid', [exe('depth_controller'), '--ros-args', '-r', '__ns:=/p',
                        '-p', 'controller:=pid', '-p', 'pid.kd_theta:=0.0', '-p', 'td_r:=1'])
    got = wait_in_effect(probe, '/a/depth_controller', {'omega_c': TUNED_DEPTH_OMEGA_C,
                                                        'pid.kd_theta': '2 (derived)'})
    # one key per design parameter, every one with its source
    auto = [row[0] for row in loop_parameters('depth') if row[1] == 'auto']
    assert sorted(got) == sorted(f'in_effect.{k}' for k in auto), got
    assert all(v.endswith(('(set)', '(tuned)', '(derived)')) for v in got.values()), got
    wait_in_effect(probe, '/p/depth_controller', {
        'pid.kd_theta': '0 (set)',        # 0 is a gain, not "derived"
        'td_r': '1 (set)',                # an integer on the command line is a number
        'pid.kpz': f'{TUNED_PID_KPZ} (tuned)',    # the pid family's tuned default
        'omega_c': '0.254026 (derived)'})  # not tuned for pid: derived at u0
    assert probe.get_parameters('/a/depth_controller', ['omega_c', 'omega_o']) == ['auto', 'auto']
    assert probe.get_parameters('/p/depth_controller', ['pid.kd_theta']) == [0.0]
    assert f'tuned: omega_c={TUNED_OMEGA_C}' in procs.log('auto')  # the start-up line says so


def test_design_parameter_set_to_auto_after_a_number_goes_back(procs, probe):
    probe.subscribe(topics.DIAGNOSTICS, DiagnosticArray)
    procs.start('ctl', [exe('depth_controller')])

    def auv(*args):
        r = subprocess.run([exe('auv'), 'param', *args], env=procs.env(), capture_output=True,
                           text=True, timeout=60)
        return r.returncode, r.stdout.strip(), r.stderr.strip()

    wait_in_effect(probe, '/depth_controller', {'omega_c': TUNED_DEPTH_OMEGA_C})
    assert auv('get', '/depth_controller', 'omega_c') == (0, 'String value is: auto', '')
    assert auv('set', '/depth_controller', 'omega_c', '0.3')[:2] == (0, SET_OK)
    wait_in_effect(probe, '/depth_controller', {'omega_c': '0.3 (set)'})
    assert auv('get', '/depth_controller', 'omega_c')[1] == 'Double value is: 0.3'
    # refused with the parameter's name; the old value stays
    code, _, err = auv('set', '/depth_controller', 'omega_c', 'fast')
    assert code == 1 and "omega_c: expected auto or a finite number [rad/s], got 'fast'" in err
    code, _, err = auv('set', '/depth_controller', 'omega_c', 'true')
    assert code == 1 and 'omega_c: expected auto or a finite number [rad/s], got True' in err
    assert auv('get', '/depth_controller', 'omega_c')[1] == 'Double value is: 0.3'
    assert auv('set', '/depth_controller', 'omega_c', 'auto')[:2] == (0, SET_OK)
    wait_in_effect(probe, '/depth_controller', {'omega_c': TUNED_DEPTH_OMEGA_C})
    assert auv('get', '/depth_controller', 'omega_c')[1] == 'String value is: auto'
    assert procs.procs['ctl'].poll() is None, procs.log('ctl')


@pytest.mark.parametrize('value, reason', [
    ('fast', "omega_c: expected auto or a finite number [rad/s], got 'fast'"),
    ('true', 'omega_c: expected auto or a finite number [rad/s], got True'),
])
def test_bad_design_parameter_at_start_up_exits_2_naming_it(procs, value, reason):
    p = procs.start('ctl', [exe('depth_controller'), '--ros-args', '-p',
                            f'omega_c:={value}'])
    assert p.wait(timeout=60) == 2, procs.log('ctl')
    assert reason in procs.log('ctl'), procs.log('ctl')


def test_failsafe_when_plant_dies_and_recovery(procs, probe):
    probe.subscribe(topics.DIAGNOSTICS, DiagnosticArray)
    probe.subscribe(topics.ACTUATORS_CMD, JointState)
    start_vehicle(procs, plant_args=['-p', 'initial_speed:=1.5'])
    probe.publish_setpoint('depth', 5.0)
    # every loop tracking (has had odom) before the plant dies: a controller that never had a
    # state has nothing to fail safe from and commands nothing (seen once in CI: a controller
    # slow to start under load missed the plant entirely)
    for c in CONTROLLERS:
        assert probe.wait_for(lambda c=c: any(lv == convert.DIAG_OK for _, lv, _ in
                                              diag_levels(probe, f'/{c}')), 30), c
    procs.stop('plant')
    t_dead = time.monotonic()
    timeout = 0.5
    for c in CONTROLLERS:
        got = probe.wait_for(lambda c=c: [t for t, lv, _ in diag_levels(probe, f'/{c}')
                                          if lv == convert.DIAG_ERROR and t > t_dead], 5)
        assert got, f'{c} reported no ERROR after the plant died'
        # The tight bound (state_timeout + 0.2 s, from the controllers' own stamps) is checked
        # serially in tests/e2e/test_faults.py; here, next to other test workers, only that the
        # failsafe comes within a few seconds.
        assert got[0] - t_dead <= timeout + 2.5, f'{c}: ERROR after {got[0] - t_dead:.2f} s'
    def last_commands():
        last = {}
        for t, m in probe.received(topics.ACTUATORS_CMD):
            if t > t_dead + timeout + 0.25:
                last[m.name[0]] = (list(m.position) or list(m.velocity))[0]
        return last
    # every loop is (still) commanding neutral after its failsafe
    assert probe.wait_for(lambda: last_commands() == {'stern_plane': 0.0, 'rudder': 0.0,
                                                      'propeller': 0.0}, 15), last_commands()
    procs.start('plant2', [exe('plant'), '--ros-args', '-p', 'initial_speed:=1.5'])
    t_back = time.monotonic()
    for c in CONTROLLERS:
        assert probe.wait_for(lambda c=c: [t for t, lv, _ in diag_levels(probe, f'/{c}')
                                           if lv == convert.DIAG_OK and t > t_back], 20), c


def test_bad_setpoints_and_commands_are_refused_and_nodes_survive(procs, probe):
    start_vehicle(procs, plant_args=['-p', 'initial_speed:=1.5'])
    probe.subscribe(topics.ODOM, Odometry)
    assert probe.wait_for(lambda: len(probe.received(topics.ODOM)) > 20, 30)
    # one at a time: the latched setpoint QoS keeps only the last sample (depth 1)
    # ... so the next is sent only once the controller has refused the previous (its log)
    for kind, v in [('depth', x) for x in (math.nan, math.inf, -math.inf, -1.0, 1e6)] + \
            [('speed', math.nan), ('speed', 5.0), ('heading', math.inf)]:
        n = procs.log(f'{kind}_controller').count('setpoint refused')
        probe.publish_setpoint(kind, v)
        assert probe.wait_for(
            lambda: procs.log(f'{kind}_controller').count('setpoint refused') > n, 20), (kind, v)
    for bad in (JointState(name=['stern_plane'], position=[math.nan]),
                JointState(name=['rudder'], position=[math.inf]),
                JointState(name=['elevator'], position=[0.1]),
                JointState(name=['propeller'], velocity=[1e9])):
        probe.publish(topics.ACTUATORS_CMD, JointState, bad)
    assert probe.wait_for(lambda: 'actuators/cmd dropped' in procs.log('plant')
                          and 'saturated' in procs.log('plant'), 20), procs.log('plant')
    for name in ('plant', *CONTROLLERS):
        assert procs.procs[name].poll() is None, procs.log(name)
    log = procs.log('depth_controller')
    assert 'setpoint refused' in log and 'setpoint/depth: nan' in log
    assert 'setpoint/depth: 1000000.0 is outside the allowed range [0, 100] m' in log
    assert 'setpoint/speed: 5.0 is outside' in procs.log('speed_controller')
    probe.publish_setpoint('speed', 2.0)  # allowed by the contract, beyond this vehicle's top speed
    assert probe.wait_for(lambda: 'setpoint/speed: 2.0 is outside the allowed range [0, 1.569' in procs.log('speed_controller'), 5)
    plant_log = procs.log('plant')
    assert 'actuators/cmd dropped' in plant_log and 'not finite' in plant_log
    assert 'saturated' in plant_log
    # the valid part of the loop still runs: odom still flows
    n = len(probe.received(topics.ODOM))
    assert probe.wait_for(lambda: len(probe.received(topics.ODOM)) > n + 20, 5)


def test_two_namespaced_vehicles_do_not_cross_talk(procs, probe):
    start_vehicle(procs, ns='/auv1', prefix='a_', plant_args=['-p', 'initial_speed:=1.5'])
    start_vehicle(procs, ns='/auv2', prefix='b_',
                  plant_args=['-p', 'initial_speed:=1.5', '-p', 'initial_east:=50.0'])
    for ns in ('/auv1', '/auv2'):
        probe.subscribe(f'{ns}/{topics.ODOM_GROUND_TRUTH}', Odometry)
        probe.subscribe(f'{ns}/{topics.ACTUATORS_CMD}', JointState)
    probe.publish_setpoint('heading', math.radians(90), ns='/auv1')
    probe.publish_setpoint('heading', math.radians(-90), ns='/auv2')
    probe.publish_setpoint('speed', 1.5, ns='/auv1')
    probe.publish_setpoint('speed', 1.5, ns='/auv2')

    def heading(ns):
        m = probe.last(f'{ns}/{topics.ODOM_GROUND_TRUTH}')
        return None if m is None else convert.parse_odometry(m).euler[2]
    assert probe.wait_for(lambda: heading('/auv1') is not None and heading('/auv1') > 0.3 and
                          heading('/auv2') is not None and heading('/auv2') < -0.3, 40)
    e1 = convert.parse_odometry(probe.last(f'/auv1/{topics.ODOM_GROUND_TRUTH}')).position[1]
    e2 = convert.parse_odometry(probe.last(f'/auv2/{topics.ODOM_GROUND_TRUTH}')).position[1]
    assert e1 < 40 < e2  # each vehicle is its own plant
    # each vehicle's controllers answer only their own plant's stamps
    rudders1 = [m.position[0] for _, m in probe.received(f'/auv1/{topics.ACTUATORS_CMD}')
                if m.name[0] == 'rudder']
    rudders2 = [m.position[0] for _, m in probe.received(f'/auv2/{topics.ACTUATORS_CMD}')
                if m.name[0] == 'rudder']
    assert np.mean(rudders1[:50]) < 0 < np.mean(rudders2[:50])  # + rudder turns to port


def test_odom_before_the_first_clock_is_no_state_gap_nor_failsafe(procs, probe):
    """A sim-time controller whose odometry matched before its /clock (seen in CI under load).

    Its clock reads 0 until the first /clock, then jumps to the simulation's time; that jump is
    the clock starting, not a state that stopped coming: no gap, no FAILSAFE, no ERROR.
    """
    from rosgraph_msgs.msg import Clock
    probe.subscribe(topics.ACTUATORS_CMD, JointState)
    probe.subscribe(topics.DIAGNOSTICS, DiagnosticArray)
    procs.start('heading_controller', [exe('heading_controller'), '--ros-args',
                                       '-p', 'use_sim_time:=true'])
    stamp = [3_000_000_000]  # the simulation is 3 s in when this controller starts

    def send(clock):
        stamp[0] += 10_000_000
        if clock:
            probe.publish(topics.CLOCK, Clock, convert.build_clock(stamp[0]))
        probe.publish(topics.ODOM, Odometry, convert.build_odometry(
            [0, 0, 2.0], [1, 0, 0, 0], [1.5, 0, 0, 0, 0, 0], stamp[0]))
        time.sleep(0.01)

    def commands():
        return [m for _, m in probe.received(topics.ACTUATORS_CMD) if m.name[0] == 'rudder']
    deadline = time.monotonic() + 30
    while len(commands()) < 20 and time.monotonic() < deadline:
        send(clock=False)  # odom only: the controller runs on states, its clock still at 0
    assert len(commands()) >= 20, procs.log('heading_controller')
    for _ in range(200):   # 2 s with /clock: the watchdog runs, every state is received
        send(clock=True)
    assert probe.wait_for(lambda: commands()[-1].header.stamp.sec == stamp[0] // 10**9, 5)
    log = procs.log('heading_controller')
    assert 'state gap' not in log and 'FAILSAFE' not in log, log
    reports = [st for _, arr in probe.received(topics.DIAGNOSTICS) for st in arr.status
               if st.name == '/heading_controller']
    assert reports and all(st.level == convert.DIAG_OK for st in reports), [
        (st.level, st.message) for st in reports]
    assert {kv.key: kv.value for kv in reports[-1].values}['state_gaps'] == '0'
