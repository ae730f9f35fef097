"""Frames over DDS: per-vehicle frame ids, odom covariance from the noise model, odom/enu, and
controllers driven by odometry from another navigation source (configured frame ids).
"""
import os
import sys

from diagnostic_msgs.msg import DiagnosticArray
from nav_msgs.msg import Odometry
import numpy as np
import pytest
from sensor_msgs.msg import JointState

from auv_msgs_py import convert, frames, topics

pytestmark = pytest.mark.ros
BIN = os.path.dirname(sys.executable)


def test_plant_frames_covariance_and_enu_view(procs, probe):
    ns = '/auv1'
    names = {t: f'{ns}/{t}' for t in (topics.ODOM, topics.ODOM_GROUND_TRUTH, topics.ODOM_ENU)}
    for name in names.values():
        probe.subscribe(name, Odometry)
    procs.start('plant', [os.path.join(BIN, 'plant'), '--ros-args', '-r', f'__ns:={ns}',
                          '-p', 'noise:=true', '-p', 'publish_enu:=true',
                          '-p', 'initial_speed:=1.0', '-p', 'initial_heading:=0.5'])
    assert probe.wait_for(lambda: all(len(probe.received(n)) > 5 for n in names.values()), 60), \
        procs.log('plant')
    odom = {convert.stamp_to_ns(m.header.stamp): m for _, m in probe.received(names['odom'])}
    truth = probe.last(names[topics.ODOM_GROUND_TRUTH])
    assert (truth.header.frame_id, truth.child_frame_id) == ('world_ned', 'auv1/base_link_frd')
    assert not any(truth.pose.covariance) and not any(truth.twist.covariance)
    m = next(iter(odom.values()))
    assert (m.header.frame_id, m.child_frame_id) == ('world_ned', 'auv1/base_link_frd')
    # the plant's default noise std (auv_model.nodes.plant PARAMETERS): variance on the diagonal
    pose, twist = np.reshape(m.pose.covariance, (6, 6)), np.reshape(m.twist.covariance, (6, 6))
    np.testing.assert_allclose(np.diag(pose), [0, 0, 0.02 ** 2] + [0.002 ** 2] * 3)
    np.testing.assert_allclose(np.diag(twist), [0.01 ** 2] * 3 + [0.002 ** 2] * 3)
    assert not (pose - np.diag(np.diag(pose))).any()
    # odom/enu: the same measurement (same stamp) in REP-103 frames
    odom = {convert.stamp_to_ns(m.header.stamp): m for _, m in probe.received(names['odom'])}
    enu = next(m for _, m in probe.received(names[topics.ODOM_ENU])
               if convert.stamp_to_ns(m.header.stamp) in odom)
    assert (enu.header.frame_id, enu.child_frame_id) == ('world_enu', 'auv1/base_link')
    ned = odom[convert.stamp_to_ns(enu.header.stamp)]
    s_ned = convert.parse_odometry(ned)
    s_enu = convert.parse_odometry(enu, 'world_enu', 'auv1/base_link')
    np.testing.assert_allclose(s_enu.position, frames.ned_to_enu_position(s_ned.position))
    # ENU yaw = 90 deg - NED heading (here ~0.5 rad)
    assert abs(frames.wrap_angle(s_enu.euler[2] - (np.pi / 2 - s_ned.euler[2]))) < 1e-9
    np.testing.assert_allclose(np.diag(np.reshape(enu.pose.covariance, (6, 6))), np.diag(pose))


