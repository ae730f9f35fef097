"""Confirmed setpoints with the real controller nodes over DDS (issue 11 part 1, issue 14 part 4).

* ``auv setpoint`` succeeds only when ``<ns>/<kind>_controller`` reports the value on
  ``<kind>_controller/active_setpoint``; otherwise it exits 1 naming the missing node, the
  controller's refusal with its reason, or the missing plant of ``--wait``;
* a publisher with exactly ros2cli's ``ros2 topic pub`` default profile (reliable, volatile, keep
  last 10) is applied and confirmed; a transient-local publisher, whose samples reach both of the
  controller's subscriptions, is applied, logged and reported once;
* ``--ramp`` goes through the same confirmation and the controller does not log every step at INFO;
* the mission player fails a mission whose setpoint is not confirmed, saying why.

The 20-setpoints-in-a-row test under a recorder and a busy core is in
``tests/e2e/test_setpoint_delivery.py`` (serial).
"""
import re
import time

import pytest
from rclpy.qos import QoSPresetProfiles
from std_msgs.msg import Float64

from auv_msgs_py import qos, topics
from tests.e2e.util import AUV, exe, run_cli
from tests.integration.test_bringup import FAKE

pytestmark = pytest.mark.ros

LATCHED_DEEP = qos.QosSpec('reliable', 'transient_local', 100)


def ns_args(ns):
    return ['--ros-args', '-r', f'__ns:={ns}'] if ns else []


def values(probe, topic):
    return [m.data for _, m in probe.received(topic)]


def controller_up(probe, name):
    return probe.wait_for(lambda: name in {f'{ns.rstrip("/")}/{n}' for n, ns in
                                           probe.node.get_node_names_and_namespaces()}, 60)


def test_missing_vehicle_two_vehicles_refusal_and_wait_without_plant(procs, probe):
    for ns in ('/auv1', '/auv2'):
        procs.start(f'speed{ns[1:]}', [exe('speed_controller'), *ns_args(ns)])
    # another subscriber of the missing vehicle's topic (as a recorder is): it counts for nothing
    probe.subscribe('/auv3/setpoint/speed', Float64, spec=LATCHED_DEEP)
    for ns in ('/auv1', '/auv2'):
        probe.subscribe(f'{ns}/{topics.active_setpoint_topic("speed")}', Float64,
                        spec=LATCHED_DEEP)
        assert controller_up(probe, f'{ns}/speed_controller'), procs.log(f'speed{ns[1:]}')
    env, dom = procs.env(), procs.domain_id

    # two vehicles at once, each confirmed by its own controller
    runs = {ns: procs.start(f'set{ns[1:]}', [AUV, 'setpoint', 'speed', v, '--ns', ns])
            for ns, v in (('/auv1', '1.0'), ('/auv2', '1.2'))}
    for ns, p in runs.items():
        assert p.wait(timeout=60) == 0, procs.log(f'set{ns[1:]}')
        assert f'confirmed by {ns}/speed_controller: active speed setpoint' in \
            procs.log(f'set{ns[1:]}')
    assert probe.wait_for(lambda: values(probe, '/auv1/speed_controller/active_setpoint')
                          == [1.0], 5)
    assert probe.wait_for(lambda: values(probe, '/auv2/speed_controller/active_setpoint')
                          == [1.2], 5)

    # no such vehicle: non-zero, naming the node that is missing and the ones that are there
    code, text = run_cli([AUV, 'setpoint', 'speed', '1.0', '--ns', '/auv3'], env)
    assert code == 1, text
    assert (f'error: no /auv3/speed_controller in ROS domain {dom} (seen: /auv1/speed_controller,'
            ' /auv2/speed_controller; wrong --ns?); the speed setpoint is not applied') in text
    assert values(probe, '/auv3/setpoint/speed') == [1.0]  # the other subscriber did get it

    # refused by the controller (beyond this vehicle's top speed): its reason, at once
    t0 = time.monotonic()
    code, text = run_cli([AUV, 'setpoint', 'speed', '2.0', '--ns', '/auv1',
                          '--confirm-timeout', '60'], env)
    assert code == 1, text
    assert time.monotonic() - t0 < 40, 'the refusal waited for the confirmation timeout'
    assert re.search(r'error: refused by /auv1/speed_controller: setpoint/speed: 2\.0 is outside '
                     r'the allowed range \[0, 1\.569\d*\] m/s; its active setpoint stays '
                     r'1\.00 m/s; the speed setpoint is not applied', text), text

    # --wait without a plant: says so after a few seconds, not after --timeout
    t0 = time.monotonic()
    code, text = run_cli([AUV, 'setpoint', 'speed', '1.1', '--ns', '/auv1', '--wait',
                          '--timeout', '120'], env, timeout=100)
    assert code == 1, text
    assert 'confirmed by /auv1/speed_controller' in text, text
    assert (f'error: no odom on /auv1/odom after 5 s: is the plant running in ROS domain '
            f'{dom}?') in text, text
    assert time.monotonic() - t0 < 60
    assert 'Traceback' not in text


