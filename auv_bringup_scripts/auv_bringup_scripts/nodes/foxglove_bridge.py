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
``foxglove_bridge`` node: serve the running system to Foxglove over its WebSocket protocol.

Started by ``auv bringup --foxglove [PORT]`` / ``auv bag play --foxglove [PORT]`` (or alone)::

    foxglove_bridge --port 8765 --host 127.0.0.1 --ros-args -r __node:=foxglove_bridge

then Foxglove app -> Open connection -> Foxglove WebSocket -> ``ws://localhost:8765``. What is
served: :mod:`auv_bringup_scripts.foxglove_bridge` (every ROS topic as a ``ros2msg``/``cdr``
channel, ``/foxglove/transforms``, ``/foxglove/scene``).

Off the control path by construction:

* its own process; the WebSocket server (foxglove-sdk, Rust) runs on its own threads and keeps a
  bounded queue per client (the oldest message is dropped when a client is slow), so a slow or
  stuck viewer never reaches rclpy;
* a ROS topic is subscribed only while a client is subscribed to its channel (or to the scene or
  transforms, which need ``odom``, ``actuators/state`` and ``setpoint/depth``): with no viewer the
  bridge has no subscription at all and the vehicle's publishers have no extra reader;
* its readers are best effort (transient-local setpoints excepted, which need reliable to be
  latched), so a publisher never waits on nor resends to the bridge.

Forwarded messages are the serialized bytes as received; the scene is rebuilt ``--scene-rate``
times per second and the transforms follow ``odom`` up to ``--tf-rate``. A client's garbage or
unknown channel ids are handled (and ignored) inside the SDK's server.
"""
import signal
import sys
import threading
import time

from auv_bringup_scripts import foxglove_bridge as fb
from auv_bringup_scripts.argtypes import node_main, port_number, positive_float

_NOISE_TOPICS = ('/rosout', '/parameter_events')


def add_bridge_arguments(parser):
    parser.add_argument('--port', type=port_number, default=fb.DEFAULT_PORT,
                        help=f'WebSocket port (default {fb.DEFAULT_PORT}; 0 = any free port)')
    parser.add_argument('--host', default=fb.DEFAULT_HOST,
                        help=f'address to bind (default {fb.DEFAULT_HOST}: this machine only; '
                        '0.0.0.0 serves every network the machine is on, without authentication)')
    parser.add_argument('--scene-rate', type=positive_float, default=10.0, metavar='HZ',
                        help='scene updates per second (default 10)')
    parser.add_argument('--tf-rate', type=positive_float, default=50.0, metavar='HZ',
                        help='most frame transforms per second and vehicle (default 50)')
    parser.add_argument('--track-points', type=int, default=3000, metavar='N',
                        help='positions kept in each track, one every 0.2 m (default 3000)')
    parser.add_argument('--executor', choices=('events', 'single'), default='events',
                        help='rclpy executor: events (C++ EventsExecutor, default: least CPU per '
                        'forwarded message) or single (SingleThreadedExecutor)')


class _Subscriptions:
    """Which channel ids some client is subscribed to, updated from the server's threads."""

    def __init__(self):
        self.lock = threading.Lock()
        self.by_channel = {}
        self.changed = True

    def add(self, channel_id, client_id):
        with self.lock:
            self.by_channel.setdefault(channel_id, set()).add(client_id)
            self.changed = True

    def remove(self, channel_id, client_id):
        with self.lock:
            clients = self.by_channel.get(channel_id)
            if clients is not None:
                clients.discard(client_id)
                if not clients:
                    del self.by_channel[channel_id]
            self.changed = True

    def take(self):
        """``(changed since the last call, subscribed channel ids)``."""
        with self.lock:
            changed, self.changed = self.changed, False
            return changed, set(self.by_channel)


def _listener(subs):
    from foxglove.websocket import ServerListener

    class Listener(ServerListener):
        def on_subscribe(self, client, channel):
            subs.add(channel.id, client.id)

        def on_unsubscribe(self, client, channel):
            subs.remove(channel.id, client.id)
    return Listener()


class _Vehicle:
    def __init__(self, ns, track_points):
        self.ns = ns
        self.frame = fb.body_frame_id(ns)
        self.position = None
        self.quaternion = None
        self.fins = {}
        self.depth_setpoint = None
        self.track = fb.Track(max_points=track_points)
        self.last_tf = 0.0


