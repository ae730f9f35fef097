"""Test helper process: ``talk`` publishes Odometry at 20 Hz; ``listen`` prints the first N
received states as JSON lines and exits 0 (or exits 3 after a timeout)."""
import json
import sys
import time

import rclpy
from rclpy.executors import ExternalShutdownException
from nav_msgs.msg import Odometry

from auv_msgs_py import convert, qos, topics
from auv_msgs_py.nodes import shell


def main():
    mode, count, timeout = sys.argv[1], int(sys.argv[2]), float(sys.argv[3])
    rclpy.init()
    node = rclpy.create_node(f'odom_{mode}')
    profile = shell.to_qos_profile(qos.STATE)
    got = []
    if mode == 'talk':
        pub = node.create_publisher(Odometry, topics.ODOM, profile)
        k = [0]

        def tick():
            k[0] += 1
            pub.publish(convert.build_odometry([k[0], 2.0, 3.5], [1.0, 0, 0, 0],
                                               [1.5, 0, 0, 0, 0, 0.1], k[0] * 50_000_000))
        node.create_timer(0.05, tick)
    else:
        node.create_subscription(Odometry, topics.ODOM,
                                 lambda m: got.append(convert.parse_odometry(m)), profile)
    deadline = time.monotonic() + timeout
    code = 3
    try:
        while time.monotonic() < deadline:
            rclpy.spin_once(node, timeout_sec=0.05)
            if mode == 'listen' and len(got) >= count:
                for s in got[:count]:
                    print(json.dumps({'stamp_ns': s.stamp_ns, 'position': s.position.tolist(),
                                      'nu': s.nu.tolist()}), flush=True)
                code = 0
                break
    except (KeyboardInterrupt, ExternalShutdownException):
        code = 0  # SIGINT: as KeyboardInterrupt, or rclpy's handler shut the context down first
    except RuntimeError:  # rclpy's RCLError
        # rclpy's SIGINT handler shut the context down between two spin_once calls, and the
        # next one failed to create its timeout timer on it (CI, busy core: "failed to create
        # timer: the given context is not valid"): that is the same Ctrl-C
        if rclpy.ok():
            raise
        code = 0
    node.destroy_node()
    rclpy.try_shutdown()
    return code


if __name__ == '__main__':
    sys.exit(main())