def test_ros2cli_default_qos_duplicates_and_ramp(procs, probe):
    procs.start('speed_controller', [exe('speed_controller')])
    procs.python('plant', FAKE, '--plant', '--rate', '20', '--tau', '0.3')
    active = topics.active_setpoint_topic('speed')
    probe.subscribe(active, Float64, spec=LATCHED_DEEP)
    assert controller_up(probe, '/speed_controller'), procs.log('speed_controller')

    def log_lines(pattern):
        return re.findall(pattern, procs.log('speed_controller'))

    # exactly ros2cli's `ros2 topic pub` profile (ros2topic: add_qos_arguments(..., 'default'))
    profile = QoSPresetProfiles.get_from_short_key('default')
    pub = probe.node.create_publisher(Float64, topics.SETPOINT_SPEED, profile)
    # like `ros2 topic pub --once`: wait for a matching subscription, then publish
    assert probe.wait_for(lambda: pub.get_subscription_count() >= 1, 20), \
        'the controller does not match a volatile publisher'
    pub.publish(Float64(data=1.1))
    assert probe.wait_for(lambda: values(probe, active) == [1.1], 10), values(probe, active)
    # `ros2 topic pub` without --once repeats its message every second: nothing new
    for _ in range(2):
        pub.publish(Float64(data=1.1))
        time.sleep(0.3)
    # the contract's transient-local publisher reaches both subscriptions: one sample, once
    probe.publish_setpoint('speed', 0.9)
    assert probe.wait_for(lambda: values(probe, active) == [1.1, 0.9], 10), values(probe, active)
    probe.publish_setpoint('speed', 5.0)
    assert probe.wait_for(lambda: log_lines(r'setpoint refused: setpoint/speed: 5\.0'), 10)
    time.sleep(1.0)
    assert len(log_lines(r'new speed setpoint 1\.1\b')) == 1
    assert len(log_lines(r'new speed setpoint 0\.9\b')) == 1
    assert len(log_lines(r'setpoint refused')) == 1
    # the active value again: nothing new (and the fake plant, which took 5.0, follows 0.9)
    probe.publish_setpoint('speed', 0.9)
    time.sleep(2.0)
    assert values(probe, active) == [1.1, 0.9]
    assert len(log_lines(r'new speed setpoint 0\.9\b')) == 1
    assert 'incompatible' not in procs.log('speed_controller')

    # --ramp: confirmed like a step; at INFO the first value and one closing line (a few more
    # if this loaded machine stalls the ramp for more than the controller's 0.5 s burst gap)
    before = len(log_lines(r'\[INFO\].*new speed setpoint'))
    code, text = run_cli([AUV, 'setpoint', 'speed', '1.5', '--ramp', '0.3'], procs.env())
    assert code == 0, text
    assert re.search(r'ramping /setpoint/speed from 0\.\d\d m/s to 1\.50 m/s at 0\.3 m/s', text)
    assert 'confirmed by /speed_controller: active speed setpoint 1.50 m/s' in text, text
    ramp = values(probe, active)[2:]
    assert len(ramp) >= 15 and ramp[-1] == 1.5 and ramp == sorted(ramp), ramp
    assert probe.wait_for(lambda: log_lines(r'new speed setpoint 1\.5 \(last of (\d+) changes'),
                          5), procs.log('speed_controller')[-2000:]
    n = int(log_lines(r'new speed setpoint 1\.5 \(last of (\d+) changes')[-1])
    info = len(log_lines(r'\[INFO\].*new speed setpoint')) - before
    assert n >= 5 and 2 <= info <= 4, (n, info, len(ramp))


def test_mission_player_fails_a_step_its_controller_does_not_confirm(procs, tmp_path, probe):
    procs.start('depth_controller', [exe('depth_controller'), '--ros-args', '-p',
                                     'max_depth:=20.0'])
    procs.python('plant', FAKE, '--plant', '--rate', '20')
    assert controller_up(probe, '/depth_controller'), procs.log('depth_controller')
    env, dom = procs.env(), procs.domain_id

    def play(name, steps):
        path = tmp_path / f'{name}.yaml'
        path.write_text(f'mission:\n  name: {name}\n  steps:\n{steps}')
        return run_cli([exe('mission_player'), str(path), '--exit-when-done',
                        '--confirm-timeout', '5'], env)

    code, text = play('ok', '    - set: {depth: 5.0}\n    - hold: 0.2\n')
    assert code == 0, text
    assert 'step 1/2: depth 5 m confirmed by /depth_controller' in text, text
    code, text = play('refused', '    - set: {depth: 50.0}\n    - hold: 0.5\n')
    assert code == 1, text
    assert ('mission failed: step 1/2: depth 50 m not applied: refused by /depth_controller: '
            'setpoint/depth: 50.0 is outside the allowed range [0, 20] m; its active setpoint '
            'stays 5 m') in text, text
    code, text = play('missing', '    - set: {heading_deg: 90}\n    - hold: 0.5\n')
    assert code == 1, text
    assert (f'mission failed: step 1/2: heading 90 deg not applied: no /heading_controller in '
            f'ROS domain {dom}') in text, text
    assert 'Traceback' not in text
