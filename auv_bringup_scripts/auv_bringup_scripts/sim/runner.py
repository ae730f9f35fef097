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
The closed-loop runs of ``auv sim``: the same cores as the ROS nodes, in-process.

:func:`run` builds a scenario's plant and loops and steps them through the closed-loop engine
(:mod:`auv_adrc_controller.engine`): one step does exactly what one lockstep step of the ROS graph
does, in the same order and with the same arithmetic (which is why a noise-free lockstep ROS run
reproduces it), on the ``python`` backend (the readable classes) or the ``compiled`` one
(:mod:`auv_bringup_scripts.sim.fast`), equal to 1e-9. With ``record`` the run is written as MCAP
with the topics, types and QoS of the ROS recorder, so ``auv bag info`` and ``auv report`` read
both alike. A mission runs through :class:`MissionDriver` (the mission player's own runner).
"""
from dataclasses import dataclass, field
import math

from auv_bringup_scripts.sim.scenario import (_plant_values, _vehicle, environment,
                                              initial_state, JOINT, LOOPS, REGISTRY, Scenario,
                                              ScenarioError)
from auv_msgs_py import frames, topics
from auv_msgs_py.frames import JOINT_PROPELLER, JOINT_RUDDER, JOINT_STERN_PLANE

import numpy as np


__all__ = ['SimResult', 'BackendError', 'MissionDriver', 'run', 'compare', 'BACKENDS',
           'build', 'build_loops', 'measured', 'result', 'signals', 'heading_deg']


class MissionDriver:
    """
    Drives a headless run with a mission (the :class:`auv_adrc_controller.engine.Timetable`
    protocol): the mission player's :class:`~auv_bringup_scripts.mission.MissionRunner` on the
    measured state of every sample (mission time = simulation time). A ``plant`` step goes through
    :func:`auv_model.parameters.disturbance_change`, the plant node's own check and models, and
    is applied at the sample, as the node applies it at a step boundary. ``events`` collects the
    runner's progress lines (the player's log); ``done`` once the mission completed or failed.
    """

    def __init__(self, mission, plant_values):
        from auv_bringup_scripts.mission import measured_value, MissionRunner
        self.runner = MissionRunner(mission)
        self.values = dict(plant_values)
        self.events = []
        self._measured_value = measured_value  # imported once, not at every sample

    @property
    def done(self):
        return self.runner.status != 'running'

    def step(self, t, measured, plant):
        due = dict(self.runner.update(t, {k: self._measured_value(k, measured) for k in LOOPS}))
        self.events.extend(self.runner.pop_events())
        for label, changes in self.runner.pop_plant_changes():
            self._apply(t, label, changes, plant)
        self.events.extend(self.runner.pop_events())
        return due

    def _apply(self, t, label, changes, plant):
        """A mission's plant step, checked and applied as the plant node does (rare)."""
        from auv_bringup_scripts.mission import show_plant
        from auv_model.parameters import disturbance_change
        try:
            self.values, current, noise = disturbance_change(self.values, changes)
        except ValueError as err:  # as the plant node refuses it
            self.runner.fail(t, f'{label}: plant {show_plant(changes)} not applied: {err}')
            return
        plant.set_disturbance(current, noise)
        # right after the step's own line (the runner may have gone on to the next steps)
        mine = [i for i, e in enumerate(self.events) if e.startswith(f't={t:.1f} s: {label}:')]
        self.events.insert(mine[-1] + 1 if mine else len(self.events),
                           f't={t:.1f} s: {label}: plant {show_plant(changes)} applied')


@dataclass
class SimResult:
    """Time series of one run (arrays of equal length, sampled at every control period)."""

    scenario: Scenario
    t: np.ndarray
    position: np.ndarray     # (N, 3) ground truth NED [m]
    euler: np.ndarray        # (N, 3) ground truth (φ, θ, ψ) [rad]
    nu: np.ndarray           # (N, 6) ground truth
    setpoint: dict           # loop -> (N,) (NaN before the first setpoint)
    command: dict            # loop -> (N,) controller output
    actuator: dict           # joint -> (N,) actual actuator value after servo dynamics
    wall_s: float
    stable: bool = True
    #: a mission run: its progress lines (as the mission player logs them) and how it ended
    events: list = field(default_factory=list)
    mission_status: str = ''   # '' (no mission), 'done', 'failed' or 'running' (duration over)

    @property
    def rtf(self):
        """Simulated seconds per wall second."""
        return float(self.t[-1] - self.t[0] + self.scenario.period) / max(self.wall_s, 1e-12)

    def metrics(self):
        """
        Per-loop tracking metrics, settling band from the loop registry, and per-actuator effort
        (:func:`auv_adrc_controller.metrics.actuator_metrics`), the functions of ``auv report``.
        """
        from auv_adrc_controller import metrics as M
        from auv_model.params import Remus100Params
        out = {}
        for kind in LOOPS:
            spec = REGISTRY[kind]
            ref = self.setpoint[kind]
            if not np.isfinite(ref).any():
                out[kind] = None
                continue
            out[kind] = M.tracking_metrics(self.t, measured(self, kind), ref,
                                           band_abs=spec.settle_band, angle=spec.angle)
        p = Remus100Params()
        for kind in LOOPS:
            j = JOINT[kind]
            out[j] = M.actuator_metrics(self.t, self.actuator[j], p.joint_limit(j),
                                        command=self.command[kind])
        out['stable'] = self.stable
        return out