def _make_node(args, fctx, subs, context):
    import importlib

    import foxglove
    from foxglove.channels import FrameTransformsChannel, SceneUpdateChannel
    from nav_msgs.msg import Odometry
    from rclpy.node import Node
    from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
    from rclpy.serialization import deserialize_message
    from sensor_msgs.msg import JointState
    from std_msgs.msg import Float64

    from auv_msgs_py.nodes.shell import policy_strings as _policy_strings
    from auv_bringup_scripts.recorder import match_qos
    from auv_msgs_py import convert, frames, topics
    from auv_msgs_py.validate import ValidationError

    class FoxgloveBridge(Node):
        def __init__(self):
            super().__init__('foxglove_bridge', context=context, start_parameter_services=False)
            self.scene = SceneUpdateChannel(fb.SCENE_TOPIC, context=fctx)
            self.tf = FrameTransformsChannel(fb.TRANSFORMS_TOPIC, context=fctx)
            self.channels = {}      # ROS topic -> (foxglove channel, message class, QoS)
            self.subs = {}          # ROS topic -> rclpy subscription
            self.vehicles = {}      # namespace -> _Vehicle
            self.warned = set()
            self.tf_period = 1.0 / args.tf_rate
            self.create_timer(0.5, self.discover)
            self.create_timer(0.1, self.reconcile)
            self.create_timer(1.0 / args.scene_rate, self.publish_scene)
            self.discover()

        # ------------------------------------------------------------- graph -> channels
        def discover(self):
            new = False
            for name, types in self.get_topic_names_and_types():
                if name in self.channels or name in _NOISE_TOPICS or not types:
                    continue
                pubs = self.get_publishers_info_by_topic(name)
                if not pubs:
                    continue  # wait for a publisher, so the QoS (transient local) can match
                type_name = types[0]
                schema = fb.ros2msg_schema(type_name)
                pkg, _, cls_name = type_name.partition('/msg/')
                try:
                    cls = getattr(importlib.import_module(f'{pkg}.msg'), cls_name)
                except (ImportError, AttributeError, ValueError):
                    cls = None
                if schema is None or cls is None:
                    if name not in self.warned:
                        self.warned.add(name)
                        print(f'foxglove_bridge: skipping {name}: message type {type_name} is not '
                              'installed', file=sys.stderr, flush=True)
                    continue
                rel, dur = match_qos([_policy_strings(p.qos_profile) for p in pubs])
                latched = dur == 'transient_local'
                qos = QoSProfile(
                    history=HistoryPolicy.KEEP_LAST, depth=1 if latched else 10,
                    reliability=(ReliabilityPolicy.RELIABLE if latched
                                 else ReliabilityPolicy.BEST_EFFORT),
                    durability=(DurabilityPolicy.TRANSIENT_LOCAL if latched
                                else DurabilityPolicy.VOLATILE))
                channel = foxglove.Channel(
                    name, message_encoding='cdr', context=fctx,
                    schema=foxglove.Schema(name=type_name, encoding=schema[0], data=schema[1]))
                self.channels[name] = (channel, cls, qos)
                ns = fb.vehicle_namespace(name)
                if ns is not None and type_name == 'nav_msgs/msg/Odometry' \
                        and ns not in self.vehicles:
                    self.vehicles[ns] = _Vehicle(ns, args.track_points)
                new = True
            if new:
                self.reconcile(force=True)

        def _scene_inputs(self, scene, tf):
            """ROS topics the scene / transforms need, with the handler of each."""
            out = {}
            for ns, v in self.vehicles.items():
                base = ns.rstrip('/')
                if scene or tf:
                    out[f'{base}/{topics.ODOM}'] = (self.on_odom, v)
                if scene:
                    out[f'{base}/{topics.ACTUATORS_STATE}'] = (self.on_fins, v)
                    out[f'{base}/{topics.SETPOINT_DEPTH}'] = (self.on_depth, v)
            return out

        def reconcile(self, force=False):
            changed, wanted_ids = subs.take()
            if not (changed or force):
                return
            inputs = self._scene_inputs(self.scene.id() in wanted_ids, self.tf.id() in wanted_ids)
            for name, (channel, cls, qos) in self.channels.items():
                forward = channel.id() in wanted_ids
                handler = inputs.get(name)
                want = forward or handler is not None
                key = (forward, handler is not None)
                sub = self.subs.get(name)
                if sub is not None and (not want or sub[1] != key):
                    self.destroy_subscription(sub[0])
                    del self.subs[name]
                    sub = None
                if want and sub is None:
                    cb = self._callback(channel if forward else None, handler)
                    self.subs[name] = (self.create_subscription(cls, name, cb, qos, raw=True), key)

        def _callback(self, channel, handler):
            log = channel.log if channel is not None else None
            fn, vehicle = handler if handler is not None else (None, None)

            def on_message(data):
                if log is not None:
                    log(data)
                if fn is not None:
                    fn(vehicle, data)
            return on_message

        # ------------------------------------------------------------- scene inputs
        def _warn(self, key, text):
            if key not in self.warned:
                self.warned.add(key)
                print(f'foxglove_bridge: {text}', file=sys.stderr, flush=True)

        def on_odom(self, v, data):
            now = time.monotonic()
            if now - v.last_tf < self.tf_period:
                return
            msg = deserialize_message(data, Odometry)
            try:
                state = convert.parse_odometry(
                    msg, frame_id=msg.header.frame_id or frames.WORLD_FRAME,
                    child_frame_id=msg.child_frame_id or frames.BODY_FRAME)
            except ValidationError as exc:
                self._warn(('odom', v.ns), f'ignoring invalid odometry of {v.ns}: {exc}')
                return
            v.last_tf = now
            v.frame = fb.body_frame_id(v.ns, msg.child_frame_id)
            v.position, v.quaternion = state.position, state.quaternion
            v.track.add(state.position)
            self.tf.log(fb.frame_transforms([(v.frame, v.position, v.quaternion)],
                                            time.time_ns()))

        def on_fins(self, v, data):
            try:
                values = convert.parse_joint_state(deserialize_message(data, JointState))
            except ValidationError as exc:
                self._warn(('fins', v.ns), f'ignoring invalid actuator state of {v.ns}: {exc}')
                return
            v.fins = values

        def on_depth(self, v, data):
            value = float(deserialize_message(data, Float64).data)
            v.depth_setpoint = value if value == value else None

        def publish_scene(self):
            ready = {ns: {'frame': v.frame, 'position': v.position, 'fins': v.fins,
                          'track': list(v.track.points), 'depth_setpoint': v.depth_setpoint}
                     for ns, v in self.vehicles.items() if v.position is not None}
            if ready and self.scene.has_sinks():
                self.scene.log(fb.scene_update(ready, time.time_ns()))

    return FoxgloveBridge()


