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
``plant`` node: integrates the 6-DOF REMUS 100 model and publishes its state.

Publishes (names and QoS from :mod:`auv_msgs_py`): ``odom`` (with the sensor-noise model and its
covariance), ``odom/ground_truth``, ``actuators/state`` at ``publish_rate``, all in ``frame_id`` ->
``child_frame_id`` (default ``world_ned`` -> ``<ns>/base_link_frd``), plus ``odom/enu`` (REP-103
view, with ``publish_enu``) and ``/tf`` (when tf2_msgs is installed); ``/clock`` when
``use_sim_time`` is true; ``/diagnostics`` at 1 Hz (with the median and p99 loop latency -- receipt
of ``actuators/cmd`` minus the publish time of the state it answers -- over that period).
Subscribes ``actuators/cmd`` and merges joints by name. With ``trace_dir`` set it also writes an
event trace for measurements made after the run (:mod:`auv_model.plant_trace`).

Modes
-----
* real time (default): a steady wall timer advances the model one publish period per tick;
  stamps are the node's clock. A late tick (a busy machine skips timer periods) integrates the
  periods it missed, with the commands held, so the model keeps pace with its stamps (at most
  ``MAX_CATCH_UP_S`` at once; the rest of a longer stall is skipped and reported);
  ``caught_up_periods`` and ``skipped_s`` on ``/diagnostics`` count both.
* ``use_sim_time:=true``: stamps are simulation time (``k * period``), published on ``/clock``; the
  model advances ``real_time_factor`` times faster than the wall clock, but never more than
  ``max_lead`` simulated seconds ahead of a controller's last command (a stalled controller pauses
  the simulation instead of failing safe; one silent for ``lockstep_timeout`` is reported).
* ``lockstep:=true`` (implies sim-time stamps): after publishing state k the plant waits until
  every joint in ``lockstep_joints`` has been answered with a command stamped with state k's stamp,
  then integrates to k+1 at once. A controller that does not answer within ``lockstep_timeout``
  [s wall] is reported (ERROR, by name) and the plant proceeds with the held command instead of
  hanging.

