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
Headless scenario runner behind ``auv sim``: the same cores as the ROS nodes, in-process.

:func:`run` builds a scenario's plant and loops and steps them through the closed-loop engine
(:mod:`auv_adrc_controller.engine`): one step does exactly what one lockstep step of the ROS graph
does, in the same order and with the same arithmetic (which is why a noise-free lockstep ROS run
reproduces it), on the ``python`` backend (the readable classes) or the ``compiled`` one
(:mod:`auv_bringup_scripts.fastsim`), equal to 1e-9.

A scenario is a YAML file (top-level key ``scenario``); every key is validated and an error names
it. See ``auv_bringup_scripts/config/scenarios/`` for the shipped ones and :data:`SCENARIO_KEYS`.
With ``record`` the run is written as MCAP with the topics, types and QoS of the ROS recorder, so
``auv bag info`` and ``auv report`` read both alike.
"""
from dataclasses import dataclass, field
import math

from auv_msgs_py import frames, topics, yaml_numbers
from auv_msgs_py import loops as loops_registry
from auv_msgs_py.frames import JOINT_PROPELLER, JOINT_RUDDER, JOINT_STERN_PLANE

import numpy as np

__all__ = ['Scenario', 'SimResult', 'ScenarioError', 'BackendError', 'load_scenario',
           'scenario_from_dict', 'mission_scenario', 'MissionDriver', 'MISSION_DURATION_S',
           'run', 'compare', 'SCENARIO_KEYS', 'BACKENDS']

LOOPS = loops_registry.LOOPS
JOINT = loops_registry.LOOP_JOINT
REGISTRY = loops_registry.REGISTRY

#: Allowed keys and what they mean (units SI unless the name says otherwise).
SCENARIO_KEYS = {
    'name': 'label used in reports',
    'duration': 'simulated time [s]',
    'dt': 'plant integration step [s] (default 0.005)',
    'period': 'control/publish period [s] (default 0.01, a multiple of dt)',
    'initial': 'north, east, depth [m], heading_deg [deg], speed [m/s]',
    'current': 'north, east, down [m/s], gm_sigma [m/s], gm_tau [s]',
    'noise': 'sensor noise std: position, depth [m], attitude [rad], rate [rad/s], velocity [m/s]',
    'seed': 'random seed of current and noise',
    'mismatch': 'hydrodynamic mismatch of the simulated vehicle vs the nominal one the controllers'
                ' are designed on: a scale (1.3 = +30 %) or {spread: 0.3, seed: N} for random',
    'controllers': 'per loop (speed, depth, heading): the same keys as the ROS parameters',
    'setpoints': 'list of {t: s, depth: m, speed: m/s, heading_deg: deg, current: {north, east, '
                 'down} m/s}; current changes the mean current from t on (the parts not named '
                 "keep their value), as a mission's plant: step",
    'mission': 'instead of setpoints: a mission, in the mission file format (a list of steps, or '
               "{name, steps}; auv_bringup_scripts/mission.py), run by the mission player's own "
               'logic on the measured state; the run ends when the mission does (duration: the '
               'longest it may take, default 3600 s); python backend only',
    'cmd_timeout': 'plant command timeout [s] (default 0.5)',
    'state_timeout': 'controller state timeout [s] (default 0.5)',
}


#: Longest scenario [s] (a file's ``duration``, ``auv sim --duration``).
MAX_DURATION_S = 1e6


class ScenarioError(ValueError):
    """A scenario file or value is invalid; the message names the key."""


@dataclass(frozen=True)
class Scenario:
    """A validated scenario (see :data:`SCENARIO_KEYS`)."""

    name: str = 'scenario'
    duration: float = 60.0
    dt: float = 0.005
    period: float = 0.01
    initial: dict = field(default_factory=dict)
    current: dict = field(default_factory=dict)
    noise: dict = field(default_factory=dict)
    seed: int = 0
    mismatch: object = None
    controllers: dict = field(default_factory=dict)
    setpoints: tuple = ()
    #: ((t [s], mean NED current [m/s] from t on), ...), from the setpoint entries' ``current``
    current_changes: tuple = ()
    cmd_timeout: float = 0.5
    state_timeout: float = 0.5
    #: a :class:`auv_bringup_scripts.mission.Mission` that drives the run instead of setpoints
    mission: object = None


#: Default longest run of a mission scenario [s] (it ends when the mission does).
MISSION_DURATION_S = 3600.0


def _num(where, v, low=-math.inf, high=math.inf):
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        raise ScenarioError(f'{where}: expected a number, got {v!r}')
    x = float(v)
    if not math.isfinite(x):
        raise ScenarioError(f'{where}: {x} is not finite')
    if not low <= x <= high:
        raise ScenarioError(f'{where}: {x:g} is outside the allowed range [{low:g}, {high:g}]')
    return x


def _mapping(where, v, allowed):
    if v is None:
        return {}
    if not isinstance(v, dict):
        raise ScenarioError(f'{where}: expected a mapping, got {type(v).__name__}')
    unknown = sorted(set(v) - set(allowed))
    if unknown:
        raise ScenarioError(f'{where}: unknown key(s) {unknown}; allowed: {sorted(allowed)}')
    return v


def scenario_from_dict(d, source='scenario'):
    """Validate a scenario mapping (the value of the top-level ``scenario`` key)."""
    from auv_msgs_py.validate import SETPOINT_LIMITS
    d = _mapping(source, d, SCENARIO_KEYS)
    kw = {}
    if 'name' in d:
        kw['name'] = str(d['name'])
    kw['duration'] = _num(f'{source}.duration', d.get(
        'duration', MISSION_DURATION_S if 'mission' in d else 60.0), 0.01, MAX_DURATION_S)
    kw['dt'] = _num(f'{source}.dt', d.get('dt', 0.005), 1e-4, 0.05)
    kw['period'] = _num(f'{source}.period', d.get('period', 0.01), kw['dt'], 1.0)
    ratio = kw['period'] / kw['dt']
    if abs(ratio - round(ratio)) > 1e-9:
        raise ScenarioError(f'{source}.period: {kw["period"]} is not a multiple of dt {kw["dt"]}')
    ini = _mapping(f'{source}.initial', d.get('initial'),
                   ('north', 'east', 'depth', 'heading_deg', 'speed'))
    kw['initial'] = {k: _num(f'{source}.initial.{k}', v, *(
        (0.0, 1000.0) if k == 'depth' else (0.0, 3.0) if k == 'speed' else (-1e6, 1e6)))
        for k, v in ini.items()}
    cur = _mapping(f'{source}.current', d.get('current'),
                   ('north', 'east', 'down', 'gm_sigma', 'gm_tau'))
    kw['current'] = {k: _num(f'{source}.current.{k}', v, *((0.1, 1e5) if k == 'gm_tau' else
                                                           (0.0, 1.0) if k == 'gm_sigma' else
                                                           (-3.0, 3.0)))
                     for k, v in cur.items()}
    noise = _mapping(f'{source}.noise', d.get('noise'),
                     ('position', 'depth', 'attitude', 'rate', 'velocity'))
    kw['noise'] = {k: _num(f'{source}.noise.{k}', v, 0.0, 100.0) for k, v in noise.items()}
    seed = d.get('seed', 0)
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise ScenarioError(f'{source}.seed: expected a non-negative integer, got {seed!r}')
    kw['seed'] = seed
    mm = d.get('mismatch')
    if mm is not None and not isinstance(mm, dict):
        mm = _num(f'{source}.mismatch', mm, 0.1, 10.0)
    elif isinstance(mm, dict):
        mm = _mapping(f'{source}.mismatch', mm, ('spread', 'seed'))
        mm = {'spread': _num(f'{source}.mismatch.spread', mm.get('spread', 0.3), 0.0, 0.99),
              'seed': int(_num(f'{source}.mismatch.seed', mm.get('seed', 0), 0, 2**31))}
    kw['mismatch'] = mm
    ctl = _mapping(f'{source}.controllers', d.get('controllers'), LOOPS)
    kw['controllers'] = {k: dict(_mapping(f'{source}.controllers.{k}', v, _loop_keys(k)))
                         for k, v in ctl.items()}
    sps = d.get('setpoints', [])
    if not isinstance(sps, list):
        raise ScenarioError(f'{source}.setpoints: expected a list, got {type(sps).__name__}')
    schedule, changes = [], []
    mean = [kw['current'].get(k, 0.0) for k in ('north', 'east', 'down')]
    for i, sp in enumerate(sps):
        where = f'{source}.setpoints[{i}]'
        sp = _mapping(where, sp, ('t', 'depth', 'speed', 'heading_deg', 'heading', 'current'))
        t = _num(f'{where}.t', sp.get('t', 0.0), 0.0, 1e6)
        vals = {}
        for key, v in sp.items():
            if key == 't':
                continue
            if key == 'current':
                cur = _mapping(f'{where}.current', v, ('north', 'east', 'down'))
                if not cur:
                    raise ScenarioError(f'{where}.current: name at least one of north, east, '
                                        'down')
                for j, axis in enumerate(('north', 'east', 'down')):
                    if axis in cur:
                        mean[j] = _num(f'{where}.current.{axis}', cur[axis], -3.0, 3.0)
                changes.append((t, tuple(mean)))
                continue
            kind = 'heading' if key.startswith('heading') else key
            x = math.radians(_num(f'{where}.{key}', v)) if key == 'heading_deg' else \
                _num(f'{where}.{key}', v)
            low, high = SETPOINT_LIMITS[kind]
            if not low <= x <= high:
                raise ScenarioError(f'{where}.{key}: {v} is outside the allowed setpoint range '
                                    + _setpoint_range(key, low, high))
            vals[kind] = x
        if vals:
            schedule.append((t, vals))
    if any(b[0] < a[0] for a, b in zip(schedule, schedule[1:])) or \
            any(b[0] < a[0] for a, b in zip(changes, changes[1:])):
        raise ScenarioError(f'{source}.setpoints: times must not decrease')
    kw['setpoints'] = tuple(schedule)
    kw['current_changes'] = tuple(changes)
    if 'mission' in d:
        if schedule or changes:
            raise ScenarioError(f'{source}: give setpoints or a mission, not both')
        from auv_bringup_scripts.mission import mission_from_data, MissionError
        try:
            kw['mission'] = mission_from_data(d['mission'], f'{source}.mission')
        except MissionError as err:
            raise ScenarioError(str(err)) from None
    kw['cmd_timeout'] = _num(f'{source}.cmd_timeout', d.get('cmd_timeout', 0.5), 0.0, 60.0)
    kw['state_timeout'] = _num(f'{source}.state_timeout', d.get('state_timeout', 0.5), 0.01, 60.0)
    return Scenario(**kw)


def _setpoint_range(key, low, high):
    """The allowed range of setpoint ``key`` in the unit the scenario uses for it."""
    from auv_msgs_py.validate import SETPOINT_UNITS
    if key == 'heading_deg':
        return f'[{math.degrees(low):g}, {math.degrees(high):g}] deg'
    text = f'[{low:g}, {high:g}] {SETPOINT_UNITS["heading" if key == "heading" else key]}'
    if key == 'heading':
        text = (f'[{low:.4g}, {high:.4g}] rad (heading is in radians; write heading_deg for '
                'degrees)')
    return text


def _loop_keys(kind):
    from auv_adrc_controller.runtime import loop_parameters
    return [s[0] for s in loop_parameters(kind)]


def load_scenario(path):
    """Read and validate a scenario YAML file."""
    try:
        doc = yaml_numbers.load_file(path)
    except yaml_numbers.FileReadError as err:
        raise ScenarioError(str(err)) from None
    if isinstance(doc, dict) and 'mission' in doc and 'scenario' not in doc:
        return mission_scenario(path)
    if not isinstance(doc, dict) or 'scenario' not in doc:
        raise ScenarioError(f'{path}: expected a top-level "scenario:" mapping (or "mission:", a '
                            'mission file)')
    extra = sorted(set(doc) - {'scenario'})
    if extra:
        raise ScenarioError(f'{path}: unknown top-level key(s) {extra}')
    return scenario_from_dict(doc['scenario'], source=f'{path}: scenario')


def mission_scenario(path):
    """
    The scenario of a mission file as ``auv bringup --mission`` runs it: the vehicle at rest at
    the surface, still water, perfect sensors, the default controllers, until the mission ends
    (at most :data:`MISSION_DURATION_S`). Errors name the line, as the mission player's do.
    """
    import dataclasses
    from auv_bringup_scripts.mission import load_mission, MissionError
    try:
        mission = load_mission(path)
    except MissionError as err:
        raise ScenarioError(str(err)) from None
    return dataclasses.replace(scenario_from_dict({'name': mission.name,
                                                   'duration': MISSION_DURATION_S}),
                               mission=mission)


def _plant_values(scn):
    """
    The plant's disturbance parameters of a scenario's current and noise.

    Those of :data:`auv_model.parameters.PLANT_PARAMETERS`, the values a mission's ``plant`` step
    changes.
    """
    from auv_model.parameters import PLANT_PARAMETERS
    values = {row[0]: row[1] for row in PLANT_PARAMETERS}
    for key, name in (('north', 'current_north'), ('east', 'current_east'),
                      ('down', 'current_down'), ('gm_sigma', 'current_gm_sigma'),
                      ('gm_tau', 'current_gm_tau')):
        if key in scn.current:
            values[name] = scn.current[key]
    if scn.noise:
        values['noise'] = True
        for key in ('position', 'depth', 'attitude', 'rate', 'velocity'):
            values[f'noise_{key}_std'] = scn.noise.get(key, 0.0)
    return values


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


def _vehicle(scn):
    from auv_model.params import Remus100Params
    p = Remus100Params()
    mm = scn.mismatch
    if mm is None:
        return p
    if isinstance(mm, dict):
        return p.perturbed(np.random.default_rng(mm['seed']), spread=mm['spread'])
    return p.perturbed(float(mm))


def initial_state(scn):
    """The scenario's initial :class:`~auv_model.state.VehicleState`."""
    from auv_model.state import VehicleState
    ini = scn.initial
    return VehicleState.from_euler(
        (ini.get('north', 0.0), ini.get('east', 0.0), ini.get('depth', 0.0)),
        (0.0, 0.0, math.radians(ini.get('heading_deg', 0.0))),
        (ini.get('speed', 0.0), 0, 0, 0, 0, 0))


def environment(scn, mean=None):
    """
    ``(CurrentModel, SensorNoise or None)`` of a scenario; ``mean`` replaces its mean current.

    The plant node's own mapping (:func:`auv_model.parameters.disturbance_models`) of the plant
    parameters the scenario sets (:func:`_plant_values`), so a scenario and a bringup with the
    same ``plant.current_*`` / ``plant.noise_*`` parameters meet the same models.
    """
    from auv_model.parameters import disturbance_models
    values = _plant_values(scn)
    if mean is not None:
        values.update(zip(('current_north', 'current_east', 'current_down'), mean))
    return disturbance_models(values)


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
    'compiled': 'the numba closed loop (auv_bringup_scripts.fastsim, auv_adrc_controller.fast, '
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
    ``'compiled'`` the compiled closed loop (:mod:`auv_bringup_scripts.fastsim`, i.e.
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
        from auv_bringup_scripts import fastsim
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
