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

Every key of a scenario is a row of the tables here (:data:`SECTIONS`: kind, default, unit, range,
meaning; ``docs/scenario_file.md`` is generated from them with ``python -m
auv_bringup_scripts.sim.scenario``, and a test keeps it equal). Every problem of a file is
reported at once, each with its line and key (``file:line: scenario.key: message``). The rows of
``initial``, ``current`` and ``noise`` take their ranges from the plant node's own parameters
(:data:`auv_model.parameters.PLANT_PARAMETERS`), so a scenario cannot ask for what a bringup
refuses; the shipped scenarios are in ``auv_bringup_scripts/config/scenarios/``. A mission file
runs as a scenario too (:func:`mission_scenario`). :func:`environment` maps a scenario's noise and
current to the models through the plant node's own parameters (:func:`_plant_values`), so a
scenario and a bringup with the same ``plant.*`` values meet the same models.
"""
from dataclasses import dataclass, field, replace
import math

from auv_bringup_scripts import file_keys
from auv_bringup_scripts.file_keys import Key, names, parameter_key
from auv_bringup_scripts.yaml_lines import Checker, FileProblems, LineMap, load_yaml_with_lines
from auv_model.parameters import PLANT_PARAMETERS
from auv_msgs_py import loops as loops_registry
from auv_msgs_py import yaml_numbers
from auv_msgs_py.validate import SETPOINT_LIMITS, SETPOINT_UNITS

import numpy as np

__all__ = ['Scenario', 'ScenarioError', 'load_scenario', 'scenario_from_dict', 'mission_scenario',
           'MISSION_DURATION_S', 'SECTIONS', 'initial_state', 'environment', 'reference']

LOOPS = loops_registry.LOOPS
JOINT = loops_registry.LOOP_JOINT
REGISTRY = loops_registry.REGISTRY

#: Longest scenario [s] (a file's ``duration``, ``auv sim --duration``).
MAX_DURATION_S = 1e6
#: Default longest run of a mission scenario [s] (it ends when the mission does).
MISSION_DURATION_S = 3600.0

_PLANT = {row[0]: row for row in PLANT_PARAMETERS}


def _plant_key(name, parameter, **change):
    """A scenario row that is plant parameter ``parameter`` (its range, unit and meaning)."""
    row = parameter_key(_PLANT[parameter], name=name, **change)
    return replace(row, description=f'{row.description} (plant.{parameter})')


#: The range of ``mismatch`` given as one scale of every coefficient.
_SCALE = (0.1, 10.0)

# ------------------------------------------------------------------------------------ tables

#: ``scenario``: the file's one top-level key.
TOP = (
    Key('name', 'string', 'scenario', 'label used in reports'),
    Key('duration', 'number', 60.0, 'simulated time; with a mission the longest it may take '
        f'(default {MISSION_DURATION_S:g} s)', 's', 0.01, MAX_DURATION_S),
    Key('dt', 'number', 0.005, 'plant integration step (plant.dt)', 's', *_PLANT['dt'][3:5]),
    Key('period', 'number', 0.01, 'control and publish period: a whole multiple of dt, at least '
        'dt', 's', None, 1.0),
    Key('initial', 'section', None, 'the initial state (table "scenario.initial")'),
    Key('current', 'section', None, 'the water current (table "scenario.current")'),
    Key('noise', 'section', None, 'sensor noise, one standard deviation per sensor (table '
        '"scenario.noise"); absent: perfect sensors'),
    Key('seed', 'integer', 0, 'random seed of the current and the noise (plant.seed)',
        low=0, high=_PLANT['seed'][4]),
    Key('mismatch', 'mapping', None, 'the simulated vehicle against the nominal one the '
        'controllers are designed on: one scale of every hydrodynamic coefficient (a number '
        f'{_SCALE[0]:g} .. {_SCALE[1]:g}; 1.3 = +30 %), or a random draw (table '
        '"scenario.mismatch")'),
    Key('controllers', 'section', None, "per loop (speed, depth, heading): the loop node's ROS "
        'parameters, as `auv param describe` lists them'),
    Key('setpoints', 'list', None, 'entries of table "scenario.setpoints[i]", times not '
        'decreasing'),
    Key('mission', 'list', None, 'instead of setpoints: a mission in the mission file format (a '
        "list of steps, or {name, steps}), run by the mission player's own logic on the "
        'measured state; the run ends when the mission does; python backend only'),
    Key('cmd_timeout', 'number', 0.5, "the plant's command timeout (plant.cmd_timeout)", 's',
        0.0, 60.0),
    Key('state_timeout', 'number', 0.5, "the controllers' state timeout", 's', 0.01, 60.0),
)

#: ``scenario.initial``: where the vehicle starts (at rest unless ``speed``).
INITIAL = (
    _plant_key('north', 'initial_north'),
    _plant_key('east', 'initial_east'),
    _plant_key('depth', 'initial_depth'),
    Key('heading_deg', 'number', 0.0, 'initial yaw psi, NED (plant.initial_heading in degrees)',
        'deg', -360.0, 360.0),
    _plant_key('speed', 'initial_speed'),
)

#: ``scenario.current``: the mean current and its Gauss-Markov part.
CURRENT = (
    _plant_key('north', 'current_north'),
    _plant_key('east', 'current_east'),
    _plant_key('down', 'current_down'),
    _plant_key('gm_sigma', 'current_gm_sigma'),
    _plant_key('gm_tau', 'current_gm_tau'),
)

#: ``scenario.noise``: a sensor not named is exact.
NOISE = tuple(_plant_key(name, f'noise_{name}_std', default=0.0)
              for name in ('position', 'depth', 'attitude', 'rate', 'velocity'))

#: ``scenario.mismatch`` as a mapping: every coefficient scaled by a random factor.
MISMATCH = (
    Key('spread', 'number', 0.3, 'each hydrodynamic coefficient is scaled by a factor drawn '
        'uniformly from [1 - spread, 1 + spread]', '', 0.0, 0.99),
    Key('seed', 'integer', 0, 'seed of the draw', low=0, high=2**31),
)

_SP = {kind: SETPOINT_LIMITS[kind] for kind in ('depth', 'speed', 'heading')}

#: ``scenario.setpoints[i]``: setpoints and current changes due from ``t`` on.
SETPOINT = (
    Key('t', 'number', 0.0, 'time the entry is due from', 's', 0.0, MAX_DURATION_S),
    Key('depth', 'number', None, 'depth setpoint', 'm', *_SP['depth']),
    Key('speed', 'number', None, 'surge speed setpoint', 'm/s', *_SP['speed']),
    Key('heading_deg', 'number', None, 'heading setpoint (NED)', 'deg',
        *(math.degrees(x) for x in _SP['heading'])),
    Key('heading', 'number', None, 'heading setpoint in radians (or heading_deg)', 'rad',
        *_SP['heading']),
    Key('current', 'section', None, 'the mean current from t on (table '
        '"scenario.setpoints[i].current"), as a mission\'s plant: step'),
)

#: ``scenario.setpoints[i].current``: the parts not named keep their value.
SETPOINT_CURRENT = tuple(Key(k.name, k.kind, None, k.description, k.unit, k.low, k.high)
                         for k in CURRENT[:3])

#: Every table, by the section it describes (the reference's order).
SECTIONS = {'scenario': TOP, 'scenario.initial': INITIAL, 'scenario.current': CURRENT,
            'scenario.noise': NOISE, 'scenario.mismatch': MISMATCH,
            'scenario.setpoints[i]': SETPOINT, 'scenario.setpoints[i].current': SETPOINT_CURRENT}


class ScenarioError(FileProblems):
    """
    A scenario file or value is invalid: ``(line, key, message)`` triples, as every project
    file reports them; ``ScenarioError(message)`` for a problem that is not a file's.
    """

    def __init__(self, source, errors=None):
        if errors is None:
            ValueError.__init__(self, source)
            self.source, self.errors = '', []
        else:
            super().__init__(source, errors)


@dataclass(frozen=True)
class Scenario:
    """A validated scenario (see :data:`SECTIONS`)."""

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


def _number(ck, m, row, prefix, low=None, default=None):
    """
    Row ``row`` of mapping ``m``: a finite number in the row's range (``low`` replaces its
    lower bound), ``default`` when absent; a problem goes to ``ck`` and gives None.
    """
    if row.name not in m:
        return default
    v, where = m[row.name], (ck.line_of(m, row.name), prefix + row.name)
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        ck.fail(*where, f'expected a number, got {v!r}')
        return None
    if row.kind == 'integer' and not isinstance(v, int):
        ck.fail(*where, f'expected an integer, got {v!r}')
        return None
    x = float(v)
    if not math.isfinite(x):
        ck.fail(*where, f'{x} is not finite')
        return None
    lo = row.low if low is None else low
    lo, hi = (-math.inf if lo is None else lo), (math.inf if row.high is None else row.high)
    if not lo <= x <= hi:
        ck.fail(*where, f'{x:g} is outside the allowed range [{lo:g}, {hi:g}]')
        return None
    return int(v) if row.kind == 'integer' else x


def _section(ck, d, key, prefix, table):
    """The section ``key`` of ``d`` read by its table: ``{name: value}`` of the keys given."""
    m = ck.mapping(d, key, prefix, LineMap())
    if not m:
        return {}
    ck.unknown_keys(m, names(table), f'{prefix}{key}.')
    return {row.name: x for row in table
            for x in [_number(ck, m, row, f'{prefix}{key}.')] if x is not None}


def scenario_from_dict(d, source='<scenario>', prefix='scenario.'):
    """
    Validate a scenario mapping (the value of the top-level ``scenario`` key; a parsed file's
    mappings carry their lines). Every problem is collected and raised as one
    :class:`ScenarioError` naming ``source`` and each key as ``prefix + key``.
    """
    ck = Checker(source, error=ScenarioError)
    if d is None:
        d = LineMap()
    if not isinstance(d, dict):
        ck.fail(getattr(d, 'line', 0), prefix.rstrip('.'),
                f'expected a mapping, got {type(d).__name__}')
        ck.raise_if_any()
    ck.unknown_keys(d, names(TOP), prefix)
    row = {k.name: k for k in TOP}
    kw = {}
    if 'name' in d:
        kw['name'] = str(d['name'])
    kw['duration'] = _number(ck, d, row['duration'], prefix, default=(
        MISSION_DURATION_S if 'mission' in d else row['duration'].default))
    kw['dt'] = _number(ck, d, row['dt'], prefix, default=row['dt'].default)
    if kw['dt'] is not None:
        kw['period'] = _number(ck, d, row['period'], prefix, low=kw['dt'],
                               default=row['period'].default)
        ratio = (kw['period'] or kw['dt']) / kw['dt']
        if abs(ratio - round(ratio)) > 1e-9:
            ck.fail(ck.line_of(d, 'period'), f'{prefix}period',
                    f'{kw["period"]} is not a multiple of dt {kw["dt"]}')
    kw['initial'] = _section(ck, d, 'initial', prefix, INITIAL)
    kw['current'] = _section(ck, d, 'current', prefix, CURRENT)
    kw['noise'] = _section(ck, d, 'noise', prefix, NOISE)
    kw['seed'] = _number(ck, d, row['seed'], prefix, default=row['seed'].default)
    kw['mismatch'] = _mismatch(ck, d, prefix)
    ctl = ck.mapping(d, 'controllers', prefix, LineMap()) or {}
    ck.unknown_keys(ctl, LOOPS, f'{prefix}controllers.')
    kw['controllers'] = {}
    for kind, v in ctl.items():
        m = ck.mapping(ctl, kind, f'{prefix}controllers.', LineMap()) if kind in LOOPS else None
        if m is not None:
            ck.unknown_keys(m, _loop_keys(kind), f'{prefix}controllers.{kind}.')
            kw['controllers'][kind] = dict(m)
    kw['setpoints'], kw['current_changes'] = _setpoints(ck, d, prefix, kw['current'])
    if 'mission' in d:
        if kw['setpoints'] or kw['current_changes']:
            ck.fail(ck.line_of(d, 'mission'), prefix.rstrip('.'),
                    'give setpoints or a mission, not both')
        from auv_bringup_scripts.mission import mission_from_data, MissionError
        try:
            kw['mission'] = mission_from_data(d['mission'], source)
        except MissionError as err:
            for line, key, msg in err.errors:
                ck.fail(line, f'{prefix}mission' + (f'.{key}' if key else ''), msg)
    for name in ('cmd_timeout', 'state_timeout'):
        kw[name] = _number(ck, d, row[name], prefix, default=row[name].default)
    ck.raise_if_any()
    return Scenario(**kw)


def _mismatch(ck, d, prefix):
    """``mismatch``: None, one scale, or ``{spread, seed}`` of a random draw."""
    mm = d.get('mismatch')
    if mm is None:
        return None
    if not isinstance(mm, dict):
        return _number(ck, d, Key('mismatch', 'number', None, '', '', *_SCALE), prefix)
    ck.unknown_keys(mm, names(MISMATCH), f'{prefix}mismatch.')
    spread, seed = (_number(ck, mm, row, f'{prefix}mismatch.', default=row.default)
                    for row in MISMATCH)
    return {'spread': spread, 'seed': seed}


def _setpoints(ck, d, prefix, current):
    """``setpoints``: the schedule ``((t, {loop: SI value}), ...)`` and the current changes."""
    sps = d.get('setpoints', [])
    if sps is None:
        sps = []
    if not isinstance(sps, list):
        ck.fail(ck.line_of(d, 'setpoints'), f'{prefix}setpoints',
                f'expected a list, got {type(sps).__name__}')
        return (), ()
    row = {k.name: k for k in SETPOINT}
    schedule, changes = [], []
    mean = [current.get(k, 0.0) for k in ('north', 'east', 'down')]
    lines = getattr(sps, 'item_lines', None) or [ck.line_of(d, 'setpoints')] * len(sps)
    for i, sp in enumerate(sps):
        where = f'{prefix}setpoints[{i}]'
        if not isinstance(sp, dict):
            ck.fail(lines[i], where, f'expected a mapping, got {type(sp).__name__}')
            continue
        ck.unknown_keys(sp, row, f'{where}.')
        t = _number(ck, sp, row['t'], f'{where}.', default=0.0)
        vals = {}
        for key, v in sp.items():
            if key == 't' or key not in row:
                continue
            if key == 'current':
                cur = _section(ck, sp, 'current', f'{where}.', SETPOINT_CURRENT)
                if not v and (v is None or isinstance(v, dict)):   # (not a mapping: refused)
                    ck.fail(ck.line_of(sp, 'current'), f'{where}.current',
                            'name at least one of north, east, down')
                for j, axis in enumerate(('north', 'east', 'down')):
                    mean[j] = cur.get(axis, mean[j])
                if cur:
                    changes.append((t, tuple(mean)))
                continue
            kind = 'heading' if key.startswith('heading') else key
            x = _number(ck, sp, Key(key, 'number', None, ''), f'{where}.')
            if x is None:
                continue
            x = math.radians(x) if key == 'heading_deg' else x
            low, high = SETPOINT_LIMITS[kind]
            if not low <= x <= high:
                ck.fail(ck.line_of(sp, key), f'{where}.{key}',
                        f'{v} is outside the allowed setpoint range '
                        + _setpoint_range(key, low, high))
                continue
            vals[kind] = x
        if vals and t is not None:
            schedule.append((t, vals))
    if any(b[0] < a[0] for a, b in zip(schedule, schedule[1:])) or \
            any(b[0] < a[0] for a, b in zip(changes, changes[1:])):
        ck.fail(ck.line_of(d, 'setpoints'), f'{prefix}setpoints', 'times must not decrease')
    return tuple(schedule), tuple(changes)


def _setpoint_range(key, low, high):
    """The allowed range of setpoint ``key`` in the unit the scenario uses for it."""
    if key == 'heading_deg':
        return f'[{math.degrees(low):g}, {math.degrees(high):g}] deg'
    if key == 'heading':
        return (f'[{low:.4g}, {high:.4g}] rad (heading is in radians; write heading_deg for '
                'degrees)')
    return f'[{low:g}, {high:g}] {SETPOINT_UNITS[key]}'


def _loop_keys(kind):
    from auv_adrc_controller.runtime import loop_parameters
    return [s[0] for s in loop_parameters(kind)]


def load_scenario(path):
    """Read and validate a scenario YAML file (a mission file runs as its scenario)."""
    try:
        text = yaml_numbers.read_text(path, 'scenario file')
    except yaml_numbers.FileReadError as err:
        raise ScenarioError(path, [(0, '', err.reason)]) from None
    doc = load_yaml_with_lines(text, path, error=ScenarioError)
    if isinstance(doc, dict) and 'mission' in doc and 'scenario' not in doc:
        return mission_scenario(path)
    ck = Checker(path, error=ScenarioError)
    if not isinstance(doc, dict) or 'scenario' not in doc:
        ck.fail(getattr(doc, 'line', 0), '', 'expected a top-level "scenario:" mapping (or '
                '"mission:", a mission file)')
    else:
        ck.unknown_keys(doc, {'scenario'}, '')
    ck.raise_if_any()
    return scenario_from_dict(doc['scenario'], source=path)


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
        raise ScenarioError(err.source, err.errors) from None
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


def reference():
    """The tables as Markdown: the text of ``docs/scenario_file.md``."""
    return file_keys.reference(
        'Scenario file reference (`auv sim`)',
        'Generated from `auv_bringup_scripts/sim/scenario.py` (`python -m '
        'auv_bringup_scripts.sim.scenario > docs/scenario_file.md`): every key, its kind, '
        'default, range and unit. `auv sim FILE` checks a file against these tables and names '
        'the line of each problem. The shipped scenarios are in '
        '`auv_bringup_scripts/config/scenarios/`; a mission file (`mission:`) runs as a '
        "scenario too. Keys named `plant.X` are the plant node's parameter X, with its range.",
        SECTIONS.items())


if __name__ == '__main__':
    print(reference(), end='')
