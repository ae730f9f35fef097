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
The one closed-loop engine: a plant and the three loops stepped as one lockstep step of the ROS
graph, with two backends behind one interface.

One step ``k`` (both backends, same order, same arithmetic):

1. the plant's state ``k`` (``PlantRuntime``, stamp ``k * period``) is measured (truth plus the
   sensor errors of the sample, if the plant has noise);
2. setpoints due at ``t_k`` are applied: those scheduled at or before it (a timetable,
   :class:`Timetable`), or what a driver decides from the measured state (a mission's steps,
   :func:`run_python`'s ``driver``);
3. each loop's :class:`~auv_adrc_controller.runtime.LoopRuntime` computes its command from the
   state (``dt`` from the stamps; reset on the first state from the applied actuator value; depth
   and heading held until a setpoint exists);
4. the commands are saturated and held by the plant, which integrates one period.

* :func:`run_python` -- the readable classes step by step (``LoopRuntime``, ``PlantRuntime``: the
  code the ROS nodes run); the specification, and the only backend that can record every message
  (``on_sample``).
* :func:`run_compiled` -- the same loop compiled (:func:`auv_adrc_controller.fast.run_closed_loop`,
  the blocks' own step functions and the plant's compiled kernels), with the sensor errors and
  the current per plant step pre-drawn from the plant's random streams
  (:func:`auv_model.environment.draw_run`); equal to :func:`run_python` to 1e-9 (tested).

Both return a :class:`Trace`. It lives here (not in ``auv_bringup_scripts``) because the loop
studies of :mod:`auv_adrc_controller.loops` step through it too, and the controller package must
not import the composition layer; scenarios (YAML, recording, Monte Carlo, tuning) are
``auv_bringup_scripts.sim``'s business, on top of this engine.
"""
from dataclasses import dataclass
import time

from auv_msgs_py.loops import LOOP_JOINT, LOOPS

import numpy as np

__all__ = ['Trace', 'Timetable', 'run_python', 'run_compiled', 'run_loops', 'run_outage',
           'schedule_arrays']


@dataclass
class Trace:
    """
    One closed-loop run sampled at every control period (``m`` samples).

    Loop columns (``setpoint``, ``command``, ``actuator``) are in :data:`auv_msgs_py.loops.LOOPS`
    order; ``actuator`` is the applied value of each loop's joint (``LOOP_JOINT``).
    """

    t: np.ndarray            # (m,) [s]
    position: np.ndarray     # (m, 3) ground truth NED [m]
    euler: np.ndarray        # (m, 3) ground truth (phi, theta, psi) [rad]
    nu: np.ndarray           # (m, 6) ground truth body velocities
    setpoint: np.ndarray     # (m, 3) NaN before a loop's first setpoint
    command: np.ndarray      # (m, 3) controller outputs
    actuator: np.ndarray     # (m, 3) applied actuator values
    stable: bool
    wall_s: float


class Timetable:
    """
    The setpoints and current changes of a run at fixed times (a scenario's ``setpoints``).

    ``schedule`` is a time-sorted list of ``(t, {loop: value})``; ``changes`` a time-sorted list
    of ``(t, mean NED current [m/s])``. Each entry is due at the first sample at or after its
    ``t``; a current change goes through :meth:`auv_model.plant.Plant.set_disturbance` (the
    Gauss-Markov part goes on). This is the driver protocol of :func:`run_python`:
    ``step(t, measured, plant)`` returns the setpoints due now (``{loop: value}``, SI) and may
    change the plant's disturbance; ``done`` True ends the run after the sample (a timetable
    never does; a mission does when its last step has run).
    """

    done = False

    def __init__(self, schedule, changes=()):
        self.schedule, self.changes = list(schedule), list(changes)
        self.si = self.ci = 0

    def step(self, t, measured, plant):
        """The setpoints due at ``t`` [s]; applies the current changes due."""
        due = {}
        while self.si < len(self.schedule) and self.schedule[self.si][0] <= t + 1e-12:
            due.update(self.schedule[self.si][1])
            self.si += 1
        while self.ci < len(self.changes) and self.changes[self.ci][0] <= t + 1e-12:
            cur = plant.current
            plant.set_disturbance(type(cur)(mean=self.changes[self.ci][1], sigma=cur.sigma,
                                            time_constant=cur.time_constant), plant.noise)
            self.ci += 1
        return due


def run_python(prt, runtimes, schedule, n, on_sample=None, progress=None, changes=(),
               driver=None):
    """
    Step ``prt`` (a ``PlantRuntime``) with ``runtimes`` (loop -> ``LoopRuntime``) for at most ``n``
    samples; ``schedule`` and ``changes`` as :class:`Timetable` takes them, or a ``driver`` with
    its protocol instead (then ``schedule`` and ``changes`` are empty), which may end the run.

    ``on_sample(stamp_ns, truth, measured, actuators, changed, commands)`` is called at every
    sample (recording). A run whose state diverges (non-finite, or deeper than 1000 m) stops early
    with ``stable=False``.
    """
    if driver is None:
        driver = Timetable(schedule, changes)
    elif schedule or changes:
        raise ValueError('run_python: a driver replaces the schedule and the changes')
    T = np.empty(n)
    P, E, V = np.empty((n, 3)), np.empty((n, 3)), np.empty((n, 6))
    S, C, A = np.full((n, 3), np.nan), np.empty((n, 3)), np.empty((n, 3))
    kinds = [k for k in LOOPS if k in runtimes]
    stable = True
    t0 = time.perf_counter()
    k = 0
    for k in range(n):
        stamp = prt.stamp_ns
        t = stamp * 1e-9
        truth = prt.plant.truth
        meas = prt.plant.measure() if prt.plant.noise is not None else truth
        changed = driver.step(t, meas, prt.plant)
        for kind, v in changed.items():
            runtimes[kind].set_setpoint(v)
        act = prt.plant.actuators
        for kind in kinds:
            runtimes[kind].set_applied(getattr(act, LOOP_JOINT[kind]))   # actuators/state
        cmds = {kind: runtimes[kind].on_state(stamp, meas, t) for kind in kinds}
        T[k] = t
        P[k], E[k], V[k] = truth.position, truth.euler, truth.nu
        for j, kind in enumerate(LOOPS):
            rt = runtimes.get(kind)
            if rt is not None and rt.setpoint is not None:
                S[k, j] = rt.setpoint
            C[k, j] = cmds.get(kind, 0.0)
            A[k, j] = getattr(act, LOOP_JOINT[kind])
        if on_sample is not None:
            on_sample(stamp, truth, meas, act, changed, cmds)
        if not (np.all(np.isfinite(truth.position)) and abs(truth.position[2]) < 1000.0):
            stable = False
            break
        prt.command({LOOP_JOINT[kind]: u for kind, u in cmds.items()}, t)
        if driver.done:
            break
        if k + 1 < n:
            try:
                prt.advance(t)
            except FloatingPointError:
                stable = False
                break
        if progress is not None and k % 1000 == 0:
            progress(k / n)
    m = k + 1
    return Trace(T[:m], P[:m], E[:m], V[:m], S[:m], C[:m], A[:m], stable,
                 time.perf_counter() - t0)


def run_loops(loops, initial, duration, setpoints, period=0.01, dt=0.005, params=None,
              held=None, seed=0):
    """
    Loop studies and tests: the readable ``loops`` (loop -> built loop object) on a noise-free
    plant from the ``VehicleState`` ``initial``, with ``setpoints`` (loop -> value) from t = 0,
    through :func:`run_python`; returns the :class:`Trace`.

    Joints of ``held`` (joint -> value) are commanded once and held (no command timeout), e.g. a
    fixed shaft speed when the study has no speed loop; other joints without a loop stay at 0.
    """
    from auv_model.plant import Plant
    from auv_model.plant_runtime import PlantRuntime

    from .runtime import LoopRuntime
    plant = Plant(params=params, dt=dt, seed=seed, initial=initial)
    prt = PlantRuntime(plant, round(period * 1e9), 0.0)
    if held:
        prt.command(held, 0.0)
    runtimes = {kind: LoopRuntime(kind, loop, nominal_dt=period) for kind, loop in loops.items()}
    return run_python(prt, runtimes, [(0.0, dict(setpoints))], int(round(duration / period)) + 1)


def run_outage(loops, initial, actuators, setpoints, lost, last_command, outage, after,
               period=0.01, dt=0.005, cmd_timeout=0.5, params=None):
    """
    Fault study: the controller of loop ``lost`` dies at t = 0 and a fresh one takes over
    ``outage`` s later -- what ``auv bringup`` does when a controller is killed and respawned.

    The run starts from a logged moment: the noise-free plant at the ``VehicleState``
    ``initial`` with its applied ``actuators`` ``(stern_plane, rudder, propeller)``
    (:meth:`auv_model.plant.Plant.reset`). The plant holds the dead controller's
    ``last_command`` until it is older than ``cmd_timeout`` and then puts the joint at neutral
    (:class:`auv_model.plant_runtime.PlantRuntime`, as the plant node); the other ``loops`` run
    on with ``setpoints`` (loop -> value). At ``outage`` the lost loop's controller restarts as
    a respawned node does: reset from the state it measures and the value applied at that step,
    with its setpoint, and the run goes on for ``after`` s. Returns one :class:`Trace` of both
    phases (the lost loop's columns are NaN / 0 during the outage).
    """
    from auv_model.plant import Plant
    from auv_model.plant_runtime import PlantRuntime

    from .runtime import LoopRuntime
    plant = Plant(params=params, dt=dt)
    plant.reset(initial, actuators=actuators)
    prt = PlantRuntime(plant, round(period * 1e9), cmd_timeout)
    prt.command({LOOP_JOINT[lost]: last_command}, 0.0)
    runtimes = {kind: LoopRuntime(kind, loop, nominal_dt=period)
                for kind, loop in loops.items() if kind != lost}
    others = {kind: v for kind, v in setpoints.items() if kind != lost}
    down = run_python(prt, runtimes, [(0.0, others)], max(1, int(round(outage / period))))
    prt.advance(down.t[-1])
    t_back = prt.stamp_ns * 1e-9
    runtimes[lost] = LoopRuntime(lost, loops[lost], nominal_dt=period)
    back = run_python(prt, runtimes, [(t_back, {lost: setpoints[lost]})],
                      int(round(after / period)) + 1)
    return Trace(*(np.concatenate([getattr(down, f), getattr(back, f)])
                   for f in ('t', 'position', 'euler', 'nu', 'setpoint', 'command', 'actuator')),
                 down.stable and back.stable, down.wall_s + back.wall_s)


def schedule_arrays(schedule):
    """``(times, loop indices, values)`` of a schedule for :func:`run_compiled`."""
    ts, ls, vs = [], [], []
    for t, vals in schedule:
        for kind, v in vals.items():
            ts.append(t)
            ls.append(LOOPS.index(kind))
            vs.append(v)
    return np.array(ts, float), np.array(ls, float), np.array(vs, float)


def run_compiled(x0, params, LP, current, errors, dt, period, n, schedule, t0=None):
    """
    The compiled backend of :func:`run_python`.

    ``x0`` (13,) initial state vector, ``params`` the simulated vehicle (``Remus100Params``),
    ``LP`` (3, NPL) loops packed by :func:`auv_adrc_controller.fast.compile_loop` in ``LOOPS``
    order,
    ``current`` (steps or 1, 3) NED current of each plant step (one row: constant), ``errors``
    (n or 0, 12) measurement errors of each sample, ``dt`` plant step and ``period`` control
    period [s], ``schedule`` as :func:`run_python`. ``t0`` (``perf_counter``) starts the wall
    clock earlier (e.g. before the random draw).
    """
    from auv_model.fast import pack_params
    from auv_msgs_py.frames import JOINT_PROPELLER, JOINT_STERN_PLANE, quaternion_to_euler

    from .fast import run_closed_loop
    t0 = time.perf_counter() if t0 is None else t0
    period_ns = round(period * 1e9)
    dt_ns = round(dt * 1e9)
    if period_ns % dt_ns:
        raise ValueError('period must be a multiple of dt')
    oX, oC, oA, oS = np.empty((n, 13)), np.empty((n, 3)), np.empty((n, 3)), np.empty((n, 3))
    sp_t, sp_l, sp_v = schedule_arrays(schedule)
    m, stable = run_closed_loop(np.asarray(x0, float), pack_params(params), current, float(dt),
                                period_ns // dt_ns, float(period), period_ns, n, sp_t, sp_l, sp_v,
                                LP, float(params.joint_limit(JOINT_STERN_PLANE)),
                                float(params.joint_limit(JOINT_PROPELLER)), errors, oX, oC, oA, oS)
    wall = time.perf_counter() - t0
    X = oX[:m]
    q = X[:, 3:7] / np.linalg.norm(X[:, 3:7], axis=1)[:, None]
    phi, theta, psi = quaternion_to_euler(q)
    # run_closed_loop's actuator columns are (stern plane, rudder, propeller): to LOOPS order
    col = {'stern_plane': 0, 'rudder': 1, 'propeller': 2}
    act = oA[:m][:, [col[LOOP_JOINT[k]] for k in LOOPS]]
    return Trace(np.arange(m) * period_ns * 1e-9, X[:, 0:3].copy(),
                 np.stack([phi, theta, psi], axis=1), X[:, 7:13].copy(), oS[:m].copy(),
                 oC[:m].copy(), act, bool(stable), wall)
