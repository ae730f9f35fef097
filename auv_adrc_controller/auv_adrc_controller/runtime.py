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
A controller node's shell logic, without ROS: setpoint, dt from stamps, failsafe, bumpless
resume.

The three controller nodes and the headless simulator ``auv sim`` both drive a loop through
:class:`LoopRuntime`, so a lockstep ROS run reproduces ``auv sim`` exactly:

* the loop runs once per received state; its ``dt`` is the difference of consecutive state stamps
  (integer ns, converted once), never a wall-clock reading. A state whose stamp does not advance
  (``dt <= 0``: duplicate or reordered) is skipped and the previous command is repeated;
* before the first setpoint arrives the loop *holds* the current value (depth, heading) or
  commands zero speed, so a controller never acts on an invented target;
* if no state arrives for ``state_timeout`` seconds the runtime enters **failsafe**: the command is
  neutral (fins 0 rad, shaft 0 rad/s; the buoyant vehicle surfaces) until fresh state returns,
  when the loop is reset to the measured state (TD and ESO start at the measurement) and to the
  actuator value actually applied (``actuators/state``; neutral until known), so control resumes
  without a jump -- after a failsafe, a respawn or a parameter change alike;
* a gap longer than ``state_timeout`` that no watchdog reported first (with sim time the watchdog
  cannot run before the ``/clock`` that reveals the gap) is found by :meth:`LoopRuntime.on_state`
  and recorded in :attr:`LoopRuntime.gap` / ``gaps`` for the node to log and report; the loop
  resumes from the applied value as after failsafe;
* receipt times are judged only on a running clock: a node on sim time reads 0 until its first
  ``/clock``, and its odometry subscription may match before its clock subscription does. A state
  received then (``now`` None) is not timed; the age of the last state counts from the first
  reading of the started clock (:meth:`LoopRuntime.check_timeout`), so the clock's start (a jump
  from 0 to the simulation's time) is not taken for a gap and no failsafe is entered at start-up;
* every reset takes the applied value *of the state it resets at*: the plant publishes
  ``actuators/state`` with the stamp of the odometry of the same step, just after it, and a node
  draining two backlogs after a stall may hold an older or a newer one. Once stamped applied values
  are seen (:meth:`LoopRuntime.set_applied` with ``stamp_ns``), a reset whose value has not arrived
  yet is *held*: :meth:`LoopRuntime.on_state` returns None for it and for the states after it,
  until a value stamped within the held steps arrives (:meth:`LoopRuntime._ready`): the value of
  a held step's own, or of a step whose state was lost (states arrive in stamp order, so one older
  than the newest held state will not come). A value stamped after every held state waits for its
  state: after a long stall the two backlogs can be half a second apart, and a shaft spinning
  down moves 40 rad/s in that time (seen in CI: a reset at 4.860 s from the value of 5.350 s, 74.2
  where the plant applied 121.1). Then the loop resets at the first held step whose own value is
  known -- the older held steps, whose values the backlog no longer holds, are dropped; lacking
  every held step's own value, at the held step nearest in time to a value stamped after the
  first held step, with that value (:meth:`LoopRuntime._release`) -- and answers the held steps
  from there in order, the first with ``nominal_dt`` (:meth:`LoopRuntime.take_answers`). At most
  :attr:`LoopRuntime.MAX_HELD` states are held (three backlogs' depth: rclpy's EventsExecutor
  drains one subscription's whole backlog, and what arrives meanwhile, before the next one's);
  then the reset pairs the same way, or lacking any value that new takes the newest value not
  after its step. A gap found while a reset is held drops the held steps (they are stale) and
  holds afresh from the state after it.
