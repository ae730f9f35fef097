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
Shared ROS shell of the three controller nodes (``speed_controller``, ``depth_controller``,
``heading_controller``).

It only wires: ROS parameters -> :func:`auv_adrc_controller.runtime.build_loop`; ``odom`` ->
:func:`auv_msgs_py.convert.parse_odometry` -> :class:`~auv_adrc_controller.runtime.LoopRuntime` ->
:func:`auv_msgs_py.convert.build_joint_command` -> ``actuators/cmd`` (stamped with the odom stamp
it answers); ``setpoint/<loop>`` -> validated setpoint -> ``<loop>_controller/active_setpoint``
(what the loop applies, latched: the confirmation ``auv setpoint`` waits for); a watchdog timer ->
failsafe; ``/diagnostics``.

Setpoints come through two subscriptions on the same topic, transient-local (the project's latched
publishers) and volatile (``ros2 topic pub``'s default profile); the copy of a sample that arrives
on both is dropped by :class:`~auv_adrc_controller.setpoint_inbox.SetpointInbox`. A refused
setpoint is logged, counted and reported at once on ``/diagnostics`` (``last_refused_reason`` and
``last_refused_source_stamp``, the refused sample's DDS source timestamp, by which its publisher
recognises its own sample).

Run-time parameter changes go through an on-set-parameters callback that builds the candidate
loop first: a NaN, an out-of-range value or an unknown variant is refused with the reason and the
old value stays; an accepted change swaps the loop in bumplessly (reset to the measured state).

**Design values in effect.** Every design parameter (gain, bandwidth, TD parameter, limit,
``pid.*``) is ``auto`` or a number (:func:`~auv_adrc_controller.runtime.loop_parameters`; declared
with rclpy's dynamic typing, so ``auv param get`` reads ``auto`` or the number set). What the loop
actually uses is reported on ``/diagnostics``, one value per parameter::

    in_effect.<name>: <value> (<source>)        e.g.  in_effect.omega_c: 0.152215 (tuned)

``<value>`` with 6 significant digits (``none``: no limit), ``<source>`` one of ``set`` (an
explicit number), ``tuned`` (``auto``: the family's committed tuned default) or ``derived``
(``auto``: derived from the decoupled model at u0). The start-up line (``<loop> loop up``) and
every ``loop reconfigured`` line print the same values grouped by source
(``set: ...; tuned: omega_c=0.152215, ...; derived: ...``, :func:`describe`).
"""

import math
import time

from auv_adrc_controller.runtime import (build_loop, COMMON_PARAMETERS, format_value,  # noqa: F401
                                         in_effect, LOOP_JOINT, loop_parameters, LoopRuntime,
                                         MODEL_ONLY, SOURCES)
from auv_adrc_controller.setpoint_inbox import SetpointInbox
from auv_msgs_py import convert, qos, topics
from auv_msgs_py.frames import resolve_frames
from auv_msgs_py.nodes import shell
from auv_msgs_py.validate import SETPOINT_LIMITS, ValidationError

from diagnostic_msgs.msg import DiagnosticArray
from nav_msgs.msg import Odometry
from rcl_interfaces.msg import SetParametersResult
from rclpy.clock import Clock, ClockType
from rclpy.event_handler import SubscriptionEventCallbacks
from rclpy.node import Node
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64, Float64MultiArray


#: ``setpoint``: the loop's setpoint from the start (SI, as on ``setpoint/<loop>``); NaN = none.
START_SETPOINT = ('setpoint', math.nan, 'setpoint to start with, SI as on the setpoint topic '
                  '(NaN: none until one arrives there; a later sample replaces it); auv bringup '
                  'sets it on a respawn to the last active one', None, None, True)


def top_speed():
    """Steady surge speed at the shaft-speed limit of the nominal vehicle [m/s]."""
    from auv_model.params import Remus100Params
    from auv_model.subsystems import trim
    p = Remus100Params()
    return float(trim(p, p.shaft_speed_max))


def describe(loop):
    """
    The design of a loop for the log: its design choices, then the value in effect of every
    design parameter grouped by where it came from (``set: ...; tuned: ...; derived: ...``,
    the values and sources ``/diagnostics`` reports as ``in_effect.*``), then the model values
    it was built on (``model: a=..., u_trim=...``).
    """
    design = getattr(loop, 'design', {})
    groups = {src: [] for src in SOURCES}
    for name, (value, src) in in_effect(loop).items():
        groups[src].append(f'{name}={format_value(value)}')
    choices = ', '.join(f'{k}={v}' for k, v in design.items() if isinstance(v, str))
    model = ', '.join(f'{k}={format_value(design[k])}' for k in MODEL_ONLY if k in design)
    parts = [choices] + [f'{src}: ' + ', '.join(items) for src, items in groups.items() if items]
    return '; '.join(p for p in parts + [f'model: {model}' if model else ''] if p)


class LoopNode(Node):
    """A controller node for one loop (``kind`` = speed | depth | heading)."""

    def __init__(self, kind, **kwargs):
        super().__init__(f'{kind}_controller', **kwargs)
        self.kind = kind
        self.joint = LOOP_JOINT[kind]
        self.common = shell.declare_many(self, COMMON_PARAMETERS)
        self.top_speed = top_speed() if kind == 'speed' else SETPOINT_LIMITS['speed'][1]
        self.loop_specs = loop_parameters(kind)
        self.loop_values = shell.declare_many(self, self.loop_specs)
        loop = build_loop(kind, self.loop_values)  # ValueError -> main exits 2 with the reason
        self.rt = LoopRuntime(kind, loop, self.common['state_timeout'], self.common['nominal_dt'])
        self.frame_id, self.child_frame_id = resolve_frames(
            self.common['frame_id'], self.common['child_frame_id'], self.get_namespace())
        self.refused_odom = 0
        self.last_state = None
        self.refused_setpoints = 0
        self.last_refusal = ('', 0)   # (reason, source timestamp [ns] of the refused sample)
        self.inbox = SetpointInbox(kind)
        self.gap_text = None  # a state gap not yet reported by the periodic diagnostics
        self.add_on_set_parameters_callback(self.on_set_parameters)

        self.pub_cmd = self.create_publisher(JointState, topics.ACTUATORS_CMD,
                                             shell.to_qos_profile(qos.COMMAND))
        self.pub_debug = self.create_publisher(Float64MultiArray, topics.debug_topic(kind),
                                               shell.to_qos_profile(qos.DEBUG))
        self.pub_diag = self.create_publisher(DiagnosticArray, topics.DIAGNOSTICS,
                                              shell.to_qos_profile(qos.DIAGNOSTICS))
        # actuators/state carries the stamp of the odometry of its plant step: a reset (after a
        # gap, a failsafe, a respawn) starts from the applied value of its own step, whichever of
        # the two backlogs the executor drains first (LoopRuntime.set_applied)
        self.act_topic = self.create_subscription(
            JointState, topics.ACTUATORS_STATE, self.on_actuators,
            shell.to_qos_profile(qos.STATE)).topic_name
        self.create_subscription(Odometry, topics.ODOM, self.on_odom,
                                 shell.to_qos_profile(qos.STATE))
        self.pub_active = self.create_publisher(Float64, topics.active_setpoint_topic(kind),
                                                shell.to_qos_profile(qos.ACTIVE_SETPOINT))
        # A start-up setpoint: a value of this run, not configuration, so not in the shipped
        # parameter files. `auv bringup` sets it when it respawns a controller, to the setpoint
        # that controller last reported active (the one-shot `auv setpoint` that sent it is gone).
        start = shell.declare_many(self, [START_SETPOINT])['setpoint']
        if math.isfinite(start):
            try:
                value = convert.parse_setpoint(kind, Float64(data=start), self.setpoint_limits())
            except ValidationError as err:
                raise ValueError(f'parameter setpoint: {err}') from None  # main exits 2
            self.get_logger().info(f'start-up setpoint {value:g} (parameter setpoint)')
            self._activate(value)
        sp_topic = topics.SETPOINT_TOPICS[kind]
        # Two subscriptions, one topic: transient-local for late joiners, volatile for
        # `ros2 topic pub`. A volatile publisher matches only the second; that the first reports
        # it as incompatible is expected (see _on_incompatible).
        latched, volatile = qos.SETPOINT_SUBSCRIPTIONS
        # The DDS identity in the message info tells the two copies apart; with_message_info
        # lets rclpy's EventsExecutor call the callback too.
        on_setpoint = shell.with_message_info(self.on_setpoint)
        self.create_subscription(
            Float64, sp_topic, on_setpoint, shell.to_qos_profile(latched),
            event_callbacks=SubscriptionEventCallbacks(incompatible_qos=self._on_incompatible))
        self.create_subscription(Float64, sp_topic, on_setpoint, shell.to_qos_profile(volatile))
        # The watchdog runs on the node clock: sim time when use_sim_time, so a paused
        # simulation is not mistaken for a dead plant.
        self.create_timer(0.05, self.watchdog)
        steady = Clock(clock_type=ClockType.STEADY_TIME)
        self.create_timer(1.0, lambda: self.publish_diagnostics(periodic=True), clock=steady)
        self.create_timer(0.25, self._log_setpoint_summary, clock=steady)
        self.get_logger().info(f'{kind} loop up ({self.loop_values["controller"]}): '
                               + describe(loop))

    def now_s(self):
        """Node-clock time [s], or None before the clock has started (sim time before /clock)."""
        ns = self.get_clock().now().nanoseconds
        return ns * 1e-9 if ns else None

    # -- callbacks --------------------------------------------------------------------------
    def on_odom(self, msg):
        try:
            state = convert.parse_odometry(msg, self.frame_id, self.child_frame_id)
        except ValidationError as err:
            self.refused_odom += 1
            hint = (' (this controller expects odom in frame_id '
                    f'{self.frame_id!r} -> child_frame_id {self.child_frame_id!r}; set the '
                    'frame_id / child_frame_id parameters to match the odometry source)'
                    if 'frame_id' in err.field else '')
            self.get_logger().warning(f'odom dropped: {err}{hint}', throttle_duration_sec=1.0)
            return
        was_failsafe, reset = self.rt.failsafe, self.rt.last_reset
        u = self.rt.on_state(state.stamp_ns, state, self.now_s())
        if self.rt.gap is not None:
            applied = ('the value applied at that step' if self.rt.pending else
                       f'{self.rt.applied_for(state.stamp_ns):.4g}')
            self.gap_text = (f'state gap: {self.rt.gap.describe()} > state_timeout '
                             f'{self.rt.state_timeout:g} s; loop reset to the measured state and '
                             f'the applied {self.joint} ({applied})')
            self.get_logger().error(self.gap_text)
            self.publish_diagnostics()
        elif was_failsafe:
            self.get_logger().info('fresh odom: leaving failsafe, loop reset to the measured '
                                   'state')
        self.last_state = state
        for answer in self.rt.take_answers():  # held steps released by this state
            self._publish_command(*answer)
        if u is not None:  # None: held, a reset waiting for the actuators/state of its step
            self._publish_command(state.stamp_ns, u)
        self._log_reset(reset)

    def _log_reset(self, before):
        """Say at which state this loop took (back) control: the first command's stamp."""
        if self.rt.last_reset is not None and self.rt.last_reset is not before:
            stamp_ns, applied = self.rt.last_reset
            self.get_logger().info(f'in control from the state stamped {stamp_ns * 1e-9:.3f} s, '
                                   f'from the applied {self.joint} {applied:.4g}')

    def _publish_command(self, stamp_ns, u):
        self.pub_cmd.publish(convert.build_joint_command(self.joint, u, stamp_ns))
        shell.publish_watched(self.pub_debug, lambda: convert.build_debug(*self.rt.loop.debug))

    def on_actuators(self, msg):
        try:
            value = convert.parse_joint_state(msg).get(self.joint)
        except ValidationError:
            return
        if value is not None:
            stamp_ns = convert.stamp_to_ns(msg.header.stamp)  # the step's, as its odometry
            reset = self.rt.last_reset
            self.rt.set_applied(value, stamp_ns)
            for answer in self.rt.take_answers():  # held steps, now with their applied value
                self._publish_command(*answer)
            self._log_reset(reset)

    def setpoint_limits(self):
        vmax = self.common['max_speed'] or self.top_speed
        return {'depth': (0.0, self.common['max_depth']), 'speed': (0.0, vmax)}

    def on_setpoint(self, msg, info):
        source_ns = info.get('source_timestamp') or 0
        if not self.inbox.admit(source_ns, info.get('publication_sequence_number')):
            return  # the copy from the other subscription (or a stale one)
        try:
            value = convert.parse_setpoint(self.kind, msg, self.setpoint_limits())
        except ValidationError as err:
            self.refused_setpoints += 1
            self.last_refusal = (str(err), source_ns)
            kept = 'none yet' if self.rt.setpoint is None else f'{self.rt.setpoint:g}'
            self.get_logger().warning(f'setpoint refused: {err}; keeping the previous ({kept})')
            self.publish_diagnostics()  # the refused publisher learns why now, not in 1 s
            return
        self._activate(value)

    def _activate(self, value):
        """Make a validated setpoint active and report it (``active_setpoint``, the log)."""
        changed, lines = self.inbox.apply(value, time.monotonic())
        if not changed:
            return
        self.rt.set_setpoint(value)
        self.pub_active.publish(Float64(data=value))
        for level, text in lines:
            (self.get_logger().info if level == 'info' else self.get_logger().debug)(text)

    def _log_setpoint_summary(self):
        text = self.inbox.summary(time.monotonic())
        if text:
            self.get_logger().info(text)

    def _on_incompatible(self, event):
        # Only the transient-local subscription has this handler: a volatile publisher does not
        # match it but matches the volatile one. A publisher that neither accepts (best effort)
        # is still reported, by rclpy's default warning of the volatile subscription.
        self.get_logger().debug('setpoint publisher with a QoS the transient-local subscription '
                                'does not match (the volatile one serves a volatile publisher)')

    def watchdog(self):
        # A stamped actuators/state source on the graph: resets wait for the value of their step
        self.rt.expect_applied = self.count_publishers(self.act_topic) > 0
        now = self.now_s()
        if now is None:
            return  # no /clock yet: nothing can be judged old (a sim-time timer rarely runs then)
        was = self.rt.failsafe
        if self.rt.check_timeout(now) and not was and self.last_state is not None:
            self.get_logger().error(
                f'no odom for more than {self.rt.state_timeout:g} s: FAILSAFE, commanding neutral '
                f'{self.joint}')
        if self.rt.failsafe and self.last_state is not None:
            stamp = self.get_clock().now().nanoseconds
            self.pub_cmd.publish(convert.build_joint_command(self.joint, 0.0, stamp))
        if self.rt.failsafe and not was:
            self.publish_diagnostics()

    def on_set_parameters(self, params):
        common = dict(self.common)
        values = dict(self.loop_values)
        for p in params:
            if p.name in common:
                common[p.name] = p.value
            elif p.name in values:
                values[p.name] = p.value
        try:
            for name in ('state_timeout', 'nominal_dt'):
                v = common[name]
                if not (isinstance(v, float) and v == v and v > 0):
                    raise ValueError(f'{name} must be a positive finite number, got {v!r}')
            loop = build_loop(self.kind, values) if values != self.loop_values else None
        except (ValueError, TypeError) as err:
            return SetParametersResult(successful=False, reason=str(err))
        self.common, self.loop_values = common, values
        self.rt.state_timeout = common['state_timeout']
        self.rt.nominal_dt = common['nominal_dt']
        if loop is not None:
            self.rt.replace_loop(loop, self.last_state)
            self.get_logger().info('loop reconfigured (' + ', '.join(
                f'{p.name}={p.value}' for p in params) + '): ' + describe(loop))
        return SetParametersResult(successful=True)

    def publish_diagnostics(self, periodic=False):
        values = {'setpoint': '' if self.rt.setpoint is None else f'{self.rt.setpoint:g}',
                  'command': f'{self.rt.command:g}', 'refused_setpoints': self.refused_setpoints,
                  'last_refused_reason': self.last_refusal[0],
                  'last_refused_source_stamp': self.last_refusal[1],
                  'state_gaps': self.rt.gaps,
                  'refused_odom': self.refused_odom,
                  # node clock [s] of the last odom taken: what state_timeout is counted from
                  'last_odom_received': ('' if self.rt.last_receipt is None
                                         else f'{self.rt.last_receipt:.6f}')}
        labels, dbg = self.rt.loop.debug
        values.update({k: f'{v:.6g}' for k, v in zip(labels, dbg)})
        values.update({f'in_effect.{k}': f'{format_value(v)} ({src})'
                       for k, (v, src) in in_effect(self.rt.loop).items()})
        if self.rt.failsafe:
            level = convert.DIAG_ERROR
            text = ('failsafe: no odom yet' if self.last_state is None else
                    f'failsafe: odom older than {self.rt.state_timeout:g} s, neutral command')
        elif self.gap_text is not None:
            # reported twice: at once, and by the next 1 Hz status, so a late listener sees it
            level, text = convert.DIAG_ERROR, self.gap_text
        else:
            level, text = convert.DIAG_OK, self.rt.loop.mode or 'tracking'
        self.pub_diag.publish(convert.build_diagnostics(
            self.get_fully_qualified_name(), level, text, values,
            self.get_clock().now().nanoseconds))
        if periodic:
            self.gap_text = None


def run(kind, args=None):
    """``main`` of a controller node: spin until Ctrl-C; exit 0 on Ctrl-C, 2 on bad parameters."""
    return shell.run_node(lambda: LoopNode(kind), f'{kind}_controller', args)
