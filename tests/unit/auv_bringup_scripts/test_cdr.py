"""Bags hold the exact CDR bytes rosbags (and ros2 bag) read: ``cdr.serialize_message`` and every
file-writing path (``auv sim -o``, ``BagWriter.write_message``, ``auv bag repair``).

rclpy's ``serialize_message`` returns Fast CDR's estimated length (a JointState with empty
``effort`` comes out 4-8 bytes long) with uninitialised padding; rosbags then refuses the message
("CDR message size mismatch").
"""
import os

from hypothesis import given, settings, strategies as st
import numpy as np
import pytest

from auv_bringup_scripts import cli
from auv_bringup_scripts.bag import cdr
from auv_bringup_scripts.bag.reader import iter_messages
from auv_bringup_scripts.bag.repair import salvage
from auv_bringup_scripts.bag.writer import BagWriter
from auv_bringup_scripts.verbs import sim as sim_verb
from auv_msgs_py import convert, topics
from tests.support.bagcheck import check_with_rosbags

TYPES = sorted(set(topics.TOPIC_TYPES.values()))


def rosbags_bytes(msg, type_name):
    """What rosbags serialises for the same message (deserialised from our bytes)."""
    from rosbags.typesys import get_typestore, Stores
    store = get_typestore(Stores.ROS2_JAZZY)
    return bytes(store.serialize_cdr(store.deserialize_cdr(cdr.serialize_message(msg),
                                                           type_name), type_name))


def contract_messages():
    """One message of every type of the contract, as the nodes build them."""
    return {
        'nav_msgs/msg/Odometry': convert.build_odometry(
            [1, 2, 3], [1, 0, 0, 0], np.arange(6.0), 5, frame_id='world_ned',
            child_frame_id='auv1/base_link_frd', pose_covariance=np.eye(6)),
        'sensor_msgs/msg/JointState': convert.build_joint_state(
            {'stern_plane': 0.1, 'rudder': -0.2, 'propeller': 3.0}, 7),
        'std_msgs/msg/Float64': convert.build_setpoint('depth', 5.0),
        'std_msgs/msg/Float64MultiArray': convert.build_debug(['e', 'z1', 'u'], [1, 2, 3]),
        'rosgraph_msgs/msg/Clock': convert.build_clock(123),
        'diagnostic_msgs/msg/DiagnosticArray': convert.build_diagnostics(
            'plant', convert.DIAG_WARN, 'slow', {'overruns': 3, 'rtf': 0.9}, 11),
    }


def test_every_contract_type_matches_rosbags():
    msgs = contract_messages()
    assert sorted(msgs) == TYPES
    for type_name, msg in msgs.items():
        assert cdr.serialize_message(msg) == rosbags_bytes(msg, type_name), type_name


def test_joint_command_is_exact_and_deterministic():
    """The failing case of the issue: a one-joint command (empty velocity and effort)."""
    msg = convert.build_joint_command('stern_plane', 0.1, 5)
    data = cdr.serialize_message(msg)
    assert len(data) == 60 and data == rosbags_bytes(msg, 'sensor_msgs/msg/JointState')
    assert all(cdr.serialize_message(msg) == data for _ in range(20))


#: Strings as rclpy can hand them to C: no surrogates (a UnicodeEncodeError in rclpy itself).
text = st.text(st.characters(blacklist_categories=('Cs',)), max_size=12)
names = st.lists(text, max_size=4)
floats = st.lists(st.floats(allow_nan=False), max_size=4)


@settings(max_examples=30, deadline=None)
@given(names, floats, floats, floats, text, st.integers(0, 2**31 - 1))
def test_joint_state_property(name, pos, vel, eff, frame, sec):
    from sensor_msgs.msg import JointState
    msg = JointState(name=name, position=pos, velocity=vel, effort=eff)
    msg.header.frame_id = frame
    msg.header.stamp.sec = sec
    assert cdr.serialize_message(msg) == rosbags_bytes(msg, 'sensor_msgs/msg/JointState')


@settings(max_examples=20, deadline=None)
@given(st.lists(st.tuples(text, text), max_size=3), st.lists(st.floats(allow_nan=False), max_size=5),
       text)
def test_nested_sequences_property(pairs, data, label):
    msg = convert.build_diagnostics('n', convert.DIAG_OK, label, dict(pairs))
    assert cdr.serialize_message(msg) == rosbags_bytes(msg, 'diagnostic_msgs/msg/DiagnosticArray')
    from std_msgs.msg import Float64MultiArray, MultiArrayDimension
    arr = Float64MultiArray(data=data)
    arr.layout.dim = [MultiArrayDimension(label=label, size=len(data), stride=1)]
    assert cdr.serialize_message(arr) == rosbags_bytes(arr, 'std_msgs/msg/Float64MultiArray')


