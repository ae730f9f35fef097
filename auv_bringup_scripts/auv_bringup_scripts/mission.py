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
Missions as data: parse and validate a mission YAML, and step through it (pure; no rclpy).

A mission is a list of steps, run in order by the mission player
(:mod:`auv_bringup_scripts.nodes.mission_player`)::

    mission:
      name: demo
      steps:
        - set: {speed: 1.5, depth: 10.0}      # publish setpoints now (SI; heading_deg in degrees)
        - wait: [depth]                        # until |depth - setpoint| <= tol
          tol: {depth: 0.5}                    #   optional, default DEFAULT_TOL
          timeout: 120                         #   s, optional (default 300); on timeout the
          on_timeout: abort                    #   mission fails (abort) or goes on (continue)
        - hold: 10.0                           # keep the setpoints for 10 s
        - set: {heading_deg: 90}
          at: 60.0                             # not before t = 60 s after the mission start
        - plant: {current_east: 0.3}           # change the simulated disturbance now (or at:)

Quantities are ``depth`` [m], ``speed`` [m/s] and ``heading_deg`` [deg] (published in rad on
``setpoint/heading``); every value is checked with :func:`auv_msgs_py.validate.validate_setpoint`.
Validation errors name the key and the line of the file.

A ``plant`` step sets run-time parameters of the simulated plant (``<ns>/plant``): the current
(``current_north``/``east``/``down`` [m/s], ``current_gm_sigma`` [m/s], ``current_gm_tau`` [s]) and
the sensor noise (``noise`` true/false, ``noise_*_std``), the names and ranges of
:data:`auv_model.parameters.DISTURBANCE_PARAMETERS`, checked here with the plant's own check
(:func:`auv_model.parameters.disturbance_change`). The player sets them through the plant's
parameter service and fails the mission with the node's reason if it refuses.

