"""Watch ``odom`` for a while and print one JSON summary line (depth range, last state).

usage: odom_probe.py TOPIC SECONDS [RECORD] [--ros-args ...]: watches SECONDS from the first
message (which it waits up to 20 s for); exit 0 if any odom arrived, 1 otherwise. With RECORD (a
file path) it also writes every state and, from the same namespace, every ``actuators/cmd`` and
``actuators/state`` sample as JSON (stamps in ns): what a test replays through the headless core.
Its window then starts once a command of every joint has arrived too, answering a state it holds
(publishers are matched one by one, in either order: a controller's can come before the
odometry's, and a command whose state is not in the record cannot be replayed).
"""
import json
import sys
import time

import rclpy
from rclpy.executors import ExternalShutdownException
from rclpy.utilities import remove_ros_args


def main():
    topic, seconds, *record = remove_ros_args(sys.argv)[1:4]
    rclpy.init(args=sys.argv)
    node = rclpy.create_node('odom_probe')
    from nav_msgs.msg import Odometry
    from sensor_msgs.msg import JointState

    from auv_msgs_py import qos
    from auv_msgs_py.nodes import shell
    from auv_msgs_py.convert import parse_joint_state, parse_odometry, stamp_to_ns
    from auv_msgs_py.frames import ALL_JOINTS
    states = []
    node.create_subscription(Odometry, topic, lambda m: states.append(parse_odometry(m)),
                             shell.to_qos_profile(qos.STATE))
    joints = {'cmd': [], 'state': []}
    if record:
        ns = topic.rsplit('/', 1)[0]
        for key, profile in (('cmd', qos.COMMAND), ('state', qos.STATE)):
            node.create_subscription(
                JointState, f'{ns}/actuators/{key}',
                lambda m, key=key: joints[key].append((stamp_to_ns(m.header.stamp),
                                                       parse_joint_state(m))),
                shell.to_qos_profile(profile))

    def heard(joints):
        """
        A state, and a command of every joint stamped at or after the first state held (a
        command carries the stamp of the state it answers): every publisher has matched.
        """
        if not states or not joints['state']:
            return False
        first = min(s.stamp_ns for s in states)
        commanded = {name for t, values in joints['cmd'] if t >= first for name in values}
        return commanded >= set(ALL_JOINTS)
    print('subscribed', flush=True)
    first_deadline = time.monotonic() + 20.0
    end = None
    try:
        while end is None or time.monotonic() < end:
            rclpy.spin_once(node, timeout_sec=0.05)
            if end is None and states and (not record or heard(joints)):
                end = time.monotonic() + float(seconds)
                print('receiving', flush=True)
            if end is None and time.monotonic() > first_deadline:
                break
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    out = {'n': len(states)}
    if states:
        depths = [s.depth for s in states]
        last = states[-1]
        out.update(min_depth=min(depths), max_depth=max(depths),
                   north=float(last.position[0]), east=float(last.position[1]),
                   depth=last.depth, speed=float(last.nu[0]), heading=last.euler[2])
    if record:
        with open(record[0], 'w') as f:
            json.dump({'odom': [(s.stamp_ns, s.position.tolist(), s.quaternion.tolist(),
                                 s.nu.tolist()) for s in states], **joints}, f)
    print(json.dumps(out), flush=True)
    node.destroy_node()
    rclpy.try_shutdown()
    return 0 if states else 1


if __name__ == '__main__':
    sys.exit(main())
