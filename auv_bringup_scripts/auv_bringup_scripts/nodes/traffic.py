# Copyright 2026 auv-adrc contributors
#
# Licensed under the Apache License, Version 2.0 (the "License");
# you may not use this file except in compliance with the License.
# You may obtain a copy of the License at
#
#     http://www.apache.org/licenses/LICENSE-2.0
#
# Unless required by applicable law or agreed to in writing, software
# distributed under the License is distributed on an "AS IS" BASIS,
# WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express or implied.
# See the License for the specific language governing permissions and
# limitations under the License.
"""
``traffic``: publish known test traffic with the project's real message types.

Used by the recorder tests and ``benchmarks/recorder.py``. Publishes Odometry (Odometry-sized,
each message distinct: a counter in ``header.frame_id``) on ``--odom-topics`` topics at an
aggregate ``--rate``, plus a transient-local ``setpoint/depth`` (Float64) once at start. At the end
it prints one JSON line ``{"published": {topic: count}, ...}`` (and writes it to ``--report``)::

    python -m auv_bringup_scripts.nodes.traffic --rate 5000 --duration 60 --wait-subs 1
"""
import argparse
import json
import signal
import sys
import time

from auv_bringup_scripts.argtypes import doc_summary


def main(argv=None):
    p = argparse.ArgumentParser(prog='traffic', description=doc_summary(__doc__))
    p.add_argument('--rate', type=float, default=100.0, help='aggregate Odometry messages/s')
    p.add_argument('--odom-topics', type=int, default=1, help='number of Odometry topics')
    p.add_argument('--prefix', default='/test', help='topic prefix')
    p.add_argument('--duration', type=float, default=5.0, help='seconds of traffic')
    p.add_argument('--batch-period', type=float, default=0.01, help='publish in bursts every S s')
    p.add_argument('--wait-subs', type=int, default=0,
                   help='wait (max --wait-timeout s) for this many subscribers on every topic')
    p.add_argument('--wait-timeout', type=float, default=20.0)
    p.add_argument('--linger', type=float, default=0.5,
                   help='stay alive S s after the last message')
    p.add_argument('--setpoint', type=float, default=7.5, help='latched setpoint/depth value')
    p.add_argument('--depth', type=int, default=1000,
                   help='history depth of the Odometry publishers (default 1000, so a burst is '
                   "not overwritten before the reliable writer delivers it; the contract's "
                   'state topics use auv_msgs_py.qos.STATE.depth)')
    p.add_argument('--report', help='write the JSON result here too')
    args = p.parse_args(argv)

    import rclpy
    from nav_msgs.msg import Odometry
    from auv_bringup_scripts.bag.cdr import serialize_message
    from rclpy.signals import SignalHandlerOptions
    from std_msgs.msg import Float64

    from auv_msgs_py import qos, topics
    from auv_msgs_py.nodes import shell

    stop = {'v': False}

    def handler(signum, frame):
        stop['v'] = True
    signal.signal(signal.SIGINT, handler)
    signal.signal(signal.SIGTERM, handler)
    rclpy.init(signal_handler_options=SignalHandlerOptions.NO)
    node = rclpy.create_node('traffic', start_parameter_services=False)
    prefix = args.prefix.rstrip('/')
    odom_names = [f'{prefix}/odom{i}' for i in range(args.odom_topics)]
    # the contract's state profile (reliable, volatile, keep last) at the depth asked for
    import dataclasses
    state_qos = shell.to_qos_profile(dataclasses.replace(qos.STATE, depth=args.depth))
    pubs = [node.create_publisher(Odometry, n, state_qos) for n in odom_names]
    sp_name = f'{prefix}/{topics.SETPOINT_DEPTH}'
    sp_pub = node.create_publisher(Float64, sp_name, shell.to_qos_profile(qos.SETPOINT))

    template = Odometry()
    template.header.frame_id = 'seq0000000000'
    template.child_frame_id = topics.ODOM
    template.pose.pose.position.z = 1.0
    raw = bytearray(serialize_message(template))
    off = raw.find(b'seq0000000000') + 3

    deadline = time.monotonic() + args.wait_timeout
    if args.wait_subs:
        while not stop['v'] and time.monotonic() < deadline:
            if all(pb.get_subscription_count() >= args.wait_subs for pb in pubs + [sp_pub]):
                break
            time.sleep(0.05)
        time.sleep(0.3)  # let the subscriptions' matching settle on both sides
    sp_pub.publish(Float64(data=args.setpoint))
    counts = dict.fromkeys(odom_names, 0)
    counts[sp_name] = 1
    total = 0
    t0 = time.monotonic()
    n_topics = len(pubs)
    while not stop['v']:
        now = time.monotonic()
        el = now - t0
        if el >= args.duration:
            break
        due = int(min(el, args.duration) * args.rate)
        while total < due:
            k = total % n_topics
            raw[off:off + 10] = b'%010d' % total
            pubs[k].publish(bytes(raw))
            counts[odom_names[k]] += 1
            total += 1
        time.sleep(max(0.0, args.batch_period - (time.monotonic() - now)))
    t_end = time.monotonic()
    lt = time.monotonic() + args.linger
    while not stop['v'] and time.monotonic() < lt:
        time.sleep(0.02)
    result = {'published': counts, 'total': total + 1, 'duration_s': t_end - t0,
              'rate': total / max(t_end - t0, 1e-9)}
    line = json.dumps(result)
    print(line, flush=True)
    if args.report:
        with open(args.report, 'w') as f:
            f.write(line + '\n')
    node.destroy_node()
    rclpy.try_shutdown()
    return 0


if __name__ == '__main__':
    sys.exit(main())