def run(args, ros_args=()):
    """Serve until SIGINT/SIGTERM. Exit code 0, or 1 if the server cannot start."""
    import foxglove
    import rclpy
    from rclpy.signals import SignalHandlerOptions

    from auv_msgs_py.nodes.shell import make_executor

    stop = threading.Event()
    old = {s: signal.signal(s, lambda *_: stop.set()) for s in (signal.SIGINT, signal.SIGTERM)}
    fctx = foxglove.Context()
    subs = _Subscriptions()
    try:
        server = foxglove.start_server(name='auv-adrc', host=args.host, port=args.port,
                                       context=fctx, server_listener=_listener(subs))
    except (RuntimeError, ValueError, OSError) as exc:
        print(f'foxglove_bridge: cannot serve on {args.host}:{args.port}: {exc} '
              '(another server on that port? pick one with --foxglove PORT)', file=sys.stderr)
        return 1
    host = 'localhost' if args.host in ('127.0.0.1', '::1') else args.host
    print(f'foxglove_bridge: serving ws://{host}:{server.port} (bound to {args.host}); Foxglove '
          f'app -> Open connection -> Foxglove WebSocket -> ws://{host}:{server.port}', flush=True)
    context = rclpy.Context()
    node = None
    try:
        rclpy.init(args=['foxglove_bridge', *ros_args], context=context,
                   signal_handler_options=SignalHandlerOptions.NO)
        executor = make_executor(args.executor, context, label='foxglove_bridge')
        node = _make_node(args, fctx, subs, context)
        executor.add_node(node)
        while not stop.is_set():
            executor.spin_once(timeout_sec=0.1)
    finally:
        for s, h in old.items():
            signal.signal(s, h)
        server.stop()
        if node is not None:
            node.destroy_node()
        context.try_shutdown()
    return 0


def _checked_run(args, ros_args):
    if args.track_points < 2:
        print('foxglove_bridge: --track-points must be >= 2', file=sys.stderr)
        return 2
    return run(args, ros_args)


def main(argv=None):
    return node_main('foxglove_bridge', __doc__, add_bridge_arguments, _checked_run, argv)


if __name__ == '__main__':
    sys.exit(main())