:class:`MissionRunner` is the step logic: ``update(t, measured)`` takes the mission time and the
measured values and returns the setpoints to publish now; the node only feeds it odom and a clock.
The same runner drives a mission headless (``auv sim MISSION``, :class:`auv_bringup_scripts.sim.
MissionDriver`), where a ``plant`` step changes the simulated plant with the same check.
"""
from dataclasses import dataclass, field
import math

from auv_bringup_scripts import file_keys
from auv_bringup_scripts.argtypes import did_you_mean
from auv_bringup_scripts.file_keys import Key, key as row_of, names, parameter_key
from auv_bringup_scripts.launch.processes import SystemFileError
from auv_bringup_scripts.yaml_lines import Checker, load_yaml_with_lines
from auv_msgs_py.validate import SETPOINT_LIMITS, validate_setpoint, ValidationError
from auv_msgs_py.yaml_numbers import FileReadError, read_text

__all__ = ['MissionError', 'Step', 'Mission', 'load_mission', 'parse_mission', 'mission_from_data',
           'MissionRunner',
           'DEFAULT_TOL', 'measured_value', 'setpoint_error', 'show_value', 'show_plant',
           'QUANTITIES', 'ACTIONS', 'TOP', 'STEP', 'QUANTITY', 'reference']

#: The step kinds; a step has exactly one of them.
ACTIONS = ('set', 'wait', 'hold', 'plant')
#: Mission-file quantity -> (setpoint kind, factor to SI).
QUANTITIES = {'depth': ('depth', 1.0), 'speed': ('speed', 1.0),
              'heading_deg': ('heading', math.pi / 180.0)}
#: Default tolerances of "reached" (SI): 0.5 m, 0.1 m/s, 5 deg.
DEFAULT_TOL = {'depth': 0.5, 'speed': 0.1, 'heading': math.radians(5.0)}
DEFAULT_WAIT_TIMEOUT = 300.0

# ------------------------------------------------------------------------------------ tables

#: ``mission``: a mapping with these keys, or just the list of steps.
TOP = (
    Key('name', 'string', 'mission', 'label of the mission in the log'),
    Key('steps', 'list', None, 'the steps, run in order (table "steps[i]")'),
)

#: ``steps[i]``: exactly one action key (set, wait, hold, plant) and the options of that action.
STEP = (
    Key('set', 'mapping', None, 'publish setpoints now: quantity -> value (table "quantities")'),
    Key('wait', 'list', None, 'until each named quantity is within its tolerance of its '
        'setpoint (an earlier step must set it): a quantity or a list of them'),
    Key('hold', 'number', None, 'keep the setpoints this long', 's', 0.0),
    Key('plant', 'mapping', None, 'change the simulated disturbance now: plant parameter -> '
        'value (table "plant"), set through the plant node\'s parameter service'),
    Key('at', 'number', None, 'set, plant: not before this time after the mission start', 's',
        0.0),
    Key('tol', 'mapping', None, 'wait: quantity -> tolerance (> 0, in the unit of the '
        'quantity; defaults in table "quantities")'),
    Key('timeout', 'number', DEFAULT_WAIT_TIMEOUT, 'wait: the longest wait', 's', 0.0),
    Key('on_timeout', 'string', 'abort', 'wait: what a timeout does: fail the mission, or go on',
        choices=('abort', 'continue')),
)
#: The option keys each action takes beside its own.
OPTIONS = {'set': ('at',), 'wait': ('tol', 'timeout', 'on_timeout'), 'hold': (),
           'plant': ('at',)}


def _quantity(name, unit):
    kind, factor = QUANTITIES[name]
    low, high = (x / factor for x in SETPOINT_LIMITS[kind])
    tol = DEFAULT_TOL[kind] / factor
    return Key(name, 'number', None, f'{kind} setpoint (published in SI on setpoint/{kind}); '
               f'wait tolerance {tol:g} {unit} unless tol says', unit, low, high)


#: The quantities of ``set``, ``wait`` and ``tol``, in the unit the mission file uses.
QUANTITY = (_quantity('depth', 'm'), _quantity('speed', 'm/s'), _quantity('heading_deg', 'deg'))


def _plant_rows():
    """The plant parameters a ``plant`` step may set, as the plant node declares them."""
    from auv_model.parameters import DISTURBANCE_PARAMETERS, PLANT_PARAMETERS
    rows = {row[0]: row for row in PLANT_PARAMETERS}
    return tuple(parameter_key(rows[name]) for name in DISTURBANCE_PARAMETERS)


def reference():
    """The tables as Markdown: the text of ``docs/mission_file.md``."""
    return file_keys.reference(
        'Mission file reference (`auv bringup --mission`, `auv sim`)',
        'Generated from `auv_bringup_scripts/mission.py` (`python -m '
        'auv_bringup_scripts.mission > docs/mission_file.md`): every key, its kind, default, '
        'range and unit. `auv bringup --mission FILE --dry-run` and `auv sim FILE` check a '
        'file against these tables and name the line of each problem. The shipped missions '
        'are in `auv_bringup_scripts/config/missions/`.',
        (('mission', TOP), ('steps[i]', STEP), ('quantities', QUANTITY),
         ('plant', _plant_rows())))


class MissionError(SystemFileError):
    """A mission file is invalid (``file:line: key: message`` for every problem)."""


def measured_value(kind, state):
    """
    The measured ``kind`` of an ``OdometryState`` (convert.parse_odometry): depth = z [m],
    speed = surge u [m/s], heading = yaw ψ [rad].
    """
    if kind == 'depth':
        return float(state.position[2])
    if kind == 'speed':
        return float(state.nu[0])
    if kind == 'heading':
        return float(state.euler[2])
    raise ValueError(f'unknown setpoint kind {kind!r}')


def setpoint_error(kind, target, value):
    """``target - value``; heading errors are wrapped to [-π, π)."""
    err = target - value
    if kind == 'heading':
        err = math.remainder(err, 2.0 * math.pi)
    return err


@dataclass(frozen=True)
class Step:
    """One mission step. ``action``: set | wait | hold | plant."""

    action: str
    line: int
    setpoints: dict = field(default_factory=dict)   #: set: kind -> SI value
    at: float = None                                #: set, plant: mission time [s] to apply at
    plant: dict = field(default_factory=dict)       #: plant: parameter name -> value (SI)
    kinds: tuple = ()                               #: wait: quantities to reach
    tol: dict = field(default_factory=dict)         #: wait: kind -> SI tolerance
    timeout: float = DEFAULT_WAIT_TIMEOUT           #: wait [s]
    on_timeout: str = 'abort'                       #: wait: abort | continue
    duration: float = 0.0                           #: hold [s]

    def describe(self):
        if self.action == 'set':
            parts = ', '.join(f'{k} {show_value(k, v)}' for k, v in self.setpoints.items())
            return f'set {parts}' + (f' at t={self.at:g} s' if self.at is not None else '')
        if self.action == 'plant':
            return f'plant {show_plant(self.plant)}' + (
                f' at t={self.at:g} s' if self.at is not None else '')
        if self.action == 'wait':
            tol = ', '.join(f'{k} +-{show_value(k, self.tol[k])}' for k in self.kinds)
            return f'wait until {tol} (timeout {self.timeout:g} s)'
        return f'hold {self.duration:g} s'


def show_value(kind, si):
    """A mission value as shown in the log: ``10 m``, ``1.5 m/s``, ``90 deg``."""
    if kind == 'heading':
        return f'{math.degrees(si):g} deg'
    return f'{si:g} {"m" if kind == "depth" else "m/s"}'


def show_plant(values):
    """Plant parameters as shown in the log: ``current_east 0.3, noise true``."""
    return ', '.join(f'{k} {str(v).lower() if isinstance(v, bool) else f"{v:g}"}'
                     for k, v in values.items())


@dataclass(frozen=True)
class Mission:
    name: str
    steps: tuple
    source: str = ''


def load_mission(path):
    """Read, parse and validate a mission file; raises :class:`MissionError`."""
    try:
        text = read_text(path, 'mission file')
    except FileReadError as e:
        raise MissionError(path, [(0, '', e.reason)]) from None
    return parse_mission(text, path)


def parse_mission(text, source='<mission>'):
    """Parse and validate mission YAML text into a :class:`Mission`."""
    return mission_from_data(load_yaml_with_lines(text, source, error=MissionError), source)


def mission_from_data(data, source='<mission>'):
    """
    Validate parsed mission YAML (a file's document, or a scenario's ``mission`` value) into a
    :class:`Mission`; errors name the key, and the line when ``data`` carries lines.
    """
    ck = Checker(source, error=MissionError)
    if isinstance(data, dict) and 'mission' in data:
        ck.unknown_keys(data, {'mission'}, '')
        data = data['mission']
        prefix = 'mission.'
    else:
        prefix = ''
    if isinstance(data, list):
        name, steps_raw, line = 'mission', data, getattr(data, 'line', 1)
    elif isinstance(data, dict):
        ck.unknown_keys(data, names(TOP), prefix)
        name = row_of(TOP, 'name').read(ck, data, prefix)
        steps_raw = data.get('steps')
        line = ck.line_of(data, 'steps')
        if steps_raw is None:
            ck.fail(getattr(data, 'line', 1), prefix + 'steps',
                    'missing: a mission lists its steps')
            ck.raise_if_any()
    else:
        raise MissionError(source, [(getattr(data, 'line', 1), '',
                                     'a mission is a list of steps (or mission: {steps: [...]})')])
    if not isinstance(steps_raw, list) or not steps_raw:
        ck.fail(line, prefix + 'steps', 'must be a non-empty list of steps')
        ck.raise_if_any()
    steps = []
    item_lines = getattr(steps_raw, 'item_lines', None) or [line] * len(steps_raw)
    for i, raw in enumerate(steps_raw):
        step = _step(ck, raw, f'{prefix}steps[{i}]', item_lines[i])
        if step is not None:
            steps.append(step)
    # a wait needs a setpoint of that quantity set before it
    known = set()
    for i, step in enumerate(steps):
        if step.action == 'set':
            known.update(step.setpoints)
        elif step.action == 'wait':
            for k in step.kinds:
                if k not in known:
                    ck.fail(step.line, f'{prefix}steps[{i}].wait',
                            f'waits for {_cli_name(k)} but no earlier step sets it')
    ck.raise_if_any()
    return Mission(name=name, steps=tuple(steps), source=source)


def _cli_name(kind):
    return 'heading_deg' if kind == 'heading' else kind


def _step(ck, raw, key, line):
    if not isinstance(raw, dict):
        ck.fail(line, key, f'a step is a mapping with set, wait, hold or plant, got {raw!r}')
        return None
    line = getattr(raw, 'line', line)
    actions = [a for a in ACTIONS if a in raw]
    if len(actions) != 1:
        known = names(STEP)
        unknown = [k for k in raw if k not in known]
        ck.fail(line, key, 'a step has exactly one of set, wait, hold, plant'
                + (f' (found {", ".join(actions)})' if actions else '')
                + ''.join(f'; unknown key {k!r}{did_you_mean(k, known)}' for k in unknown))
        return None
    action = actions[0]
    ck.unknown_keys(raw, {action, *OPTIONS[action]}, key + '.')
    if action == 'plant':
        return _plant_step(ck, raw, key, line)
    if action == 'hold':
        d = row_of(STEP, 'hold').read(ck, raw, key + '.')
        return None if d is None else Step('hold', line, duration=d)
    if action == 'set':
        values = raw['set']
        vline = ck.line_of(raw, 'set')
        if not isinstance(values, dict) or not values:
            ck.fail(vline, key + '.set',
                    'must map quantities (depth, speed, heading_deg) to values')
            return None
        sp = {}
        for q, v in values.items():
            qline = ck.line_of(values, q, vline)
            if q not in QUANTITIES:
                hint = ' (headings are given in degrees: heading_deg)' if q == 'heading' else ''
                ck.fail(qline, f'{key}.set.{q}', f'unknown quantity; use one of '
                        f'{", ".join(QUANTITIES)}{hint}')
                continue
            kind, factor = QUANTITIES[q]
            if isinstance(v, bool) or not isinstance(v, (int, float)):
                ck.fail(qline, f'{key}.set.{q}', f'must be a number, got {v!r}')
                continue
            try:
                if kind == 'heading' and not math.isfinite(v):
                    raise ValidationError(q, v, 'not finite')
                sp[kind] = validate_setpoint(kind, float(v) * factor)
            except ValidationError as e:
                ck.fail(qline, f'{key}.set.{q}', str(e) if kind != 'heading' else
                        f'{v!r} is outside [-360, 360] deg or not finite')
        at = row_of(STEP, 'at').read(ck, raw, key + '.')
        return Step('set', line, setpoints=sp, at=at) if sp else None
    # wait
    what = raw['wait']
    wline = ck.line_of(raw, 'wait')
    if isinstance(what, str):
        what = [what]
    if not isinstance(what, list) or not what or not all(isinstance(q, str) for q in what):
        ck.fail(wline, key + '.wait', f'must be a quantity or a list of quantities, got {what!r}')
        return None
    kinds = []
    for q in what:
        if q not in QUANTITIES:
            ck.fail(wline, key + '.wait',
                    f'unknown quantity {q!r}; use one of {", ".join(QUANTITIES)}')
        else:
            kinds.append(QUANTITIES[q][0])
    tol = {k: DEFAULT_TOL[k] for k in kinds}
    tmap = ck.mapping(raw, 'tol', key + '.', None)
    if tmap:
        for q, v in tmap.items():
            qline = ck.line_of(tmap, q)
            if q not in QUANTITIES or QUANTITIES[q][0] not in kinds:
                ck.fail(qline, f'{key}.tol.{q}',
                        'tolerance of a quantity this step does not wait for')
                continue
            kind, factor = QUANTITIES[q]
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) \
                    or v <= 0:
                ck.fail(qline, f'{key}.tol.{q}', f'must be a number > 0, got {v!r}')
                continue
            tol[kind] = float(v) * factor
    timeout = row_of(STEP, 'timeout').read(ck, raw, key + '.')
    on_timeout = row_of(STEP, 'on_timeout').read(ck, raw, key + '.')
    if not kinds:
        return None
    return Step('wait', line, kinds=tuple(kinds), tol=tol, timeout=timeout, on_timeout=on_timeout)


def _plant_step(ck, raw, key, line):
    """A ``plant:`` step, each value checked as the plant node checks it."""
    from auv_model.parameters import DISTURBANCE_PARAMETERS, disturbance_change, \
        PLANT_PARAMETERS
    defaults = {row[0]: row[1] for row in PLANT_PARAMETERS}
    values = raw['plant']
    vline = ck.line_of(raw, 'plant')
    if not isinstance(values, dict) or not values:
        ck.fail(vline, key + '.plant', 'must map plant parameters (' +
                ', '.join(DISTURBANCE_PARAMETERS) + ') to values')
        return None
    out = {}
    for name, v in values.items():
        nline = ck.line_of(values, name, vline)
        if name not in defaults:
            ck.fail(nline, f'{key}.plant.{name}', 'unknown plant parameter'
                    f'{did_you_mean(name, DISTURBANCE_PARAMETERS)}; a mission can set '
                    + ', '.join(DISTURBANCE_PARAMETERS))
            continue
        try:
            held, _, _ = disturbance_change(defaults, {name: v})
        except ValueError as e:
            ck.fail(nline, f'{key}.plant.{name}', str(e).split(': ', 1)[-1])
            continue
        out[name] = held[name]
    at = row_of(STEP, 'at').read(ck, raw, key + '.')
    return Step('plant', line, plant=out, at=at) if out and len(out) == len(values) else None


class MissionRunner:
    """
    Steps through a :class:`Mission`; pure and clock-agnostic.

    Call :meth:`update` periodically with the mission time ``t`` [s] (0 at the start) and the
    measured values ``{kind: SI value}`` (may miss kinds not yet known). It returns
    ``[(kind, value), ...]`` to publish now; ``set_by[kind]`` names the step that set it
    (``step 1/5``). ``status`` is ``running``, ``done`` or ``failed`` (``reason`` says why);
    :meth:`fail` ends the mission from outside (a setpoint the controller did not confirm);
    ``events`` collects human-readable progress lines, which the node logs. A ``plant`` step
    queues ``(step label, {parameter: value})`` for :meth:`pop_plant_changes` (the player sets
    them on the plant node) and goes on, like a ``set`` step.
    """

    def __init__(self, mission):
        self.mission = mission
        self.index = 0
        self.status = 'running'
        self.reason = ''
        self.setpoints = {}
        self.set_by = {}
        self.events = []
        self.plant_changes = []
        self._step_start = None

    @property
    def step(self):
        return self.mission.steps[self.index] if self.index < len(self.mission.steps) else None

    def _advance(self, t):
        self.index += 1
        self._step_start = None
        if self.index >= len(self.mission.steps):
            self.status = 'done'
            self.events.append(f't={t:.1f} s: mission {self.mission.name!r} complete')

    def update(self, t, measured):
        out = []
        guard = 0
        while self.status == 'running' and guard <= len(self.mission.steps):
            guard += 1
            step = self.step
            n = f'step {self.index + 1}/{len(self.mission.steps)}'
            if self._step_start is None:
                self._step_start = t
                self.events.append(f't={t:.1f} s: {n}: {step.describe()}')
            if step.action == 'set':
                if step.at is not None and t < step.at:
                    return out
                self.setpoints.update(step.setpoints)
                self.set_by.update({k: n for k in step.setpoints})
                out.extend(step.setpoints.items())
                self._advance(t)
                continue
            if step.action == 'plant':
                if step.at is not None and t < step.at:
                    return out
                self.plant_changes.append((n, dict(step.plant)))
                self._advance(t)
                continue
            if step.action == 'hold':
                if t - self._step_start < step.duration:
                    return out
                self._advance(t)
                continue
            # wait
            errors = {}
            for k in step.kinds:
                if k not in measured:
                    errors[k] = None
                else:
                    errors[k] = setpoint_error(k, self.setpoints[k], measured[k])
            if all(e is not None and abs(e) <= step.tol[k] for k, e in errors.items()):
                self.events.append(f't={t:.1f} s: {n}: reached after {t - self._step_start:.1f} s')
                self._advance(t)
                continue
            if t - self._step_start >= step.timeout:
                detail = ', '.join(
                    f'{k} error {"unknown (no odom)" if e is None else show_value(k, abs(e))}'
                    for k, e in errors.items())
                msg = f'{n} timed out after {step.timeout:g} s ({detail})'
                if step.on_timeout == 'continue':
                    self.events.append(f't={t:.1f} s: {msg}; continuing')
                    self._advance(t)
                    continue
                self.fail(t, msg)
            return out
        return out

    def fail(self, t, msg):
        """End the mission as failed at mission time ``t`` because of ``msg``."""
        if self.status == 'failed':
            return
        self.status = 'failed'
        self.reason = msg
        self.events.append(f't={t:.1f} s: mission failed: {msg}')

    def pop_plant_changes(self):
        """The plant parameter changes due since the last call: ``[(step label, {name: v})]``."""
        out, self.plant_changes = self.plant_changes, []
        return out

    def pop_events(self):
        ev, self.events = self.events, []
        return ev


if __name__ == '__main__':
    print(reference(), end='')