Run-time disturbance
--------------------
The current (``current_*``) and the sensor noise (``noise``, ``noise_*_std``) may be changed while
the plant runs (``auv param set``, a mission's ``plant:`` step). An on-set-parameters callback
validates the change (:func:`auv_model.parameters.disturbance_change`: ranges of the table, NaN
refused with the reason, the old value stays) and swaps the models in
(:meth:`auv_model.plant.Plant.set_disturbance`). The callback runs on the node's executor, like
the ticks, so the swap lands between two publish periods, never inside an integration. Each change
is logged once at INFO; ``/diagnostics`` reports the active disturbance (``disturbance``,
``current_ned_mps``, ``noise``, ``disturbance_changes``).

All of the arithmetic is in :class:`auv_model.plant_runtime.PlantRuntime`, shared with ``auv sim``.
"""
import collections
import os
import sys
import time

from auv_model.parameters import check_plant_values, describe_disturbance, \
    disturbance_change, disturbance_models, DISTURBANCE_PARAMETERS, PLANT_PARAMETERS as PARAMETERS
from auv_model.params import Remus100Params
from auv_model.plant import Plant
from auv_model.plant_runtime import PlantRuntime, RealTimePace
from auv_model.plant_trace import latency_summary_ms, trace_path, TraceWriter
from auv_model.state import ActuatorCommand, VehicleState
from auv_msgs_py import convert, qos, topics
from auv_msgs_py.frames import JOINT_PROPELLER, JOINT_RUDDER, JOINT_STERN_PLANE, resolve_frames
from auv_msgs_py.loops import JOINT_NODE
from auv_msgs_py.nodes import shell
from auv_msgs_py.validate import ValidationError

from diagnostic_msgs.msg import DiagnosticArray
from nav_msgs.msg import Odometry
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rosgraph_msgs.msg import Clock as ClockMsg
from sensor_msgs.msg import JointState

#: Which controller owns which joint (for messages that name the missing controller).
JOINT_OWNER = JOINT_NODE


class PlantNode(Node):
    """Thin ROS shell around :class:`PlantRuntime` (see the module docstring)."""

    def __init__(self, **kwargs):
        super().__init__('plant', **kwargs)
        p = shell.declare_many(self, PARAMETERS)
        check_plant_values(p)  # ValueError -> main exits 2 with the reason
        self.cfg = p
        vehicle = (Remus100Params.from_yaml(p['vehicle_params_file'])
                   if p['vehicle_params_file'] else Remus100Params())
        period_ns = round(1e9 / p['publish_rate'])
        dt_ns = round(p['dt'] * 1e9)
        period_ns = max(dt_ns, round(period_ns / dt_ns) * dt_ns)
        current, noise = disturbance_models(p)
        initial = VehicleState.from_euler(
            (p['initial_north'], p['initial_east'], p['initial_depth']),
            (0.0, 0.0, p['initial_heading']), (p['initial_speed'], 0, 0, 0, 0, 0))
        plant = Plant(params=vehicle, dt=dt_ns * 1e-9, current=current, noise=noise,
                      seed=p['seed'], initial=initial)
        self.rt = PlantRuntime(plant, period_ns, p['cmd_timeout'])
        self.frame_id, self.child_frame_id = resolve_frames(p['frame_id'], p['child_frame_id'],
                                                            self.get_namespace())
        # odom's covariance from the noise model; odom/ground_truth is exact (zero covariance)
        self.pose_cov, self.twist_cov = noise.covariance() if noise else (None, None)
        # Load the compiled kernels now (numba cache), not on the first tick: otherwise the
        # first period takes ~1 s and every controller sees a stale state at start-up.
        Plant(params=vehicle, dt=dt_ns * 1e-9).step(ActuatorCommand())
        self.sim_time = bool(self.get_parameter('use_sim_time').value) or p['lockstep']
        self.lockstep = p['lockstep']
        self.lockstep_joints = tuple(p['lockstep_joints'])
        self.steady = Clock(clock_type=ClockType.STEADY_TIME)

        self.pub_odom = self.create_publisher(Odometry, topics.ODOM,
                                              shell.to_qos_profile(qos.STATE))
        self.pub_truth = self.create_publisher(Odometry, topics.ODOM_GROUND_TRUTH,
                                               shell.to_qos_profile(qos.STATE))
        self.pub_enu = (self.create_publisher(Odometry, topics.ODOM_ENU,
                                              shell.to_qos_profile(qos.STATE))
                        if p['publish_enu'] else None)
        self.tf_msg, self.pub_tf = None, None
        if p['publish_tf']:
            try:
                from tf2_msgs.msg import TFMessage
            except ImportError:
                self.get_logger().info('no /tf: tf2_msgs is not installed (the ROS 2 wheels on '
                                       'PyPI lack it; `make tf2` generates it, see README)')
            else:
                self.tf_msg = TFMessage
                self.pub_tf = self.create_publisher(TFMessage, topics.TF,
                                                    shell.to_qos_profile(qos.TF))
        self.pub_act = self.create_publisher(JointState, topics.ACTUATORS_STATE,
                                             shell.to_qos_profile(qos.STATE))
        self.pub_diag = self.create_publisher(DiagnosticArray, topics.DIAGNOSTICS,
                                              shell.to_qos_profile(qos.DIAGNOSTICS))
        self.pub_clock = (self.create_publisher(ClockMsg, topics.CLOCK,
                                                shell.to_qos_profile(qos.CLOCK))
                          if self.sim_time else None)
        self.create_subscription(JointState, topics.ACTUATORS_CMD, self.on_command,
                                 shell.to_qos_profile(qos.COMMAND))

        self.answered = set()          # joints that answered the current state (lockstep)
        self.published_at = collections.OrderedDict()  # stamp_ns -> monotonic publish time
        self.latencies = []            # loop latencies [s] since the last diagnostics
        self.trace = None
        if p['trace_dir']:
            if not os.path.isdir(p['trace_dir']):
                raise ValueError(f'trace_dir: {p["trace_dir"]!r} is not a directory')
            self.trace = TraceWriter(trace_path(p['trace_dir'], self.get_fully_qualified_name()))
        self.rejected = 0
        self.missing_reported = set()
        self.given_up = set()   # sim time: joints whose silent controller is no longer waited for
        self.lag_since = None   # sim time: since when (monotonic) a controller is too far behind
        self.wait_started = time.monotonic()
        self.wall_t0 = time.monotonic()
        self.disturbance_changes = 0
        self.add_on_set_parameters_callback(self.on_set_parameters)

        if self.lockstep:
            # State 0 is published only once every expected controller is on the graph, so the
            # first step is not lost to discovery (which would break determinism).
            self.graph_ready_since = None
            self.current_stamp = None
            self.create_timer(0.05, self.check_lockstep, clock=self.steady)
        else:
            self.publish_state()
            period = self.rt.period_ns * 1e-9
            # real time: model time keeps pace with the wall clock of the stamps
            self.pace = RealTimePace(period, time.monotonic(), self.rt.k, self.MAX_CATCH_UP_S)
            if self.sim_time:
                period /= p['real_time_factor']
            self.create_timer(period, self.tick, clock=self.steady)
        self.create_timer(1.0, self.publish_diagnostics, clock=self.steady)
        mode = 'lockstep' if self.lockstep else ('sim time' if self.sim_time else 'real time')
        self.get_logger().info(
            f'REMUS 100 plant up: dt={self.rt.plant.dt:g} s, publish period '
            f'{self.rt.period_ns * 1e-9:g} s, {mode}, noise {"on" if noise else "off"}, odom '
            f'{self.frame_id} -> {self.child_frame_id}{" (+ odom/enu)" if self.pub_enu else ""}'
            f'{", /tf" if self.pub_tf else ""}')

    # -- time -------------------------------------------------------------------------------
    def now_s(self):
        """Time used for command ages: simulation time, or the node clock in real-time mode."""
        if self.sim_time:
            return self.rt.t
        return self.get_clock().now().nanoseconds * 1e-9

    def stamp_ns(self):
        if self.sim_time:
            return self.rt.stamp_ns
        return self.get_clock().now().nanoseconds

    # -- publishing -------------------------------------------------------------------------
    def publish_state(self):
        stamp = self.stamp_ns()
        self.current_stamp = stamp
        self.answered = set()
        self.wait_started = time.monotonic()
        if self.pub_clock is not None:
            self.pub_clock.publish(convert.build_clock(stamp))
        truth = self.rt.plant.truth
        meas = self.rt.plant.measure()
        mono_ns = time.monotonic_ns()
        self.published_at[stamp] = mono_ns * 1e-9
        while len(self.published_at) > 512:
            self.published_at.popitem(last=False)
        ids = {'frame_id': self.frame_id, 'child_frame_id': self.child_frame_id}
        odom = convert.build_odometry(meas.position, meas.quaternion, meas.nu, stamp,
                                      pose_covariance=self.pose_cov,
                                      twist_covariance=self.twist_cov, **ids)
        self.pub_odom.publish(odom)
        # what only observers read: built and sent while some subscriber is matched
        shell.publish_watched(self.pub_truth, lambda: convert.build_odometry(
            truth.position, truth.quaternion, truth.nu, stamp, **ids))
        if self.pub_enu is not None:
            shell.publish_watched(self.pub_enu, lambda: convert.odometry_to_enu(odom))
        if self.pub_tf is not None:
            shell.publish_watched(self.pub_tf, lambda: self.tf_msg(transforms=[
                convert.build_transform(meas.position, meas.quaternion, stamp, **ids)]))
        act = self.rt.plant.actuators
        self.pub_act.publish(convert.build_joint_state(
            {JOINT_STERN_PLANE: act.stern_plane, JOINT_RUDDER: act.rudder,
             JOINT_PROPELLER: act.propeller}, stamp))
        if self.trace is not None:
            self.trace.state(stamp, mono_ns)

    #: Real time: the most model time [s] one late tick integrates to catch up with the wall clock.
    MAX_CATCH_UP_S = 1.0

    def tick(self):
        if self.sim_time:
            if self.outrunning_controllers():
                return
            self.rt.advance(self.now_s())
        else:
            # Real time: the stamps are the wall clock, so the model must keep its pace; a late
            # tick integrates the periods it missed with the commands held, as the sea would.
            n, skipped_s = self.pace.due(time.monotonic(), self.rt.k)
            if skipped_s:
                self.get_logger().warning(
                    f'real time: the process was stalled; {skipped_s:.2f} s of model time '
                    f'skipped (at most {self.MAX_CATCH_UP_S:g} s is caught up)',
                    throttle_duration_sec=5.0)
            for _ in range(n):
                self.rt.advance(self.now_s())
        self.publish_state()

    def outrunning_controllers(self):
        """
        Sim time: True while stepping on would leave a controller more than ``max_lead``
        behind. A wall-clock stall of a controller would otherwise be ``real_time_factor`` times
        longer in simulated time and exceed its ``state_timeout`` (and this plant's
        ``cmd_timeout``): at 2x, a 0.25 s hiccup already made a loop fail safe. A controller
        silent for ``lockstep_timeout`` [s wall] is reported and no longer waited for until it
        answers again.
        """
        lead = self.cfg['max_lead']
        late = (self.rt.lagging(self.lockstep_joints, round(lead * 1e9)) - self.given_up
                if lead > 0 else set())
        if not late:
            self.lag_since = None
            return False
        now = time.monotonic()
        if self.lag_since is None:
            self.lag_since = now
        waited = now - self.lag_since
        if waited < self.cfg['lockstep_timeout']:
            return True
        names = ', '.join(f'{JOINT_OWNER[j]} ({j})' for j in sorted(late))
        self.get_logger().error(
            f'sim time: no command from {names} for {waited:.2f} s (wall) at t={self.rt.t:.3f} s; '
            'going on without waiting for it')
        self.given_up |= late
        self.missing_reported.update(JOINT_OWNER[j] for j in late)
        self.lag_since = None
        return False

    # -- commands ---------------------------------------------------------------------------
    def on_command(self, msg):
        try:
            values = convert.parse_joint_state(msg)
        except ValidationError as err:
            self.rejected += 1
            self.get_logger().warning(f'actuators/cmd dropped: {err}', throttle_duration_sec=1.0)
            return
        stamp = convert.stamp_to_ns(msg.header.stamp)
        now_ns = time.monotonic_ns()
        if self.trace is not None:
            self.trace.command(stamp, now_ns)
        sent = self.published_at.get(stamp)
        if sent is not None and len(self.latencies) < 100_000:
            self.latencies.append(now_ns * 1e-9 - sent)
        report = self.rt.command(values, self.now_s())
        self.rt.note_answer(values, stamp)
        self.given_up -= set(values)
        for joint, (asked, held) in report.saturated.items():
            self.get_logger().warning(
                f'actuators/cmd {joint}={asked:.4g} outside the actuator limits, saturated to '
                f'{held:.4g}', throttle_duration_sec=1.0)
        if self.lockstep and stamp == self.current_stamp:
            self.answered.update(values)
            if self.answered.issuperset(self.lockstep_joints):
                self.rt.advance(self.now_s())
                self.publish_state()

    def graph_ready(self):
        n = len(self.lockstep_joints)
        return (self.count_subscribers(self.pub_odom.topic_name) >= n
                and self.count_publishers(self.pub_odom.topic_name.rsplit('/', 1)[0] + '/'
                                          + topics.ACTUATORS_CMD) >= n)

    def check_lockstep(self):
        if self.current_stamp is None:  # waiting for the controllers to appear
            if not self.graph_ready():
                self.graph_ready_since = None
                if time.monotonic() - self.wall_t0 > self.cfg['lockstep_timeout']:
                    owners = ', '.join(JOINT_OWNER[j] for j in self.lockstep_joints)
                    self.get_logger().warning(
                        'lockstep: waiting for the controllers to subscribe to odom and publish '
                        f'actuators/cmd ({owners})', throttle_duration_sec=5.0)
                return
            if self.graph_ready_since is None:
                self.graph_ready_since = time.monotonic()
            if time.monotonic() - self.graph_ready_since < 0.5:  # let both sides match
                return
            self.wall_t0 = time.monotonic()
            self.get_logger().info('lockstep: publishing state 0 (every controller is on the '
                                   'graph)')
            self.publish_state()
            return
        waited = time.monotonic() - self.wait_started
        if waited < self.cfg['lockstep_timeout']:
            return
        missing = sorted(set(self.lockstep_joints) - self.answered)
        names = ', '.join(f'{JOINT_OWNER[j]} ({j})' for j in missing)
        self.get_logger().error(
            f'lockstep: no answer to state t={self.rt.t:.3f} s after {waited:.2f} s from {names}; '
            'proceeding with the held command', throttle_duration_sec=5.0)
        self.missing_reported.update(JOINT_OWNER[j] for j in missing)
        self.rt.advance(self.now_s())
        self.publish_state()

    # -- run-time parameters ----------------------------------------------------------------
    #: Writable timing parameters, applied from the next period on (rclpy checks their ranges).
    TIMING_PARAMETERS = ('cmd_timeout', 'max_lead', 'lockstep_timeout')

    def on_set_parameters(self, params):
        """
        Validate a change of the disturbance parameters and swap the models in (see the
        module docstring); apply a change of :attr:`TIMING_PARAMETERS` (reported on
        /diagnostics, the values in effect). Other parameters are left to rclpy's own checks.
        """
        changes = {p.name: p.value for p in params if p.name in DISTURBANCE_PARAMETERS}
        timing = {p.name: float(p.value) for p in params if p.name in self.TIMING_PARAMETERS}
        if changes:
            try:
                values, current, noise = disturbance_change(self.cfg, changes)
            except ValueError as err:
                return shell.refuse(str(err))
        if timing:
            what = ', '.join(f'{n} {self.cfg[n]} -> {v}' for n, v in timing.items())
            self.cfg.update(timing)
            self.rt.cmd_timeout = self.cfg['cmd_timeout']
            self.get_logger().info(f'timing changed ({what})')
        if not changes:
            return shell.accept()
        before = {n: self.cfg[n] for n in changes}
        self.cfg = values
        self.rt.plant.set_disturbance(current, noise)
        self.pose_cov, self.twist_cov = noise.covariance() if noise else (None, None)
        self.disturbance_changes += 1
        what = ', '.join(f'{n} {before[n]} -> {v}' for n, v in changes.items())
        self.get_logger().info(f'disturbance changed at t={self.rt.t:.3f} s ({what}): now '
                               f'{describe_disturbance(current, noise)}')
        return shell.accept()

    # -- diagnostics ------------------------------------------------------------------------
    def publish_diagnostics(self):
        now = self.now_s()
        self.rt.effective_command(now)
        stale = sorted(self.rt.timed_out)
        lat = latency_summary_ms(self.latencies)  # this period only: ~300 samples at 100 Hz
        self.latencies = []
        if self.trace is not None:
            self.trace.flush()
        values = {
            't_sim_s': f'{self.rt.t:.3f}',
            'steps': self.rt.k,
            'rtf': f'{self.rt.t / max(time.monotonic() - self.wall_t0, 1e-9):.2f}',
            'stale_joints': ','.join(stale),
            'rejected_commands': self.rejected,
            'saturated_commands': ','.join(f'{j}:{n}'
                                           for j, n in self.rt.saturation_count.items()),
            'lockstep_missing': ','.join(sorted(self.missing_reported)),
            'disturbance': describe_disturbance(self.rt.plant.current, self.rt.plant.noise),
            'current_ned_mps': ','.join(f'{v:.4g}' for v in self.rt.plant.current_velocity),
            'noise': 'on' if self.rt.plant.noise is not None else 'off',
            'disturbance_changes': self.disturbance_changes,
            **({} if self.sim_time or self.lockstep else
               {'caught_up_periods': self.pace.caught_up,
                'skipped_s': f'{self.pace.skipped_s:.3f}'}),
            **{f'{n}_s': f'{self.cfg[n]:g}' for n in self.TIMING_PARAMETERS},  # in effect
        }
        if lat['samples']:
            values['loop_latency_median_ms'] = f'{lat["median"]:.3f}'
            values['loop_latency_p99_ms'] = f'{lat["p99"]:.3f}'
        act = self.rt.plant.actuators
        if self.missing_reported:
            level, text = convert.DIAG_ERROR, ('lockstep: controllers missing' if self.lockstep
                                               else 'sim time: controllers silent, not waited for')
        elif stale:
            level, text = convert.DIAG_WARN, f'stale commands, neutral: {", ".join(stale)}'
        elif any(act.saturated):
            level, text = convert.DIAG_WARN, 'actuator saturated'
        else:
            level, text = convert.DIAG_OK, 'running'
        self.missing_reported = set()
        self.pub_diag.publish(convert.build_diagnostics(
            self.get_fully_qualified_name(), level, text, values, self.stamp_ns()))

    def destroy_node(self):
        if self.trace is not None:
            self.trace.close()
        return super().destroy_node()


def main(args=None):
    return shell.run_node(PlantNode, 'plant', args)


if __name__ == '__main__':
    sys.exit(main())
