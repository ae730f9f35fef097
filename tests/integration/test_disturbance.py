"""Disturbances at run time over DDS (issue 13 part 6): the real plant and the three ADRC
controllers on sim time at real-time pace; a mission's ``plant:`` step switches a 0.3 m/s cross
current on. (Not lockstep: a lockstep graph runs several times faster than real time, and the
in-test probe, a Python executor taking ~1000 messages per simulated second, then lost most of the
samples around the step on a busy machine -- 7 of 140 in a CI run.)

* the mission player reports the step accepted by ``/plant`` and the mission completes (exit 0);
* the plant logs the change once at INFO and reports the new current on ``/diagnostics``;
* the ground truth drifts east only after the change while the heading is held, and the heading
  loop's ESO disturbance estimate (``heading_controller/debug`` ``eso_z3``) answers the step of
  the relative flow at once, then returns to its level as the vehicle moves with the water;
* the plant refuses NaN, out-of-range and read-only values with the reason (the old value stays),
  and a mission step the plant refuses fails the mission with the plant's reason;
* sensor noise switched on at run time reaches odom (not the truth) with its covariance.
"""
import math
import re
import time

from diagnostic_msgs.msg import DiagnosticArray
from nav_msgs.msg import Odometry
import numpy as np
import pytest
import rclpy
from rclpy.executors import SingleThreadedExecutor
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray

from auv_msgs_py import convert, qos, topics
from tests.e2e.util import diag_values, exe, run_cli
from tests.integration.test_bringup import FAKE
from tests.support.probe import Probe

pytestmark = [pytest.mark.ros, pytest.mark.slow]

MISSION = '''\
mission:
  name: current_on
  steps:
    - set: {speed: 1.5, heading_deg: 0.0, depth: 5.0}
    - hold: 12.0
    - plant: {current_east: 0.3}
    - hold: 15.0
'''


