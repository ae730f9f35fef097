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
Scenarios of ``auv sim``: the YAML file (top-level key ``scenario``) as a validated
:class:`Scenario`, and the plant, noise and current models it asks for.

Every key is validated and an error names it (:data:`SCENARIO_KEYS`; the shipped scenarios are
in ``auv_bringup_scripts/config/scenarios/``). A mission file runs as a scenario too
(:func:`mission_scenario`). :func:`environment` maps a scenario's noise and current to the
models through the plant node's own parameters (:func:`_plant_values`), so a scenario and a
bringup with the same ``plant.*`` values meet the same models.
"""
from dataclasses import dataclass, field
import math

from auv_msgs_py import loops as loops_registry
from auv_msgs_py import yaml_numbers

import numpy as np

__all__ = ['Scenario', 'ScenarioError', 'load_scenario', 'scenario_from_dict', 'mission_scenario',
           'MISSION_DURATION_S', 'SCENARIO_KEYS', 'initial_state', 'environment']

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