def measured(res, kind):
    """
    The ground-truth value loop ``kind`` controls in a :class:`SimResult`: depth [m], surge
    speed [m/s] or heading [rad].
    """
    if kind == 'depth':
        return res.position[:, 2]
    if kind == 'speed':
        return res.nu[:, 0]
    return res.euler[:, 2]


def build(scn, overrides=None):
    """The plant runtime and the three loop runtimes of a scenario."""
    from auv_adrc_controller.runtime import LoopRuntime
    from auv_model.plant import Plant
    from auv_model.plant_runtime import PlantRuntime
    current, noise = environment(scn)
    plant = Plant(params=_vehicle(scn), dt=scn.dt, current=current, noise=noise, seed=scn.seed,
                  initial=initial_state(scn))
    prt = PlantRuntime(plant, round(scn.period * 1e9), scn.cmd_timeout)
    return prt, {kind: LoopRuntime(kind, loop, scn.state_timeout, scn.period)
                 for kind, loop in build_loops(scn, overrides).items()}


def build_loops(scn, overrides=None):
    """The three readable loop objects of a scenario with ``overrides`` (loop -> parameters)."""
    from auv_adrc_controller.runtime import build_loop
    loops = {}
    for kind in LOOPS:
        values = dict(scn.controllers.get(kind, {}))
        values.update((overrides or {}).get(kind, {}))
        try:
            loops[kind] = build_loop(kind, values)
        except ValueError as err:
            raise ScenarioError(f'controllers.{kind}: {err}') from None
    return loops


#: Simulation backends of :func:`run` (and ``auv sim --backend``, ``tuning --backend``).
BACKENDS = {
    'auto': 'compiled when possible (no --output recording), else python',
    'compiled': 'the numba closed loop (auv_bringup_scripts.sim.fast, auv_adrc_controller.fast, '
                'auv_model.fast); fails with the reason when it cannot run the scenario',
    'python': 'the readable classes step by step (LoopRuntime, PlantRuntime: the code the ROS '
              'nodes run)',
}


class BackendError(ScenarioError):
    """The requested backend cannot run this scenario; the message says why."""


def run(scn, record=None, overrides=None, overwrite=False, progress=None, backend='auto'):
    """
    Simulate ``scn``; optionally write the MCAP file ``record``. Returns a :class:`SimResult`.

    ``overrides`` maps loop -> parameter overrides (e.g. ``{'depth': {'controller': 'pid'}}``).
    A run whose state diverges (non-finite, or deeper than 1000 m) stops early with
    ``stable=False``. ``backend`` (:data:`BACKENDS`): ``'python'`` runs the readable classes
    step by step (:func:`auv_adrc_controller.engine.run_python`, the specification);
    ``'compiled'`` the compiled closed loop (:mod:`auv_bringup_scripts.sim.fast`, i.e.
    :func:`auv_adrc_controller.engine.run_compiled`: same arithmetic, same random numbers --
    sensor noise and Gauss-Markov current included --, equal to 1e-9, tested), raising
    :class:`BackendError` when it cannot (``record``); ``'auto'`` the compiled loop when it can.
    """
    if backend not in BACKENDS:
        raise ValueError(f'backend must be one of {", ".join(BACKENDS)}, got {backend!r}')
    if scn.mission is not None and backend == 'compiled':
        raise BackendError('backend compiled: a mission decides its setpoints from the run (its '
                           'wait steps); the compiled loop runs a timetable (use --backend '
                           'python or auto)')
    if backend != 'python' and scn.mission is None:
        from auv_bringup_scripts.sim import fast as fastsim
        try:
            if record is not None:
                raise fastsim.NotSupported('the compiled loop does not write MCAP recordings '
                                           '(use the python or auto backend with --output)')
            return fastsim.simulate(scn, overrides)
        except fastsim.NotSupported as err:
            if backend == 'compiled':
                raise BackendError(f'backend compiled: {err}') from None
    from auv_adrc_controller import engine
    prt, loops = build(scn, overrides)
    writer = _Recorder(record, overwrite, loops, prt.plant.noise) if record else None
    driver = (MissionDriver(scn.mission, _plant_values(scn)) if scn.mission is not None else
              engine.Timetable(scn.setpoints, scn.current_changes))
    try:
        trace = engine.run_python(prt, loops, [], _samples(scn), driver=driver,
                                  on_sample=writer.step if writer else None, progress=progress)
    finally:
        if writer is not None:
            writer.close()
    res = result(scn, trace)
    if scn.mission is not None:
        res.events, res.mission_status = driver.events, driver.runner.status
    return res