"""
import collections
import functools
import math
import os
import sys

from auv_msgs_py import loops as loops_registry
from auv_msgs_py.frames import FRAME_PARAMETERS
from auv_msgs_py.param_table import AUTO, auto_or_number, flatten, range_problem
from auv_msgs_py.validate import SETPOINT_LIMITS as _SETPOINT_LIMITS

__all__ = ['LoopRuntime', 'StateGap', 'NEUTRAL', 'LOOP_JOINT', 'loop_parameters',
           'COMMON_PARAMETERS', 'MODEL_ONLY', 'build_loop', 'in_effect', 'format_value', 'SOURCES',
           'family_of', 'tuned_overrides', 'load_tuned', 'tuned_conditions', 'default_tuned_path',
           'DEFAULT_U0']

#: Neutral actuator command of every loop: fins centred, propeller stopped.
NEUTRAL = 0.0


class StateGap(collections.namedtuple('StateGap', 'age from_stamp_ns to_stamp_ns')):
    """
    A gap between two states found by :meth:`LoopRuntime.on_state`: ``age`` [s, node clock]
    since the previous state was received, and the stamps [ns] of the states on either side
    (``from_stamp_ns`` None after failsafe).
    """

    def describe(self):
        text = f'no odom for {self.age:.3f} s'
        if self.from_stamp_ns is not None:
            text += (f' (odom stamps {self.from_stamp_ns * 1e-9:.3f} -> '
                     f'{self.to_stamp_ns * 1e-9:.3f} s)')
        return text


def _hold_value(kind, state):
    if kind == 'depth':
        return float(state.position[2])
    if kind == 'heading':
        return float(state.euler[2])
    return 0.0


class LoopRuntime:
    """
    Run one loop (:func:`auv_adrc_controller.loops.make_loop`) on a stream of stamped states.

    Parameters
    ----------
    kind : {'speed', 'depth', 'heading'}
    loop : object
        Has ``update(setpoint, state, dt) -> float``, ``reset(state)`` and ``debug``.
    state_timeout : float
        Age of the last state [s] after which the command goes neutral.
    nominal_dt : float
        ``dt`` [s] used for the very first state, which has no predecessor.

    """

    def __init__(self, kind, loop, state_timeout=0.5, nominal_dt=0.01):
        if kind not in ('speed', 'depth', 'heading'):
            raise ValueError(f'kind must be speed, depth or heading, got {kind!r}')
        for name, v in (('state_timeout', state_timeout), ('nominal_dt', nominal_dt)):
            if not (math.isfinite(v) and v > 0):
                raise ValueError(f'{name} must be a positive finite number of seconds, got {v}')
        self.kind = kind
        self.loop = loop
        self.state_timeout = float(state_timeout)
        self.nominal_dt = float(nominal_dt)
        self.setpoint = None
        self.last_stamp_ns = None
        self.last_receipt = None
        self.untimed = False  # a state was received before the clock started (see on_state)
        self.command = NEUTRAL
        self.failsafe = False
        self.needs_reset = True
        self.applied = NEUTRAL  # until actuators/state says otherwise
        self.gap = None  # the StateGap the last on_state resumed from, if any
        self.gaps = 0    # how many such gaps so far
        self.applied_at = collections.OrderedDict()  # stamp [ns] -> applied value, newest last
        self.pending = []   # (stamp_ns, state, dt) held from a reset waiting for its applied value
        self.answers = []   # (stamp_ns, command) of held steps, answered, not yet taken
        #: ``(stamp_ns, applied value)`` of the latest reset: the state at which this loop took
        #: (back) control and the actuator value it took over from.
        self.last_reset = None
        #: Set by the node while a stamped ``actuators/state`` publisher is on the graph, so even
        #: the first reset (a respawned controller) waits for the value of its step.
        self.expect_applied = False

    #: Stamped applied values kept for matching resets (a 10-deep backlog of each topic fits).
    APPLIED_HISTORY = 64
    #: States held at most while a reset waits for its applied value (three times the STATE QoS
    #: depth: a drained odom backlog and what arrives while the node drains it).
    MAX_HELD = 30

    def set_applied(self, value, stamp_ns=None):
        """
        The actuator value actually applied (``actuators/state``), used to reset the loop
        bumplessly -- e.g. a respawned controller takes over from the fin where it is.

        With the ``stamp_ns`` of the plant step it belongs to, resets are matched to it (see the
        module notes); a value that releases held steps leaves their commands in
        :meth:`take_answers`.
        """
        self.applied = float(value)
        if stamp_ns is None:
            return
        self.applied_at[int(stamp_ns)] = self.applied
        while len(self.applied_at) > self.APPLIED_HISTORY:
            self.applied_at.popitem(last=False)
        if self.pending and self._ready():
            self._release()

    def take_answers(self):
        """
        ``[(stamp_ns, command)]`` of the held steps answered since the last call, in order:
        the node publishes them as it would have on their states.
        """
        out, self.answers = self.answers, []
        return out

    def applied_for(self, stamp_ns):
        """
        The applied value of the plant step stamped ``stamp_ns`` or, lacking it, of the newest
        earlier step; the latest value of any kind when no stamped one is that old.
        """
        if stamp_ns in self.applied_at:
            return self.applied_at[stamp_ns]
        earlier = [v for s, v in self.applied_at.items() if s <= stamp_ns]
        return earlier[-1] if earlier else self.applied

    def _ready(self):
        """
        Whether the held reset can be released: a value is known stamped from the first to the
        newest held state -- a held step's own, or one of a step whose state was lost (a state
        older than the newest held one does not come: :meth:`on_state` drops it). A value
        stamped after every held state waits for its own state instead.
        """
        first, newest = self.pending[0][0], self.pending[-1][0]
        return any(first <= s <= newest for s in self.applied_at)

    def _release(self):
        """
        Reset at the first held step whose own applied value is known, with it, then answer the
        held steps from there in order.

        Lacking every held step's own value (the actuators/state backlog kept only newer ones,
        or the states of the stamped values were lost), the reset pairs a held step with a value
        stamped at or after the first held step, the pair nearest in time (the earlier held step
        on a tie): never a value from before the gap, which the plant may have long left (a
        timed-out shaft spins down). With no value that new either (MAX_HELD reached), the first
        held step with the newest earlier value.
        """
        held, self.pending = self.pending, []
        k = next((i for i, (s, _, _) in enumerate(held) if s in self.applied_at), None)
        if k is not None:
            value = self.applied_at[held[k][0]]
        else:
            later = [s for s in self.applied_at if s >= held[0][0]]
            if later:
                _, k, nearest = min((abs(s - a), i, a) for i, (s, _, _) in enumerate(held)
                                    for a in later)
                value = self.applied_at[nearest]
            else:
                k, value = 0, self.applied_for(held[0][0])
        stamp_ns, state, _ = held[k]
        self._reset(state, value, stamp_ns)
        self.needs_reset = False
        # the step at the reset state is the loop's first, with nominal_dt as after any reset
        # (its stored dt, from the held step before it, belongs to a step that was not run)
        self.answers.append((stamp_ns, self._update(state, self.nominal_dt)))
        self.answers.extend((s, self._update(st, dt)) for s, st, dt in held[k + 1:])

    def _reset(self, state, applied=None, stamp_ns=None):
        command = self.applied if applied is None else applied
        self.loop.reset(state, command=command)
        if stamp_ns is not None:
            self.last_reset = (stamp_ns, command)

    def set_setpoint(self, value):
        """Use a new (already validated, SI) setpoint from the next state on."""
        self.setpoint = float(value)

    def replace_loop(self, loop, state=None):
        """Swap in a re-configured loop (new gains or variant) and reset it bumplessly."""
        self.loop = loop
        self.needs_reset = True
        if state is not None:
            self._reset(state)
            self.needs_reset = False

    def on_state(self, stamp_ns, state, now=None):
        """
        Run the loop on a state stamped ``stamp_ns`` and received at ``now`` [s].

        ``now`` None: the receipt time is unknown (the node's clock has not started); the state is
        used, its receipt is timed from the first :meth:`check_timeout` on a started clock.
        Returns the actuator command (rad or rad/s). After a gap the watchdog had not reported
        (see :attr:`gap`) the loop is reset exactly as after failsafe.
        """
        self.gap = None
        if now is None:
            self.untimed = True
        elif self.untimed:
            self.untimed, self.last_receipt = False, now  # the clock started with this state
        waited = (now - self.last_receipt if now is not None and self.last_receipt is not None
                  else 0.0)
        skipped = ((stamp_ns - self.last_stamp_ns) * 1e-9 if self.last_stamp_ns is not None
                   else 0.0)
        if not self.failsafe and max(waited, skipped) > self.state_timeout:
            # A gap the watchdog has not reported yet: nothing received for longer than
            # state_timeout (the process was paused, or the executor ran this state before the
            # watchdog timer), or the states in between were lost (a frozen process finds only
            # the newest in its queue, its clock catching up gradually). The internal state is
            # stale, so resume as after failsafe instead of integrating one huge dt -- from the
            # actuator value applied at this state's step (see applied_for), not from neutral:
            # the plant may have held the last command.
            self.gap = StateGap(max(waited, skipped), self.last_stamp_ns, stamp_ns)
            self.gaps += 1
            self.failsafe = True
            self.command = NEUTRAL
            self.pending = []  # steps held from before the gap are stale: hold afresh
        self.last_receipt = now
        if self.failsafe:
            # Fresh state after a gap (or a restarted plant whose clock began again at 0):
            # forget the old stamp so dt is nominal, and reset below.
            self.last_stamp_ns = None
        if self.last_stamp_ns is not None and stamp_ns <= self.last_stamp_ns:
            return self.command
        dt = (self.nominal_dt if self.last_stamp_ns is None
              else (stamp_ns - self.last_stamp_ns) * 1e-9)
        self.last_stamp_ns = stamp_ns
        if self.pending:
            self.pending.append((stamp_ns, state, dt))
            if self._ready() or len(self.pending) > self.MAX_HELD:
                self._release()  # (MAX_HELD: the value of the reset step is not coming)
            return None  # held, or answered with the held steps (take_answers)
        if self.needs_reset or self.failsafe:
            self.failsafe = False
            if (self.applied_at or self.expect_applied) and stamp_ns not in self.applied_at:
                # stamped applied values exist but not yet this step's: hold until it comes
                self.needs_reset = True
                self.pending = [(stamp_ns, state, dt)]
                return None
            self._reset(state, self.applied_for(stamp_ns), stamp_ns)
            self.needs_reset = False
        return self._update(state, dt)

    def _update(self, state, dt):
        target = self.setpoint if self.setpoint is not None else _hold_value(self.kind, state)
        if self.setpoint is None and self.kind != 'speed':
            self.setpoint = target  # hold the value seen first, not a drifting one
        self.command = float(self.loop.update(target, state, dt))
        return self.command

    def check_timeout(self, now):
        """
        Enter failsafe if the last state is older than ``state_timeout`` at ``now`` [s].

        Returns True while in failsafe. Before any state has arrived the loop is also in failsafe
        (there is nothing to control). A state received before the clock started (``on_state``
        with ``now`` None) counts as received at the first ``now`` seen here.
        """
        if self.untimed:
            self.untimed, self.last_receipt = False, now
        if self.last_receipt is None or now - self.last_receipt > self.state_timeout:
            if not self.failsafe:
                self.failsafe = True
                self.command = NEUTRAL
                self.pending = []  # held steps that long ago are no steps to answer
                if self.last_receipt is not None:
                    # The last actuators/state seen is stale now: this loop commands neutral and
                    # the plant neutralises commands older than cmd_timeout, so resume from
                    # neutral unless a fresh actuators/state says otherwise before the next state.
                    # (Not at start-up: a respawned node takes over from the fin where it is.)
                    self.applied = NEUTRAL
                    self.applied_at.clear()  # stale too; a restarted plant reuses sim stamps
            return True
        return False


# -- loop configuration shared by the controller nodes and ``auv sim`` --------------------------

#: The actuator joint each loop commands (the contract's registry, :mod:`auv_msgs_py.loops`).
LOOP_JOINT = loops_registry.LOOP_JOINT

#: Variant parameters: name -> (default, description).
_VARIANTS = {
    'controller': ('adrc', 'controller family: adrc | pid'),
    'td': ('improved', 'ADRC reference tracking differentiator: linear | fhan | improved'),
    'eso': ('linear', 'ADRC extended state observer: linear | nonlinear | rate_aided (also uses '
            'the gyro rate q / r in the pitch and heading loops)'),
    'law': ('linear', 'ADRC state-error feedback: linear | nlsef'),
}
#: The operating surge speed at which the loops are designed unless ``u0`` says otherwise
#: [m/s]; the committed tuning ran there (``conditions.u0`` of ``tuned_gains.yaml``).
DEFAULT_U0 = 1.5
#: Design keys that describe the model rather than a tunable; not exposed as parameters.
MODEL_ONLY = ('a', 'u_trim')
#: Bandwidths (controller, observer, TD, PID pole): above zero, and at most 100 rad/s -- a third
#: of the 100 Hz loop's Nyquist rate; the tuned values stay below 21 rad/s.
_BANDWIDTH = ('rad/s', 1e-3, 100.0)
#: Fin angles: stern plane and rudder, at most a right angle (the REMUS 100 fins stop at 13.6 deg).
_FIN_ANGLE = ('rad', 1e-3, math.pi / 2)
_FIN_RATE = ('rad/s', 1e-3, 100.0)

#: Unit and inclusive range ``(unit, low, high)`` of every design parameter a number may set
#: (:func:`loop_parameters`), per loop. The ranges are sanity bounds, not tuning advice: a value
#: outside one is a typo or a sign error, refused before the loop runs (by the node, by
#: ``auv bringup --dry-run`` and by ``auv sim``). A ``b0`` range keeps the sign of the input gain
#: of the REMUS 100 geometry (propeller pushing forward, stern planes and rudder aft of the
#: centre of gravity; the values :func:`auv_adrc_controller.loops.default_design` derives): a
#: flipped sign turns the ESO's disturbance compensation into positive feedback. ``td_r`` bounds
#: the TD reference's acceleration, in the reference's unit per s^2.
DESIGN_RANGES = {
    'speed': {
        'b0': ('(m/s^2)/(rad/s)', 1e-6, 1.0), 'omega_c': _BANDWIDTH, 'omega_o': _BANDWIDTH,
        'td_r': ('m/s^3', 1e-6, 1e3), 'td_omega': _BANDWIDTH, 'td_h0': ('s', 1e-3, 100.0),
        'u_min': ('rad/s', -1e3, 1e3), 'u_max': ('rad/s', 1e-3, 1e3),
        'rate_limit': ('rad/s^2', 1e-3, 1e5), 'pid_omega': _BANDWIDTH},
    'depth': {
        'b0_pitch': ('(rad/s^2)/rad', -100.0, -1e-6), 'b0_depth': ('(m/s)/rad', -10.0, -1e-3),
        'b0_depth3': ('(m/s^3)/rad', 1e-6, 1e3), 'omega_c': _BANDWIDTH, 'omega_o': _BANDWIDTH,
        'omega_c_pitch': _BANDWIDTH, 'omega_o_pitch': _BANDWIDTH, 'td_r': ('m/s^2', 1e-6, 1e3),
        'td_omega': _BANDWIDTH, 'td_h0': ('s', 1e-3, 100.0),
        'theta_max': ('rad', 1e-3, math.radians(80.0)), 'surface_depth': ('m', 0.0, 10.0),
        'u_max': _FIN_ANGLE,
        'rate_limit': _FIN_RATE, 'pid.kpz': ('rad/m', 0.0, 100.0),
        'pid.tz': ('s', 1e-3, 1e4), 'pid.kp_theta': ('rad/rad', 0.0, 1e3),
        'pid.kd_theta': ('s', 0.0, 1e3), 'pid.ki_theta': ('1/s', 0.0, 1e3),
        'pid.w_dz': _BANDWIDTH},
    'heading': {
        'b0': ('(rad/s^2)/rad', -100.0, -1e-6), 'omega_c': _BANDWIDTH, 'omega_o': _BANDWIDTH,
        'td_r': ('rad/s^2', 1e-6, 1e3), 'td_omega': _BANDWIDTH, 'td_h0': ('s', 1e-3, 100.0),
        'u_max': _FIN_ANGLE, 'rate_limit': _FIN_RATE, 'pid_m': ('s^2', 1e-6, 1e4),
        'pid_d': ('s', -1e4, 1e4), 'pid_omega': _BANDWIDTH},
}


def design_range(kind, key):
    """``(unit, low, high)`` of the design parameter ``key`` of loop ``kind``."""
    return DESIGN_RANGES[kind][key]


#: ROS parameters every controller node declares besides :func:`loop_parameters` (same table
#: layout); here, not in the node module, so the command line can check ``--set`` without rclpy.
COMMON_PARAMETERS = [
    ('state_timeout', 0.5, 'age of the last odom after which the loop commands neutral and '
     'reports ERROR [s]', 0.01, 60.0, False),
    ('nominal_dt', 0.01, 'dt used for the first state, which has no predecessor [s]', 1e-4, 1.0,
     False),
    ('max_depth', _SETPOINT_LIMITS['depth'][1], 'deepest accepted depth setpoint [m]', 0.0,
     _SETPOINT_LIMITS['depth'][1], False),
    ('max_speed', 0.0, "fastest accepted speed setpoint [m/s]; 0 = the vehicle's top speed, the "
     'steady speed at the shaft-speed limit (1.57 m/s for the default REMUS 100)', 0.0,
     _SETPOINT_LIMITS['speed'][1], False),
    *FRAME_PARAMETERS,  # the frames odom must carry (odom from another navigation source)
]


def _auto_description(kind, key, derived):
    """The descriptor text of design parameter ``key`` (``derived``: its value at u0 = 1.5)."""
    unit, low, high = design_range(kind, key)
    none = '; derived: none (no limit)' if derived is None else ''
    return (f"{key} [{unit}]: {AUTO} = the family's tuned value (config/tuned_gains.yaml, "
            'at u0 = 1.5 m/s) where there is one, else derived from the decoupled model at '
            f'u0{none}; or a number in [{low:g}, {high:g}], used as given; in effect: '
            f'/diagnostics in_effect.{key}')


def loop_parameters(kind, u0=DEFAULT_U0):
    """
    ROS parameter specs ``(name, default, description, low, high, read_only)`` of a loop.

    Every numeric key of :func:`auv_adrc_controller.loops.default_design` becomes an
    *auto-or-number* parameter (:mod:`auv_msgs_py.param_table`: default ``auto``, declared with
    rclpy's dynamic typing, so ``-p omega_c:=auto``, ``-p omega_c:=0.3``, a parameter file and
    ``auv param set/load`` take either): ``auto`` resolves as :func:`build_loop` says, a number
    is used as given (0 included). Nested keys are flattened with dots (``pid.kpz``), which a ROS
    YAML parameter file writes as nested mappings.
    """
    from auv_adrc_controller.loops import default_design
    specs = [(name, default, desc, None, None, False)
             for name, (default, desc) in _VARIANTS.items()]
    specs.append(('u0', float(u0), 'operating surge speed at which b0 and the default bandwidths '
                  'are derived [m/s]', 0.3, 2.5, False))
    specs.append(('vehicle_params_file', '', 'Remus100Params YAML for the nominal model the '
                  'design uses (empty: published REMUS 100 values)', None, None, True))
    for key, value in flatten(default_design(kind, u0)).items():
        if key in MODEL_ONLY:
            continue
        if isinstance(value, str):
            specs.append((key, value, f'{key} (design choice)', None, None, False))
        elif value is None or isinstance(value, (int, float)):
            _, low, high = design_range(kind, key)
            specs.append((key, AUTO, _auto_description(kind, key, value), low, high, False))
    return specs


def default_tuned_path():
    """``config/tuned_gains.yaml`` of this package (source tree, else the installed share dir)."""
    here = os.path.dirname(os.path.abspath(__file__))
    src = os.path.join(os.path.dirname(here), 'config', 'tuned_gains.yaml')
    if os.path.exists(src):
        return src
    return os.path.join(sys.prefix, 'share', 'auv_adrc_controller', 'config', 'tuned_gains.yaml')


#: The key of ``tuned_gains.yaml`` that records the tuning's conditions, not a family.
CONDITIONS = 'conditions'


@functools.lru_cache(maxsize=8)
def _tuned_file(path):
    import yaml
    if not os.path.exists(path):
        return {}
    with open(path) as f:
        doc = yaml.safe_load(f)
    if not isinstance(doc, dict):
        raise ValueError(f'{path}: expected a mapping family -> loop -> parameters')
    return doc


def load_tuned(path=None):
    """The tuned-gains file as ``{family: {loop: {flat name: value}}}`` (``{}`` if absent)."""
    doc = _tuned_file(default_tuned_path() if path is None else path)
    return {k: v for k, v in doc.items() if k != CONDITIONS}


def tuned_conditions(path=None):
    """
    The conditions the tuned gains were found in (``conditions:`` of the file: ``u0`` [m/s],
    backend, model, noise, current, budget, cost weights); ``{}`` for a file without them.
    """
    doc = _tuned_file(default_tuned_path() if path is None else path)
    return dict(doc.get(CONDITIONS) or {})


#: Controller families of the tuning (``auv_bringup_scripts.sim.tuning``): the variants that select
#: each one. ``adrc_rate``: the improved TD with the rate-aided ESO, which uses the gyro rate in
#: the pitch and heading loops (the speed loop, first order, keeps the linear ESO).
FAMILIES = {
    'adrc_improved': {'controller': 'adrc', 'td': 'improved', 'eso': 'linear', 'law': 'linear'},
    'adrc_fhan': {'controller': 'adrc', 'td': 'fhan', 'eso': 'linear', 'law': 'linear'},
    'ladrc': {'controller': 'adrc', 'td': 'linear', 'eso': 'linear', 'law': 'linear'},
    'adrc_rate': {'controller': 'adrc', 'td': 'improved', 'eso': 'rate_aided', 'law': 'linear'},
    'pid': {'controller': 'pid'},
}


def family_of(variants):
    """The tuned family a set of variant choices belongs to, or None (e.g. nonlinear ESO)."""
    for name, sel in FAMILIES.items():
        if all(variants.get(k, _VARIANTS[k][0]) == v for k, v in sel.items()):
            return name
    return None


def tuned_overrides(family, kind, path=None):
    """
    Flat loop parameters of ``family`` for loop ``kind`` from the tuned-gains file.

    Includes the variant keys, so ``build_loop(kind, tuned_overrides(family, kind))`` builds the
    tuned loop of that family. ``{}`` when the family or loop was not tuned.
    """
    if family not in FAMILIES:
        raise ValueError(f'unknown family {family!r}; families: {", ".join(FAMILIES)}')
    entry = load_tuned(path).get(family, {}).get(kind, {})
    return {k: (float(v) if isinstance(v, (int, float)) and not isinstance(v, bool) else v)
            for k, v in entry.items()}


#: Where a design value in effect came from (:func:`in_effect`): an explicit number, the tuned
#: default of the loop's family, or the model-derived value at u0.
SOURCES = ('set', 'tuned', 'derived')


def build_loop(kind, values, tuned=True):
    """
    Build a loop from flat parameter ``values`` (as declared by :func:`loop_parameters`).

    A design value missing or ``auto`` takes, in order, the committed tuned default of the loop's
    family (``config/tuned_gains.yaml``, when ``tuned`` and the family was tuned at this ``u0``,
    i.e. 1.5 m/s) or the value derived from the decoupled model at ``u0``; a number (int or
    float) is used as given, 0 included. The loop's ``sources`` maps every such parameter to
    where its value came from (:data:`SOURCES`; :func:`in_effect`). Raises ``ValueError`` with a
    reason naming the parameter for anything invalid: a design value that is neither ``auto`` nor
    a finite number (:func:`auv_msgs_py.param_table.auto_or_number`), a non-finite ``u0``, an
    unknown variant, gains the blocks refuse.
    """
    from auv_adrc_controller.loops import default_design, make_loop
    from auv_model.params import Remus100Params
    vals = dict(values)
    variants = {k: vals.pop(k, d) for k, (d, _) in _VARIANTS.items()}
    u0 = vals.pop('u0', DEFAULT_U0)
    if isinstance(u0, float) and not math.isfinite(u0):
        raise ValueError(f'u0: {u0} is not finite')
    u0 = float(u0)
    if not 0.3 <= u0 <= 2.5:
        raise ValueError(f'u0: {u0} is outside the allowed range [0.3, 2.5] m/s')
    path = vals.pop('vehicle_params_file', '')
    params = Remus100Params.from_yaml(path) if path else None
    design = default_design(kind, u0, params)
    flat = flatten(design)
    chosen, sources = {}, {}
    for key, v in vals.items():
        if key not in flat:
            raise ValueError(f'{key}: not a parameter of the {kind} loop')
        if isinstance(flat[key], str):  # a design choice (structure)
            chosen[key] = v
            continue
        unit, low, high = design_range(kind, key)
        v, problem = auto_or_number(v, unit)
        if problem is None and v != AUTO:
            problem = range_problem(v, low, high, unit)
        if problem:
            raise ValueError(f'{key}: {problem}')
        if v != AUTO:
            chosen[key] = v
            if key not in MODEL_ONLY:
                sources[key] = 'set'
    family = family_of(variants)
    if tuned and family is not None and u0 == tuned_conditions().get('u0', DEFAULT_U0):
        for key, v in tuned_overrides(family, kind).items():
            if key not in _VARIANTS and key not in chosen:
                chosen[key], sources[key] = v, 'tuned'
    for key, v in flat.items():
        if key not in MODEL_ONLY and not isinstance(v, str):
            sources.setdefault(key, 'derived')
    overrides = {}
    for key, v in chosen.items():
        top, _, sub = key.partition('.')
        if sub:
            overrides.setdefault(top, dict(design[top]))[sub] = v
        else:
            overrides[key] = v
    try:
        loop = make_loop(kind, u0=u0, params=params, **variants, **overrides)
    except (TypeError, KeyError) as err:
        raise ValueError(f'{kind} loop: {err}') from None
    loop.sources = {k: sources[k] for k in flat if k in sources}  # in the design's order
    loop.warm()   # compiled step functions ready before the first state
    return loop


def in_effect(loop):
    """
    ``{name: (value, source)}`` of a loop built by :func:`build_loop`: every auto-or-number
    design parameter, the value the loop uses (None: no limit) and where it came from
    (:data:`SOURCES`). Empty for a loop built otherwise.
    """
    flat = flatten(getattr(loop, 'design', {}))
    return {k: (flat[k], src) for k, src in getattr(loop, 'sources', {}).items()}


def format_value(value):
    """A design value as the log and ``/diagnostics`` show it: 6 significant digits, or none."""
    return 'none' if value is None else f'{value:.6g}'