def test_a_mission_step_switches_a_cross_current_on_and_adrc_answers(procs, ros_domain,
                                                                      tmp_path):
    probe = Probe(ros_domain)
    # deep queues: a probe that falls behind on a loaded machine must not drop what it compares
    deep = qos.QosSpec('reliable', 'volatile', 1000)
    try:
        probe.subscribe(topics.ODOM_GROUND_TRUTH, Odometry, spec=deep)
        probe.subscribe(topics.debug_topic('heading'), Float64MultiArray, spec=deep)
        probe.subscribe(topics.ACTUATORS_CMD, JointState, spec=deep)
        probe.subscribe(topics.DIAGNOSTICS, DiagnosticArray)
        for c in ('speed_controller', 'depth_controller', 'heading_controller'):
            procs.start(c, [exe(c), '--ros-args', '-p', 'use_sim_time:=true'])
        procs.start('plant', [exe('plant'), '--ros-args', '-p', 'real_time_factor:=1.0',
                              '-p', 'use_sim_time:=true', '-p', 'publish_rate:=50.0',
                              '-p', 'initial_speed:=1.5', '-p', 'initial_depth:=5.0'])
        # the mission starts only once this probe receives the heading debug and the truth: a
        # probe whose DDS match came late (seen: ~3 s of wall time, many more of lockstep
        # time) would miss the samples before the change
        assert probe.wait_for(lambda: probe.received(topics.debug_topic('heading'))
                              and probe.received(topics.ODOM_GROUND_TRUTH), 60), \
            procs.log('plant')[-2000:]
        path = tmp_path / 'current_on.yaml'
        path.write_text(MISSION)
        code, text = run_cli([exe('mission_player'), str(path), '--exit-when-done',
                              '--confirm-timeout', '20', '--ros-args', '-p',
                              'use_sim_time:=true'], procs.env(), timeout=400)
        assert code == 0, text + procs.log('plant')[-3000:]
        assert 'step 3/4: plant current_east 0.3 accepted by /plant' in text, text
        assert "mission 'current_on' complete" in text, text

        # the plant: one INFO line for the change, at a simulated time the truth is aligned to
        plant_log = procs.log('plant')
        changes = re.findall(r'\[INFO\].*disturbance changed at t=([0-9.]+) s '
                             r'\(current_east 0\.0 -> 0\.3\): now current NED \(0, 0\.3, 0\) '
                             r'm/s, sensor noise off', plant_log)
        assert len(changes) == 1, plant_log[-3000:]
        t_change = float(changes[0])
        # the step comes after the mission's 12 s hold of simulated time, counted from the
        # player's own start (its first odom on the started sim clock)
        [t_start] = [float(x) for x in re.findall(
            r"mission 'current_on' started at ([0-9.]+) s \(node clock\)", text)]
        assert 12.0 <= t_change - t_start <= 14.0, (t_start, t_change)
        assert probe.wait_for(lambda: any(
            v.get('current_ned_mps') == '0,0.3,0' and v.get('disturbance_changes') == '1'
            and 'current NED (0, 0.3, 0) m/s' in v.get('disturbance', '')
            for *_, v in diag_values(probe, '/plant')), 10), diag_values(probe, '/plant')[-1:]

        # over DDS the plant refuses bad values with the reason and keeps the old one
        for values, reason in (({'current_east': math.nan}, 'current_east'),
                               ({'current_east': 5.0}, 'current_east'),
                               ({'noise_depth_std': -1.0}, 'noise_depth_std'),
                               ({'seed': 5}, 'read-only parameter: seed')):
            [(ok, why)] = probe.set_parameters('/plant', values)
            assert not ok and reason in why, (values, why)
        assert probe.get_parameters('/plant', ['current_east']) == [0.3]

        # the writable timing parameters take effect: the plant reports the values it applies
        assert probe.set_parameters('/plant', {'cmd_timeout': 1.25, 'max_lead': 0.4,
                                               'lockstep_timeout': 7.5}) == [(True, '')] * 3
        assert probe.wait_for(lambda: any(
            (v.get('cmd_timeout_s'), v.get('max_lead_s'), v.get('lockstep_timeout_s')) ==
            ('1.25', '0.4', '7.5') for *_, v in diag_values(probe, '/plant')), 10), \
            diag_values(probe, '/plant')[-1:]
        [(ok, why)] = probe.set_parameters('/plant', {'cmd_timeout': -1.0})
        assert not ok, why

        # sensor noise switched on at run time: odom leaves the truth, with the new covariance
        probe.subscribe(topics.ODOM, Odometry)
        assert probe.set_parameters('/plant', {'noise_depth_std': 0.05, 'noise': True}) == \
            [(True, ''), (True, '')]
        assert probe.wait_for(lambda: sum(m.pose.covariance[14] == pytest.approx(0.05 ** 2)
                                          for _, m in probe.received(topics.ODOM)) > 50, 30)

        def errors():
            """Noisy odom minus the truth of the same steps (the truth's deep queue may lag)."""
            noisy = {convert.stamp_to_ns(m.header.stamp): m.pose.pose.position.z
                     for _, m in probe.received(topics.ODOM) if m.pose.covariance[14] > 0}
            exact = {convert.stamp_to_ns(m.header.stamp): m.pose.pose.position.z
                     for _, m in probe.received(topics.ODOM_GROUND_TRUTH)}
            return [noisy[k] - exact[k] for k in noisy if k in exact]
        err = probe.wait_for(lambda: len(errors()) > 20 and errors(), 30)
        assert len(err) > 20 and 0.02 < np.std(err) < 0.1, (len(err), np.std(err))

        # a plant step the plant refuses fails the mission, with the plant's reason: the
        # player in this process, its mission built past the file check (as a plant of another
        # version would refuse it)
        refused = refuse_through_the_player(ros_domain)
        assert refused.startswith('step 1/1: plant current_east nan not applied: refused by '
                                  '/plant:'), refused
        assert 'current_east' in refused and 'nan' in refused, refused
        truth = [convert.parse_odometry(m) for _, m in probe.received(topics.ODOM_GROUND_TRUTH)]
        rudder = [(convert.stamp_to_ns(m.header.stamp) * 1e-9, m.position[0])
                  for _, m in probe.received(topics.ACTUATORS_CMD) if m.name[0] == 'rudder']
        debug = [convert.parse_debug(m) for _, m in probe.received(topics.debug_topic('heading'))]
    finally:
        probe.close()

    t = np.array([s.t for s in truth])
    east = np.array([s.position[1] for s in truth])
    psi = np.array([s.euler[2] for s in truth])
    before = (t > t_start + 3.0) & (t < t_change)
    after = t > t_change + 10.0
    assert before.sum() > 50 and after.sum() > 50, (t.min(), t.max())
    # no drift before; then the water carries the vehicle east while the heading is held
    assert np.max(np.abs(east[before])) < 0.2, east[before].max()
    drift = east[after][-1] - east[t <= t_change][-1]
    assert drift > 2.0, drift
    assert np.max(np.abs(np.degrees(psi[after]))) < 3.0

    # the heading ESO's total-disturbance estimate answers the step. The debug samples carry no
    # stamp; each goes with the rudder command of its step, whose stamp is the state's and whose
    # value is the debug's `u` (stamp_debug). Placing them by receipt times blurred by seconds
    # of lockstep time on a loaded machine: 16 samples where 140 were due.
    zt, zv = stamp_debug(debug, rudder)
    z_before = zv[(zt > t_change - 3.0) & (zt < t_change - 0.2)]
    z_step = zv[(zt >= t_change) & (zt < t_change + 2.0)]
    z_late = zv[zt > t_change + 10.0]
    assert len(z_before) > 20 and len(z_step) > 10 and len(z_late) > 20, \
        (len(z_before), len(z_step), len(z_late))
    level, calm = np.mean(z_before), np.std(z_before)
    # the step of the water's velocity relative to the hull is a yaw-moment step the ESO picks
    # up at once (measured with the noise-aware gains, omega_o 3.9 rad/s: 0.22 rad/s^2 against a
    # 0.009 spread before, 24x; with the earlier omega_o of 20.8: 0.7 against 0.002) ...
    peak = np.max(np.abs(z_step - level))
    assert peak > 0.1 and peak > 10 * calm, (level, calm, peak)
    # ... and, as the vehicle comes to move with the water, the uniform current leaves no
    # lasting moment: the estimate returns to its level (a drift, not a torque, remains)
    assert abs(np.mean(z_late) - level) < 0.2 * peak, (level, np.mean(z_late), peak)