def _samples(scn):
    return int(round(scn.duration / scn.period)) + 1


def result(scn, trace):
    """The :class:`SimResult` of an :class:`auv_adrc_controller.engine.Trace` (either backend)."""
    cols = {kind: j for j, kind in enumerate(LOOPS)}
    return SimResult(scn, trace.t, trace.position, trace.euler, trace.nu,
                     {k: trace.setpoint[:, j].copy() for k, j in cols.items()},
                     {k: trace.command[:, j].copy() for k, j in cols.items()},
                     {JOINT[k]: trace.actuator[:, j].copy() for k, j in cols.items()},
                     trace.wall_s, trace.stable)


def signals(res):
    """
    The recorded signals of a :class:`SimResult` by name (``position.depth``, ``command.speed``,
    ``actuator.rudder``, ...), each an (N,) array.
    """
    out = {'t': res.t}
    for name, arr, cols in (('position', res.position, ('north', 'east', 'depth')),
                            ('euler', res.euler, ('phi', 'theta', 'psi')),
                            ('nu', res.nu, ('u', 'v', 'w', 'p', 'q', 'r'))):
        out.update((f'{name}.{c}', arr[:, i]) for i, c in enumerate(cols))
    for name in ('setpoint', 'command', 'actuator'):
        out.update((f'{name}.{k}', v) for k, v in sorted(getattr(res, name).items()))
    return out


def compare(scn, overrides=None):
    """
    Run ``scn`` on the python and the compiled backend; returns ``(diff, python, compiled)``.

    ``diff`` maps each signal of :func:`signals` to the largest absolute difference between the
    two runs (both NaN counts as equal; runs of different length or stability give ``inf``).
    Raises :class:`BackendError` when the compiled backend cannot run the scenario.
    """
    a = run(scn, overrides=overrides, backend='python')
    b = run(scn, overrides=overrides, backend='compiled')
    sa, sb = signals(a), signals(b)
    diff = {}
    for name, x in sa.items():
        y = sb[name]
        if x.shape != y.shape or a.stable != b.stable:
            diff[name] = math.inf
            continue
        both_nan = np.isnan(x) & np.isnan(y)
        d = np.abs(np.where(both_nan, 0.0, x - y))
        diff[name] = float(np.max(np.where(np.isnan(d), math.inf, d))) if len(d) else 0.0
    return diff, a, b


class _Recorder:
    """
    Writes a run with the ROS recorder's layout (topics and types of DESIGN.md; frames and
    odom covariance as the plant node in the root namespace publishes them).
    """

    def __init__(self, path, overwrite, loops, noise=None):
        from auv_bringup_scripts.bag.writer import BagWriter
        self.w = BagWriter(path, overwrite=overwrite)
        self.loops = loops
        self.pose_cov, self.twist_cov = noise.covariance() if noise is not None else (None, None)
        for name in (topics.ODOM, topics.ODOM_GROUND_TRUTH, topics.ACTUATORS_CMD,
                     topics.ACTUATORS_STATE, *topics.SETPOINT_TOPICS.values(),
                     *(topics.debug_topic(k) for k in LOOPS), topics.CLOCK):
            self.w.add_topic('/' + name.lstrip('/'), topics.TOPIC_TYPES[name])

    def step(self, stamp, truth, meas, act, changed, cmds):
        from auv_msgs_py import convert
        loops = self.loops
        lt = max(stamp, 1)  # MCAP log time of sim runs = simulation time (rosbag2 with sim time)
        w = self.w
        w.write_message(topics.CLOCK, convert.build_clock(stamp), lt)
        w.write_message('/' + topics.ODOM, convert.build_odometry(
            meas.position, meas.quaternion, meas.nu, stamp, pose_covariance=self.pose_cov,
            twist_covariance=self.twist_cov), lt)
        w.write_message('/' + topics.ODOM_GROUND_TRUTH, convert.build_odometry(
            truth.position, truth.quaternion, truth.nu, stamp), lt)
        w.write_message('/' + topics.ACTUATORS_STATE, convert.build_joint_state(
            {JOINT_STERN_PLANE: act.stern_plane, JOINT_RUDDER: act.rudder,
             JOINT_PROPELLER: act.propeller}, stamp), lt)
        for kind, v in changed.items():
            w.write_message('/' + topics.SETPOINT_TOPICS[kind], convert.build_setpoint(kind, v),
                            lt)
        for kind, u in cmds.items():
            w.write_message('/' + topics.ACTUATORS_CMD,
                            convert.build_joint_command(JOINT[kind], u, stamp), lt)
            labels, values = loops[kind].loop.debug
            w.write_message('/' + topics.debug_topic(kind), convert.build_debug(labels, values),
                            lt)

    def close(self):
        self.w.close()


def heading_deg(rad):
    """Heading for display [deg] in [0, 360)."""
    return float(np.degrees(frames.wrap_angle(rad)) % 360.0)
