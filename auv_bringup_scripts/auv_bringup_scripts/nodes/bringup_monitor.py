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
The readiness monitor of ``auv bringup``: a hidden rclpy node in the supervisor process.

:class:`~auv_bringup_scripts.launch.orchestrate.Orchestrator` asks it whether a node is on the
graph, publishes its ready topic and has sent a (matching) message there since it started; the
supervisor itself stays free of rclpy.
"""
import importlib
import time

from auv_bringup_scripts.launch.orchestrate import _contract_type, _field_matches

import rclpy
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.signals import SignalHandlerOptions

__all__ = ['BringupMonitor']


class BringupMonitor:
    """
    An rclpy node in the bringup process that watches the graph and the ready topics.

    It is spun from the supervisor's own loop (:meth:`spin`), so no thread touches rclpy
    concurrently. A ready topic is subscribed only while some process still has to become ready
    on it (odom at 100 Hz per vehicle is not free on a small machine) and again after a respawn.
    """

    def __init__(self):
        self.context = rclpy.Context()
        rclpy.init(args=['auv_bringup'], context=self.context,
                   signal_handler_options=SignalHandlerOptions.NO)
        self.node = rclpy.create_node('auv_bringup_monitor', context=self.context,
                                      start_parameter_services=False)
        self.active = {}      # controller FQN -> the setpoint it last reported active (SI)
        self._active_subs = {}
        self.counts = {}      # (topic, match) -> messages seen
        self._matchers = {}   # topic -> set of match tuples
        self._subs = {}
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)

    def spin(self, timeout):
        """Process callbacks for up to ``timeout`` seconds."""
        end = time.monotonic() + timeout
        try:
            while True:
                left = end - time.monotonic()
                if left <= 0 or not self.context.ok():
                    return
                self.executor.spin_once(timeout_sec=left)
        except ExternalShutdownException:
            return

    def _subscribe(self, topic, type_name):
        """Count messages on ``topic``; best effort + volatile matches every writer."""
        if not type_name:
            return False
        pkg, _, name = type_name.split('/')
        try:
            msg_type = getattr(importlib.import_module(f'{pkg}.msg'), name)
        except (ImportError, AttributeError):
            return False
        profile = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1,
                             reliability=ReliabilityPolicy.BEST_EFFORT,
                             durability=DurabilityPolicy.VOLATILE)
        self._subs[topic] = self.node.create_subscription(msg_type, topic, self._counter(topic),
                                                          profile)
        return True

    def remember_setpoint(self, spec):
        """
        Keep the setpoint the controller node ``spec`` reports active (``active_setpoint``,
        latched), so a respawn can start with it; other nodes are ignored.
        """
        from std_msgs.msg import Float64

        from auv_msgs_py import qos, topics
        from auv_msgs_py.nodes import shell
        loop = next((k for k in topics.LOOPS if spec.node_name == f'{k}_controller'), None)
        if loop is None or spec.fqn in self._active_subs:
            return
        topic = f'{spec.namespace.rstrip("/")}/{topics.active_setpoint_topic(loop)}'
        self._active_subs[spec.fqn] = self.node.create_subscription(
            Float64, topic, lambda msg, fqn=spec.fqn: self.active.__setitem__(fqn, msg.data),
            shell.to_qos_profile(qos.ACTIVE_SETPOINT))

    def watch(self, spec):
        """Subscribe to the ready topic of ``spec`` (type from the contract, else the graph)."""
        topic = spec.ready_topic_fqn
        self._matchers.setdefault(topic, set()).add(spec.ready_match)
        self.counts.setdefault((topic, spec.ready_match), 0)
        if topic in self._subs:
            return
        type_name = _contract_type(spec.ready_topic)
        if type_name is None:
            try:
                infos = self.node.get_publishers_info_by_topic(topic)
            except RuntimeError:
                return
            if not infos:
                return
            type_name = infos[0].topic_type
        self._subscribe(topic, type_name)

    def unwatch(self, topic):
        self._matchers.pop(topic, None)
        sub = self._subs.pop(topic, None)
        if sub is not None:
            self.node.destroy_subscription(sub)

    def watched(self):
        return set(self._subs)

    def _counter(self, topic):
        def cb(msg):
            for match in self._matchers.get(topic, ()):
                if all(_field_matches(msg, f, v) for f, v in match):
                    self.counts[(topic, match)] += 1
        return cb

    def count(self, spec):
        """Messages seen so far on the ready topic of ``spec`` that match its ready_match."""
        return self.counts.get((spec.ready_topic_fqn, spec.ready_match), 0)

    def node_seen(self, spec):
        try:
            names = self.node.get_node_names_and_namespaces()
        except RuntimeError:
            return False
        ns = spec.namespace.rstrip('/') or '/'
        return any(n == spec.node_name and (m.rstrip('/') or '/') == ns for n, m in names)

    def publishes(self, spec):
        try:
            infos = self.node.get_publishers_info_by_topic(spec.ready_topic_fqn)
        except RuntimeError:
            return False
        ns = spec.namespace.rstrip('/') or '/'
        return any(i.node_name == spec.node_name and (i.node_namespace.rstrip('/') or '/') == ns
                   for i in infos)

    def close(self):
        try:
            self.executor.shutdown(timeout_sec=1.0)
            self.node.destroy_node()
        except RuntimeError:
            pass
        try:
            self.context.try_shutdown()
        except RuntimeError:
            pass