def stamp_debug(debug, commands):
    """
    ``(stamps [s], eso_z3)`` of the debug samples matched to their step's command.

    ``debug``: parsed debug samples; ``commands``: ``(stamp, value)`` of the same loop's
    commands. A debug sample's ``u`` is the value of its step's command; a value that occurs
    exactly once on each side identifies the pair (repeated values -- a saturated or still
    rudder -- are left out, as are samples whose twin was lost).
    """
    import collections
    n_cmd = collections.Counter(v for _, v in commands)
    n_dbg = collections.Counter(d['u'] for d in debug)
    stamp_of = {v: t for t, v in commands if n_cmd[v] == 1}
    pairs = sorted((stamp_of[d['u']], d['eso_z3']) for d in debug
                   if n_dbg[d['u']] == 1 and d['u'] in stamp_of)
    # (a probe that falls behind loses samples of both topics -- the writers keep 10 -- so not
    # every sample has its twin; most that arrived in pairs are unambiguous)
    assert len(pairs) >= 0.5 * min(len(debug), len(commands)), (
        len(pairs), len(debug), len(commands))
    return np.array([p[0] for p in pairs]), np.array([p[1] for p in pairs])


def refuse_through_the_player(domain):
    from auv_bringup_scripts.mission import Mission, Step
    from auv_bringup_scripts.nodes.mission_player import MissionPlayer
    ctx = rclpy.Context()
    rclpy.init(context=ctx, domain_id=domain)
    mission = Mission('refused', (Step('plant', 2, plant={'current_east': math.nan}),))
    node = MissionPlayer(mission, exit_when_done=True, confirm_timeout=20.0, context=ctx)
    ex = SingleThreadedExecutor(context=ctx)
    ex.add_node(node)
    try:
        deadline = time.monotonic() + 60
        while node.finished is None and time.monotonic() < deadline:
            ex.spin_once(timeout_sec=0.1)
        assert node.finished == 1, node.runner.status
        return node.runner.reason
    finally:
        ex.shutdown()
        node.destroy_node()
        rclpy.try_shutdown(context=ctx)


def test_a_plant_step_without_a_plant_fails_the_mission_naming_what_is_missing(procs, tmp_path):
    path = tmp_path / 'no_plant.yaml'
    path.write_text('steps:\n  - plant: {current_east: 0.3}\n  - hold: 0.5\n')
    # the mission clock starts at the first odom: a stand-in (/fake_node) publishes it, and
    # there is no /plant
    procs.python('odom', FAKE, '--plant', '--rate', '20')
    code, text = run_cli([exe('mission_player'), str(path), '--exit-when-done',
                          '--confirm-timeout', '2'], procs.env(), timeout=120)
    assert code == 1, text
    assert ('mission failed: step 1/2: plant current_east 0.3 not applied: no /plant parameter '
            'service within 2 s (is the plant running in this ROS domain and namespace?)') \
        in text, text
    assert 'Traceback' not in text