def test_controller_follows_external_navigation_frames_and_refuses_others(procs, probe):
    """A depth controller configured for a navigation source's frames answers its odometry and
    drops (with a warning naming the parameters) odometry in other frames."""
    cmd = topics.ACTUATORS_CMD
    probe.subscribe(cmd, JointState)
    probe.subscribe(topics.DIAGNOSTICS, DiagnosticArray)
    procs.start('depth_controller', [os.path.join(BIN, 'depth_controller'), '--ros-args',
                                     '-p', 'frame_id:=nav_ned', '-p', 'child_frame_id:=ins/frd'])
    assert probe.wait_subscribers(topics.ODOM, 1, 60), procs.log('depth_controller')
    probe.publish_setpoint('depth', 5.0)

    def odom(stamp_ns, frame, child):
        return convert.build_odometry([0, 0, 1.0], [1, 0, 0, 0], [1.0, 0, 0, 0, 0, 0], stamp_ns,
                                      frame_id=frame, child_frame_id=child)

    def answered(stamp_ns):
        return any(convert.stamp_to_ns(m.header.stamp) == stamp_ns for _, m in probe.received(cmd))
    good = 1_000_000_000
    for k in range(50):  # until the controller (discovery) answers one
        probe.publish(topics.ODOM, Odometry, odom(good + k, 'nav_ned', 'ins/frd'))
        if probe.wait_for(lambda: answered(good + k), 0.2):
            break
    assert answered(good + k), procs.log('depth_controller')
    bad = [(5_000_000_000, 'world_ned', 'ins/frd'), (5_000_000_001, 'nav_ned', 'base_link_frd')]
    for stamp, frame, child in bad:
        probe.publish(topics.ODOM, Odometry, odom(stamp, frame, child))
    last_good = 9_000_000_000  # a good one after the bad ones: both were seen and dropped
    probe.publish(topics.ODOM, Odometry, odom(last_good, 'nav_ned', 'ins/frd'))
    assert probe.wait_for(lambda: answered(last_good), 10)
    assert not any(answered(s) for s, _, _ in bad)
    log = procs.log('depth_controller')
    assert "header.frame_id: 'world_ned' is not 'nav_ned'" in log
    assert 'set the frame_id / child_frame_id parameters' in log

    def refused():
        for _, arr in probe.received(topics.DIAGNOSTICS):
            for st in arr.status:
                if st.name == '/depth_controller':
                    v = {kv.key: kv.value for kv in st.values}.get('refused_odom')
                    if v is not None and int(v) >= 2:
                        return True
        return False
    assert probe.wait_for(refused, 10)


def test_bad_frame_parameter_is_refused_at_start(procs):
    p = procs.start('ctl', [os.path.join(BIN, 'depth_controller'), '--ros-args',
                            '-p', 'child_frame_id:=/auv1/base_link_frd'])
    assert p.wait(timeout=60) == 2
    log = procs.log('ctl')
    assert "child_frame_id: '/auv1/base_link_frd' is not a valid frame id" in log
    assert 'Traceback' not in log


def test_plant_publishes_tf_per_vehicle(procs, probe):
    """/tf (when `make tf2` generated tf2_msgs): world_ned -> <ns>/base_link_frd of each plant,
    the odom pose, with tf2_ros' broadcaster QoS."""
    tf2_msgs = pytest.importorskip('tf2_msgs.msg', reason='tf2_msgs not generated (make tf2)')
    from auv_msgs_py import qos
    probe.subscribe(topics.TF, tf2_msgs.TFMessage, qos.TF)
    probe.subscribe(f'/auv2/{topics.ODOM}', Odometry)
    for ns in ('/auv1', '/auv2'):
        procs.start(f'plant{ns[-1]}', [os.path.join(BIN, 'plant'), '--ros-args', '-r',
                                       f'__ns:={ns}', '-p', 'initial_depth:=3.0'])

    def children():
        return {t.child_frame_id for _, m in probe.received(topics.TF) for t in m.transforms}
    assert probe.wait_for(lambda: children() >= {'auv1/base_link_frd', 'auv2/base_link_frd'},
                          60), procs.log('plant1')
    assert probe.wait_for(lambda: probe.received(f'/auv2/{topics.ODOM}'), 10)
    odom = {convert.stamp_to_ns(m.header.stamp): m for _, m in
            probe.received(f'/auv2/{topics.ODOM}')}
    tfs = [t for _, m in probe.received(topics.TF) for t in m.transforms
           if t.child_frame_id == 'auv2/base_link_frd'
           and convert.stamp_to_ns(t.header.stamp) in odom]
    assert tfs and all(t.header.frame_id == 'world_ned' for t in tfs)
    o = odom[convert.stamp_to_ns(tfs[0].header.stamp)].pose.pose
    tr = tfs[0].transform
    assert (tr.translation.z, tr.rotation.w) == (o.position.z, o.orientation.w)