def test_write_message_and_repair_are_read_exactly_by_rosbags(tmp_path):
    path, fixed = str(tmp_path / 'w.mcap'), str(tmp_path / 'fixed.mcap')
    msgs = contract_messages()
    with BagWriter(path) as w:
        for type_name, msg in msgs.items():
            w.add_topic('/' + type_name.replace('/msg/', '_').lower(), type_name)
        for i in range(5):
            for type_name, msg in msgs.items():
                w.write_message('/' + type_name.replace('/msg/', '_').lower(), msg, 1 + i)
    assert set(check_with_rosbags(path).values()) == {5}
    assert salvage(path, fixed)[0] == 5 * len(msgs)
    assert check_with_rosbags(fixed) == check_with_rosbags(path)


def test_sim_output_is_read_exactly_by_rosbags(tmp_path):
    """``auv sim -o``: every message of every topic (actuators/cmd and actuators/state were the
    broken ones) deserialises with rosbags and has its exact size."""
    scenario = os.path.join(sim_verb.scenario_dir(), 'dive_10m.yaml')
    out = str(tmp_path / 'run.mcap')
    assert cli.main(['sim', scenario, '--duration', '2', '-o', out]) == 0
    counts = check_with_rosbags(out)
    for name in (topics.ACTUATORS_CMD, topics.ACTUATORS_STATE, topics.ODOM,
                 topics.ODOM_GROUND_TRUTH, topics.CLOCK):
        assert counts.get('/' + name.lstrip('/'), 0) > 0, counts
    # no uninitialised bytes: the same run written twice holds the same messages
    again = str(tmp_path / 'again.mcap')
    assert cli.main(['sim', scenario, '--duration', '2', '-o', again]) == 0
    assert [m.data for m in iter_messages(out)] == [m.data for m in iter_messages(again)]


def test_unknown_field_kind_is_refused():
    class Fake:
        SLOT_TYPES = (object(),)

        @classmethod
        def get_fields_and_field_types(cls):
            return {'x': 'weird'}
    with pytest.raises(NotImplementedError, match='x'):
        cdr.cdr_layout(Fake())


@pytest.mark.parametrize('little_endian', [True, False])
@pytest.mark.parametrize('fid', ['', 'w', 'world_ned', 'abcdefg'])
def test_readers_give_the_fields_rclpy_gives(fid, little_endian):
    """``cdr.read_*`` (the report's fast path) read the same values as rclpy's full
    deserialisation, for frame ids of every length modulo 8 (alignment) and both byte orders."""
    from rclpy.serialization import deserialize_message
    from rosbags.typesys import get_typestore, Stores
    from nav_msgs.msg import Odometry
    from sensor_msgs.msg import JointState
    store = get_typestore(Stores.ROS2_JAZZY)

    def wire(msg, type_name):
        data = cdr.serialize_message(msg)
        if not little_endian:
            data = bytes(store.serialize_cdr(store.deserialize_cdr(data, type_name), type_name,
                                             little_endian=False))
            assert data[1] == 0
        return data

    od = convert.build_odometry([1.5, -2.25, 3.0], [0.9, 0.1, -0.2, 0.3], [1.25, 0, 0, 0, 0, 0],
                                1_700_000_000_123_456_789, frame_id=fid,
                                child_frame_id=fid + 'x', pose_covariance=np.eye(6))
    ref = deserialize_message(cdr.serialize_message(od), Odometry)
    stamp, pos, q, u = cdr.read_odometry(wire(od, 'nav_msgs/msg/Odometry'))
    p, o = ref.pose.pose.position, ref.pose.pose.orientation
    assert stamp == 1_700_000_000_123_456_789
    assert pos == (p.x, p.y, p.z) and q == (o.w, o.x, o.y, o.z)
    assert u == ref.twist.twist.linear.x == 1.25
    js = convert.build_joint_state({'stern_plane': 0.1, 'rudder': -0.2, 'propeller': 3.0}, 7)
    js.header.frame_id = fid
    js.velocity = [0.0, 0.5, 99.0]
    ref = deserialize_message(cdr.serialize_message(js), JointState)
    stamp, names, position, velocity = cdr.read_joint_state(wire(js, 'sensor_msgs/msg/JointState'))
    assert (stamp, names) == (7, list(ref.name))
    assert position == tuple(ref.position) and velocity == tuple(ref.velocity)
    assert cdr.read_float64(wire(convert.build_setpoint('depth', 5.5),
                                 'std_msgs/msg/Float64')) == 5.5
    dbg = convert.build_debug(['e' + fid, 'z1', 'u'], [1.0, 2.0, -3.0])
    assert cdr.read_float64_multi_array(wire(dbg, 'std_msgs/msg/Float64MultiArray')) == \
        ('e' + fid + ',z1,u', (1.0, 2.0, -3.0))


def test_readers_refuse_cut_and_foreign_bytes():
    data = cdr.serialize_message(convert.build_odometry([1, 2, 3], [1, 0, 0, 0], np.zeros(6), 5))
    with pytest.raises(cdr.CdrError, match='cut short'):
        cdr.read_odometry(data[:60])
    with pytest.raises(cdr.CdrError, match='not a plain CDR payload'):
        cdr.read_odometry(b'\x00\x03' + data[2:])  # PL_CDR_LE: parameter lists
