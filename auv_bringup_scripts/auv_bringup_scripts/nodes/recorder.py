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
``recorder`` node: the MCAP recorder as a standalone executable for bringup.

Same options as ``auv bag record``; ROS arguments follow ``--ros-args`` (``-r __ns:=/auv1``,
``-r __node:=...``)::

    recorder -o run.mcap -a --ros-args -r __ns:=/auv1

The rclpy shell of :mod:`auv_bringup_scripts.recorder` (whose pure core selects the topics and
matches their QoS): :class:`RecorderNode` subscribes raw and writes through
:mod:`auv_bringup_scripts.bag`; :func:`run` is the process-level driver.
"""
import argparse
import importlib
import signal
import sys
import time
from typing import Dict

from auv_bringup_scripts import recorder
from auv_bringup_scripts.argtypes import node_main
from auv_bringup_scripts.recorder import match_qos, offered_specs, select_topics, SUB_DEPTH
from auv_msgs_py.nodes import shell

from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

__all__ = ['RecorderNode', 'run', 'main']


class _TopicState:
    __slots__ = ('name', 'type', 'received', 'written', 'sub')

    def __init__(self, name, type_name):
        self.name, self.type = name, type_name
        self.received = self.written = 0
        self.sub = None


class RecorderNode(Node):
    """
    Discovers the topics ``config`` asks for and writes every message to ``writer``;
    ``stop.set()`` on a write error (kept in :attr:`error`).
    """

    def __init__(self, config, writer, stop, context=None, **kwargs):
        super().__init__('recorder', context=context, start_parameter_services=False, **kwargs)
        self.config = config
        self.writer = writer
        self.stop = stop
        self.state: Dict[str, _TopicState] = {}
        self.error = None
        self.warned = set()
        self.create_timer(config.discovery_period_s, self.discover)
        self.create_timer(0.1, self.flush_tick)
        self.discover()

    def discover(self):
        from auv_bringup_scripts.bag.errors import BagError
        if self.error:
            return
        avail = dict(self.get_topic_names_and_types())
        wanted = select_topics(avail, self.config, self.get_namespace())
        for name, type_name in wanted.items():
            if name in self.state:
                continue
            pubs = self.get_publishers_info_by_topic(name)
            if not pubs:
                continue  # wait for a publisher, so QoS (transient local!) can match it
            pkg, _, cls_name = type_name.partition('/msg/')
            try:
                cls = getattr(importlib.import_module(f'{pkg}.msg'), cls_name)
            except (ImportError, AttributeError, ValueError):
                if name not in self.warned:
                    self.warned.add(name)
                    print(f'recorder: skipping {name}: message type {type_name} is not '
                          'installed', file=sys.stderr)
                continue
            policies = [shell.policy_strings(p.qos_profile) for p in pubs]
            rel, dur = match_qos(policies)
            hashes = {str(p.topic_type_hash) for p in pubs}
            thash = hashes.pop() if len(hashes) == 1 else ''
            if not thash.startswith('RIHS01_') or set(thash[7:]) == {'0'}:
                thash = None  # let the bag writer read the installed .json
            try:
                self.writer.add_topic(name, type_name, qos_specs=offered_specs(name, policies),
                                      topic_type_hash=thash)
            except BagError as exc:
                self.fail(exc)
                return
            st = _TopicState(name, type_name)
            self.state[name] = st
            profile = QoSProfile(
                history=HistoryPolicy.KEEP_LAST, depth=SUB_DEPTH,
                reliability=(ReliabilityPolicy.RELIABLE if rel == 'reliable'
                             else ReliabilityPolicy.BEST_EFFORT),
                durability=(DurabilityPolicy.TRANSIENT_LOCAL if dur == 'transient_local'
                            else DurabilityPolicy.VOLATILE))
            st.sub = self.create_subscription(cls, name, self._callback(st), profile, raw=True)
            if not self.config.quiet:
                print(f'recorder: subscribed to {name} [{type_name}] ({rel}, {dur})', flush=True)

    def _callback(self, st):
        from auv_bringup_scripts.bag.errors import BagError
        write = self.writer.write
        name = st.name
        sim_time = self.get_parameter('use_sim_time').value
        if sim_time:
            # rosbag2 with --use-sim-time: log and publish times come from /clock, so a run
            # faster than real time keeps its simulated time axis.
            clock = self.get_clock()

            def now():
                return max(clock.now().nanoseconds, 1)
        else:
            now = time.time_ns

        if sim_time:
            # log/publish time = arrival in the callback, on /clock (the DDS timestamps in the
            # message info are wall-clock times).
            def on_message(data):
                st.received += 1
                if self.error:
                    return
                t = now()
                try:
                    write(name, data, t, t)
                except BagError as exc:
                    self.fail(exc)
                    return
                st.written += 1
            return on_message

        def on_message_info(data, info):
            st.received += 1
            if self.error:
                return
            t = info.get('received_timestamp') or now()
            try:
                write(name, data, t, info.get('source_timestamp') or t)
            except BagError as exc:
                self.fail(exc)
                return
            st.written += 1
        # Either executor: rclpy 7.1.6's EventsExecutor passes (msg, info) as one argument.
        return shell.with_message_info(on_message_info)

    def flush_tick(self):
        from auv_bringup_scripts.bag.errors import BagError
        if self.error:
            return
        try:
            self.writer.maybe_flush()
        except BagError as exc:
            self.fail(exc)

    def fail(self, exc):
        if self.error is None:
            self.error = str(exc)
            self.stop.set()


def run(config, ros_args=(), out=None, stop=None, restore=None):
    """
    Record until SIGINT/SIGTERM (or a write error). Returns the exit code (0 ok, 1 error).

    ``stop``/``restore``: a :class:`~auv_bringup_scripts.recorder.StopFlag` the caller already
    set SIGINT/SIGTERM to, and the handlers to put back at the end; by default they are set
    here.
    """
    out = out or sys.stdout
    if stop is None:
        stop = recorder.StopFlag()
        restore = {sig: signal.signal(sig, lambda signum, _frame: stop.set(signum))
                   for sig in (signal.SIGINT, signal.SIGTERM)}
    old = restore or {}
    from auv_bringup_scripts.bag.errors import BagError
    from auv_bringup_scripts.bag.writer import BagWriter
    try:
        writer = BagWriter(config.output, overwrite=config.overwrite,
                           chunk_flush_s=config.chunk_flush_s, compression=config.compression,
                           max_duration_s=config.max_duration_s, max_size=config.max_size)
    except BagError as exc:
        for sig, h in old.items():
            signal.signal(sig, h)
        print(f'auv bag record: {exc}', file=sys.stderr)
        return 1

    import rclpy
    from rclpy.signals import SignalHandlerOptions

    context = rclpy.Context()
    node = None
    code = 0
    executor_name = None
    try:
        rclpy.init(args=['recorder', *ros_args], context=context,
                   signal_handler_options=SignalHandlerOptions.NO)
        node = RecorderNode(config, writer, stop, context)
        executor = shell.make_executor(config.executor, context, [node], 'recorder')
        executor_name = type(executor).__name__
        executor.add_node(node)
        if not config.quiet:
            print(f'recorder: recording to {writer.path} (Ctrl-C to stop)', flush=True)
        while not stop.value:
            executor.spin_once(timeout_sec=0.1)
    except BagError as exc:
        print(f'auv bag record: {exc}', file=sys.stderr)
        code = 1
    finally:
        for sig, h in old.items():
            signal.signal(sig, h)
        state = dict(node.state) if node is not None else {}
        error = node.error if node is not None else None
        if node is not None:
            try:
                node.destroy_node()
            except Exception:  # noqa: B902 - shutting down anyway
                pass
        try:
            context.try_shutdown()
        except Exception:  # noqa: B902
            pass
        try:
            writer.close()
        except BagError as exc:
            error = error or str(exc)
        if error:
            print(f'auv bag record: {error}', file=sys.stderr)
            code = 1
        recorder._print_stats(state, writer, out, executor_name)
    return code


def main(argv=None):
    return node_main('recorder', __doc__, recorder.add_record_arguments,
                     lambda args, ros_args: recorder.run_from_args(args, ros_args, 'recorder'),
                     argv, formatter_class=argparse.RawDescriptionHelpFormatter)


if __name__ == '__main__':
    sys.exit(main())
