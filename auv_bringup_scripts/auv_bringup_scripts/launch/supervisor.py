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
The supervision policy of ``auv bringup`` as a pure state machine: :class:`Supervisor`.

It decides everything about the processes of one bringup -- the start order, when a node is
ready or has failed to become ready, which process is respawned and when, when the run ends,
how a process is stopped and what the user is told -- and does nothing itself: no process, no
signal, no thread, no clock, no ROS. Its inputs are *events* with explicit times (seconds on
any monotonic clock), its outputs *actions* that a shell carries out
(:class:`~auv_bringup_scripts.launch.orchestrate.Orchestrator` runs the real processes; the unit
tests feed events by hand).

Run phases (:attr:`Supervisor.phase`)::

    idle --begin--> starting --last child started--> running
       |               |                                 |
       |               +--stop (signal, required node died, ready timeout,
       |                   start failure, mission ended, every process ended)--+
       |                                                                       v
       +--begin with nodes of the same names on the graph----------------> stopping --> done

* ``starting``: children are started one after the other in spec order; after a recorder the
  next start waits until it is ready, has exited, or ``min(5 s, ready_timeout)`` has passed (so
  it is on the graph before the nodes it records publish).
* ``stopping``: the children still running are stopped one at a time in reverse start order:
  a recorder that has not said it records yet is given up to its ``ready_timeout`` to get
  there (it would die of SIGINT while importing rclpy and leave no file); then SIGINT (SIGTERM
  for a node not ready yet: it may still be importing), ``stop_timeout`` later SIGTERM, 2 s
  later SIGKILL; after a second signal from the user the SIGINT grace is 0.5 s. When the last
  one is gone the summary lines are logged and :class:`Exit` carries the exit code.

A child (:class:`ChildState`) is ``waiting`` (not started yet), ``launching`` (a :class:`Start`
is out), ``running``, ``respawning`` (dead, to be restarted at ``respawn_at``), ``stopping``
(its turn to be stopped has come) or ``ended`` (gone for good).

Events (methods; each returns the list of actions to carry out, in order):
:meth:`~Supervisor.begin`, :meth:`~Supervisor.started`, :meth:`~Supervisor.start_failed`,
:meth:`~Supervisor.exited`, :meth:`~Supervisor.node_seen`, :meth:`~Supervisor.ready`,
:meth:`~Supervisor.recording`, :meth:`~Supervisor.node_failed`,
:meth:`~Supervisor.setpoint_active`, :meth:`~Supervisor.stop_requested`,
:meth:`~Supervisor.bag_inspected`, :meth:`~Supervisor.tick`.

Actions: :class:`Start`, :class:`Signal`, :class:`Log`, :class:`InspectBag`, :class:`Exit`.
The shell answers a :class:`Start` with :meth:`~Supervisor.started` or
:meth:`~Supervisor.start_failed` and an :class:`InspectBag` with
:meth:`~Supervisor.bag_inspected` before it carries out the next action, and carries out the
actions of those answers too (the run's summary waits for the last bag's state).

Exit code: 0 after a clean stop (Ctrl-C, a successful mission, every process ended on its
own); 1 if a required node died for good, never became ready or could not be started, a
mission failed, nodes of the same names were already running (nothing is started), a recorder
died (what it lost is repeated at the end) or a process could not be stopped.
"""
from dataclasses import dataclass
import signal

__all__ = ['Supervisor', 'ChildState', 'Start', 'Signal', 'Log', 'InspectBag', 'Exit',
           'describe_exit', 'record_output', 'respawn_argv', 'setpoints_yaml']

#: A target whose readiness nobody observes (no ROS node, or no monitor) is ready this long
#: after its process started [s].
UNOBSERVED_READY_S = 0.5
#: After a recorder starts, the next start waits at most this long for it to be ready [s].
RECORDER_GATE_S = 5.0
#: Seconds after SIGTERM before SIGKILL, and after SIGKILL before a process is given up on.
SIGTERM_GRACE_S = 2.0
SIGKILL_GRACE_S = 10.0
#: The SIGINT grace once the user has asked twice [s].
HURRIED_SIGINT_S = 0.5


# ---------------------------------------------------------------------------- actions

@dataclass(frozen=True)
class ChildAction:
    """An action on one child; ``child`` is its name in the system."""

    child: str


@dataclass(frozen=True)
class Start(ChildAction):
    """Start child ``child``; ``setpoints`` ((fqn, value), ...) go into a parameter file."""

    setpoints: tuple = ()


@dataclass(frozen=True)
class Signal(ChildAction):
    """Send ``signal`` (``'SIGINT'``, ``'SIGTERM'`` or ``'SIGKILL'``) to the child's group."""

    signal: str


@dataclass(frozen=True)
class InspectBag(ChildAction):
    """Say (:meth:`Supervisor.bag_inspected`) in what state the recorder left ``path``."""

    path: str


@dataclass(frozen=True)
class Log:
    """A line of the bringup itself."""

    text: str


@dataclass(frozen=True)
class Exit:
    """The run is over: exit with ``code`` (every child is stopped)."""

    code: int


# ---------------------------------------------------------------------------- text helpers

def describe_exit(returncode):
    """Why a process ended, for the log: ``exit code 3`` or ``killed by SIGKILL (-9)``."""
    if returncode is None:
        return 'still running'
    if returncode < 0:
        try:
            name = signal.Signals(-returncode).name
        except ValueError:
            name = f'signal {-returncode}'
        return f'killed by {name} ({returncode})'
    return f'exit code {returncode}'


def record_output(spec):
    """The file a recorder spec writes (its ``-o`` argument)."""
    argv = list(spec.argv)
    return argv[argv.index('-o') + 1] if '-o' in argv[:-1] else '?'


def setpoints_yaml(setpoints):
    """A ROS parameter file giving each node (fqn) its ``setpoint`` parameter."""
    return ''.join(f'{fqn}:\n  ros__parameters:\n    setpoint: {float(value)!r}\n'
                   for fqn, value in setpoints)


def respawn_argv(spec, params_file):
    """
    ``argv`` of ``spec`` with the parameter file of carried setpoints: appended to a node's
    command line; a container passes it to every member node.
    """
    argv = list(spec.argv)
    if not spec.members:
        return argv + ['--params-file', params_file]
    argv = argv[:argv.index('--node')]
    for m in spec.members:
        argv += ['--node', f'{m.package}/{m.executable}', *m.node_args,
                 '--params-file', params_file]
    return argv


# ---------------------------------------------------------------------------- state

class ChildState:
    """What the supervisor knows about one spec (see the module docstring for ``state``)."""

    def __init__(self, spec, index):
        self.spec = spec
        self.index = index
        self.state = 'waiting'
        self.pid = None
        self.started_at = None
        self.respawns = 0
        self.respawn_at = None
        self.ready = False
        self.ready_targets = set()   # names of the targets (itself or its members) ready
        self.seen_targets = set()    # names of the targets seen on the ROS graph
        self.timed_out = False
        self.last_code = None
        self.recording = False       # a recorder said it records (it handles signals)
        self.failed_node = None      # a container: the member node it said failed
        # while stopping
        self.stop_since = None       # when its turn came
        self.stop_t0 = None          # when the first signal went (or it exited)
        self.signals = []            # signal names sent
        self.plan = []               # [(signal, grace s)] still to send
        self.next_signal_at = None

    @property
    def name(self):
        return self.spec.name

    @property
    def alive(self):
        """It has a process that has not been seen to exit."""
        return self.state in ('running', 'stopping')

    @property
    def finished(self):
        """Exited (or failed to start) and will not be restarted."""
        return self.state == 'ended'


class Supervisor:
    """
    The supervision state machine of one bringup (see the module docstring).

    Parameters
    ----------
    specs : list of ProcessSpec
        In start order; stopped in reverse.
    ready_timeout : float, optional
        Overrides every spec's ``ready_timeout``.
    observed : bool
        The shell reports readiness (:meth:`node_seen`, :meth:`ready`) of the targets with a
        ROS node name; False (or a target without one): ready 0.5 s after start.
    domain_id : int, optional
        Only named in the message that refuses a second bringup.

    """

    def __init__(self, specs, ready_timeout=None, observed=True, domain_id=None):
        self.children = [ChildState(s, i) for i, s in enumerate(specs)]
        self._by_name = {c.name: c for c in self.children}
        self.ready_timeout = ready_timeout
        self.observed = observed
        self.domain_id = domain_id
        self.phase = 'idle'
        self.exit_code = 0
        self.stop_reason = None
        self.signals_seen = 0
        self.lost = []               # what recorders lost, repeated at the end
        self.active = {}             # controller fqn -> the setpoint it last reported active
        self.all_ready_reported = False
        self._next_start = 0         # index of the next child to start (phase starting)
        self._gate = None            # (recorder child, until t): the start waits for it
        self._stop_queue = []        # children to stop, in order
        self._inspecting = {}        # child name -> index in self.lost awaiting its bag state

    # ------------------------------------------------------------------ queries

    @property
    def done(self):
        return self.phase == 'done'

    @property
    def stopping(self):
        return self.phase in ('stopping', 'done')

    def child(self, name):
        return self._by_name[name]

    def timeout_of(self, spec):
        """The ``ready_timeout`` in effect for ``spec`` [s]."""
        return self.ready_timeout if self.ready_timeout is not None else spec.ready_timeout

    def awaited_targets(self, name):
        """The targets of child ``name`` whose readiness the shell should observe now."""
        c = self._by_name[name]
        if not self.observed or c.state != 'running' or c.ready or self.stopping:
            return []
        return [t for t in c.spec.targets if t.node_name and t.name not in c.ready_targets]

    def waiting_for_ready(self):
        """Names of the children running but not ready yet."""
        return [c.name for c in self.children if c.state == 'running' and not c.ready]

    # ------------------------------------------------------------------ events

    def begin(self, t, already_running=()):
        """
        Start the run; ``already_running``: fully qualified names of nodes to start that are
        on the graph already (then nothing is started).
        """
        if self.phase != 'idle':
            return []
        if already_running:
            where = (f'ROS domain {self.domain_id}' if self.domain_id is not None
                     else 'this ROS domain')
            self.exit_code = 1
            self.phase = 'stopping'
            return [Log(f'error: {", ".join(already_running)} already running in {where} '
                        '(another auv bringup?); starting nothing. Stop it, or use another '
                        '--ns or --domain-id'), *self._finish()]
        self.phase = 'starting'
        out = [Log(f'starting {len(self.children)} processes'
                   + (f' in ROS domain {self.domain_id}' if self.domain_id is not None else '')
                   + '; Ctrl-C stops them all')]
        if self.stop_reason is not None:   # asked to stop before the start
            return out + self._begin_stop(t)
        return out + self._start_next(t)

    def started(self, name, pid, t):
        """The process of child ``name`` (asked for by :class:`Start`) runs with ``pid``."""
        c = self._by_name[name]
        c.state = 'running'
        c.pid = pid
        c.started_at = t
        c.ready = False
        c.timed_out = False
        c.respawn_at = None
        c.ready_targets = set()
        c.seen_targets = set()
        c.failed_node = None
        c.recording = False
        spec = c.spec
        what = 'respawned' if c.respawns else 'started'
        fqns = ', '.join(x.fqn for x in spec.targets if x.fqn)
        out = [Log(f'{what} {spec.name} (pid {pid})' + (f' as {fqns}' if fqns else ''))]
        if self.phase == 'stopping':   # a stop came while its Start was out: its turn
            out += self._advance_stop(t)
        elif self.phase == 'starting':
            if spec.kind == 'recorder':
                self._gate = (c, t + min(RECORDER_GATE_S, self.timeout_of(spec)))
            else:
                out += self._start_next(t)
        return out

    def start_failed(self, name, reason, t):
        """The process of child ``name`` could not be started (``reason``: the OS error)."""
        c = self._by_name[name]
        spec = c.spec
        c.state = 'ended'
        c.last_code = 127
        c.respawn_at = None
        out = [Log(f'cannot start {spec.name} ({spec.argv[0]}): {reason}')]
        if self.phase == 'stopping':   # a stop came while its Start was out
            return out + self._advance_stop(t)
        if spec.required:
            self.exit_code = 1
            out += self._request_stop('start failure', t)
        if self.phase == 'starting':
            out += self._start_next(t)
        return out

    def exited(self, name, code, t):
        """The process of child ``name`` ended with ``code`` (negative: killed by a signal)."""
        c = self._by_name[name]
        if not c.alive:
            return []
        c.last_code = code
        if self.stopping:
            return self._exited_while_stopping(c, code, t)
        out = self._on_exit(c, code, t)
        if self._gate is not None and self._gate[0] is c:
            out += self._open_gate(t)
        return out

    def node_seen(self, name, target, t):
        """Target ``target`` (a node name of child ``name``) is on the ROS graph."""
        c = self._by_name[name]
        if c.state == 'running':
            c.seen_targets.add(target)
        return []

    def ready(self, name, t, target=None):
        """Target ``target`` of child ``name`` (default: the child's own node) is ready."""
        c = self._by_name[name]
        target = name if target is None else target
        if target not in {x.name for x in c.spec.targets}:
            raise ValueError(f'{name} has no node {target!r}')
        if c.state != 'running' or c.ready or self.stopping or target in c.ready_targets:
            return []
        out = self._target_ready(c, target, t) + self._all_targets_ready(c, t)
        if c.ready and self._gate is not None and self._gate[0] is c:
            out += self._open_gate(t)
        return out

    def recording(self, name, t):
        """Recorder ``name`` said it records (from now on it handles SIGINT)."""
        c = self._by_name[name]
        c.recording = True
        if self.stopping:
            return self._advance_stop(t)
        return []

    def node_failed(self, name, node, t):
        """Container ``name`` said its member node ``node`` failed."""
        self._by_name[name].failed_node = node
        return []

    def setpoint_active(self, fqn, value, t):
        """Controller ``fqn`` reported ``value`` as its active setpoint (carried to a respawn)."""
        self.active[fqn] = value
        return []

    def stop_requested(self, reason, t):
        """The user asks to stop (``reason``: the signal's name, e.g. ``'SIGINT'``)."""
        self.signals_seen += 1
        if self.done:
            return []
        if self.phase == 'idle':
            if self.stop_reason is None:
                self.stop_reason = reason
            return []
        if self.stopping:
            return self._advance_stop(t)   # a second signal hurries a waiting recorder
        return self._request_stop(reason, t)

    def bag_inspected(self, name, state):
        """The state of the file a dead recorder left (answer to :class:`InspectBag`)."""
        k = self._inspecting.pop(name, None)
        if k is not None:
            self.lost[k] += f' {state}'
        if self.phase == 'stopping' and not self._stop_queue:
            return self._finish()
        return []

    def tick(self, t):
        """Time has passed: ready checks and timeouts, due respawns, stop escalation."""
        if self.phase in ('idle', 'done'):
            return []
        if self.stopping:
            return self._advance_stop(t)
        out = []
        # decisions that may end the run first, so no Start is followed by a stop in one batch
        for c in self.children:
            if c.state == 'running':
                out += self._check_ready(c, t)
                if self.stopping:
                    return out
        for c in self.children:
            if c.state == 'respawning' and t >= c.respawn_at:
                c.state = 'launching'
                c.respawn_at = None
                carried = self._carried(c, out)
                out.append(Start(c.name, carried))
        if self._gate is not None and (self._gate[0].ready or t >= self._gate[1]):
            out += self._open_gate(t)
        if not self.all_ready_reported and all(c.ready or c.finished for c in self.children):
            self.all_ready_reported = True
            slowest = max((t - c.started_at for c in self.children
                           if c.started_at is not None), default=0.0)
            out.append(Log(f'all {len(self.children)} processes ready ({slowest:.1f} s)'))
        if self.phase == 'running' and all(c.finished for c in self.children):
            out.append(Log('every process has ended'))
            out += self._request_stop('ended', t)
        return out

    # ------------------------------------------------------------------ starting

    def _start_next(self, t):
        """Ask for the next start of the start phase, or end the phase."""
        self._gate = None
        if self.stopping:
            return []
        if self._next_start >= len(self.children):
            self.phase = 'running'
            return []
        c = self.children[self._next_start]
        self._next_start += 1
        c.state = 'launching'
        return [Start(c.name)]

    def _open_gate(self, t):
        return self._start_next(t) if self.phase == 'starting' else []

    def _carried(self, c, out):
        """The setpoints a respawn of ``c`` starts with (and the line that says so)."""
        carried = tuple((x.fqn, self.active[x.fqn]) for x in c.spec.targets
                        if x.fqn in self.active)
        if carried:
            out.append(Log(f'{c.name}: respawning with the active setpoint'
                           + ', '.join(f' {fqn} {v:g}' for fqn, v in carried)))
        return carried

    # ------------------------------------------------------------------ readiness

    def _timed(self, target):
        return not self.observed or not target.node_name

    def _target_ready(self, c, target, t):
        c.ready_targets.add(target)
        if c.spec.members:
            return [Log(f'{target} ready after {t - c.started_at:.1f} s (in {c.name})')]
        return []

    def _all_targets_ready(self, c, t):
        spec = c.spec
        if len(c.ready_targets) != len(spec.targets):
            return []
        c.ready = True
        if spec.members:
            out = [Log(f'{spec.name} ready after {t - c.started_at:.1f} s '
                       f'({len(spec.members)} nodes)')]
        else:
            what = f' (publishing {spec.ready_topic_fqn}' if spec.ready_topic_fqn else ''
            if what:
                what += ''.join(f', {f}: {v}' for f, v in spec.ready_match) + ')'
            out = [Log(f'{spec.name} ready after {t - c.started_at:.1f} s{what}')]
        return out

    def _check_ready(self, c, t):
        """Timed targets, then the ready timeout of a child not ready yet."""
        if c.ready:
            return []
        spec = c.spec
        out = []
        for x in spec.targets:
            if (x.name not in c.ready_targets and self._timed(x)
                    and t - c.started_at >= UNOBSERVED_READY_S):
                out += self._target_ready(c, x.name, t)
        out += self._all_targets_ready(c, t)
        if c.ready or c.timed_out or t - c.started_at <= self.timeout_of(spec):
            return out
        c.timed_out = True
        whys = []
        for x in spec.targets:
            if x.name in c.ready_targets:
                continue
            whys.append(f'it is on the graph but published nothing on {x.ready_topic_fqn}'
                        if x.name in c.seen_targets
                        else f'{x.fqn or x.name} never appeared on the ROS graph')
        msg = f'{spec.name} not ready after {self.timeout_of(spec):g} s: {"; ".join(whys)}'
        if spec.required:
            out.append(Log(f'error: {msg}; it is required, shutting down'))
            self.exit_code = 1
            out += self._request_stop('ready timeout', t)
        else:
            out.append(Log(f'warning: {msg}'))
        return out

    # ------------------------------------------------------------------ exits

    def _on_exit(self, c, code, t):
        """A child died while the run goes on: respawn it, go on without it, or end the run."""
        spec = c.spec
        uptime = t - c.started_at
        crashed = code != 0
        out = []
        if spec.members and crashed:
            who = f'node {c.failed_node} failed' if c.failed_node else 'no node named'
            out.append(Log(f'{spec.name} ({", ".join(m.name for m in spec.members)}) ended: '
                           f'{who}; its nodes share the process and go together'))
        if spec.shutdown_on_exit:
            c.state = 'ended'
            if code != 0:
                out.append(Log(f'{spec.name} finished ({describe_exit(code)}); ending bringup'))
                self.exit_code = 1
                out += self._request_stop('finished', t)
            elif all(x.finished for x in self.children if x.spec.shutdown_on_exit):
                out.append(Log(f'{spec.name} finished ({describe_exit(code)}); ending bringup'))
                out += self._request_stop('finished', t)
            else:
                out.append(Log(f'{spec.name} finished ({describe_exit(code)}); waiting for the '
                               'others'))
            return out
        if crashed and spec.respawn and c.respawns < spec.max_respawns:
            c.respawns += 1
            c.state = 'respawning'
            c.respawn_at = t + spec.respawn_delay
            out.append(Log(f'{spec.name} died: {describe_exit(code)} after {uptime:.1f} s; '
                           f'respawning in {spec.respawn_delay:g} s '
                           f'(respawn {c.respawns}/{spec.max_respawns})'))
            return out
        c.state = 'ended'
        if spec.kind == 'recorder' and crashed:
            out += self._recording_lost(c, code, uptime)
        if crashed and spec.respawn:
            why = f'{describe_exit(code)}, gave up after {spec.max_respawns} respawns'
        else:
            why = describe_exit(code)
        if spec.required:
            out.append(Log(f'error: required {spec.name} died for good ({why}); shutting down'))
            self.exit_code = 1
            out += self._request_stop('required node died', t)
        else:
            out.append(Log(f'{spec.name} ended ({why})'
                           + ('' if not crashed else '; not restarted')))
        return out

    def _recording_lost(self, c, code, uptime):
        """Remember, for the end of the run, what a recorder that did not end cleanly lost."""
        path = record_output(c.spec)
        self.lost.append(f'recorder died ({describe_exit(code)}) at {uptime:.1f} s; {path}')
        self._inspecting[c.name] = len(self.lost) - 1
        self.exit_code = 1
        return [InspectBag(c.name, path)]

    # ------------------------------------------------------------------ stopping

    def _request_stop(self, reason, t):
        if self.stopping:
            return []
        self.stop_reason = reason
        return self._begin_stop(t)

    def _begin_stop(self, t):
        self.phase = 'stopping'
        self._gate = None
        out = []
        if self.stop_reason in ('SIGINT', 'SIGTERM'):
            out.append(Log(f'{self.stop_reason} received: stopping in reverse order'))
        self._stop_queue = [c for c in reversed(self.children)
                            if c.alive or c.state == 'launching']
        return out + self._advance_stop(t)

    def _advance_stop(self, t):
        """Signal the child whose turn it is as its plan says; then the next; then finish."""
        out = []
        while self._stop_queue:
            c = self._stop_queue[0]
            if c.state == 'launching':  # its Start is out: wait for the answer
                return out
            if not c.alive:            # it exited before its turn (or did not start)
                self._stop_queue.pop(0)
                continue
            if c.stop_since is None:
                c.stop_since = t
                c.state = 'stopping'
            spec = c.spec
            if not c.signals:
                if (spec.kind == 'recorder' and not c.recording and self.signals_seen < 2
                        and t - c.stop_since < self.timeout_of(spec)):
                    return out         # let it reach the point where it handles SIGINT
                grace = spec.stop_timeout if self.signals_seen < 2 else HURRIED_SIGINT_S
                c.plan = [('SIGINT', grace), ('SIGTERM', SIGTERM_GRACE_S),
                          ('SIGKILL', SIGKILL_GRACE_S)]
                if not (c.ready or spec.kind == 'recorder'):
                    c.plan.pop(0)      # still importing, maybe: SIGTERM ends it quietly
                c.stop_t0 = t
                c.next_signal_at = t
            if t < c.next_signal_at:
                return out
            if not c.plan:             # SIGKILL did not end it either
                self._stop_queue.pop(0)
                c.state = 'ended'
                self.exit_code = 1
                out.append(Log(f'error: could not stop {spec.name} (pid {c.pid}): still '
                               f'running {t - c.stop_t0:.1f} s after '
                               f'{" then ".join(c.signals)}'))
                continue
            sig, grace = c.plan.pop(0)
            c.signals.append(sig)
            c.next_signal_at = t + grace
            out.append(Signal(c.name, sig))
            return out
        return out + self._finish()

    def _exited_while_stopping(self, c, code, t):
        out = []
        was_turn = c.state == 'stopping'
        c.state = 'ended'
        if was_turn:
            t0 = c.stop_t0 if c.stop_t0 is not None else t
            escalated = f', needed {" then ".join(c.signals)}' if len(c.signals) > 1 else ''
            out.append(Log(f'stopped {c.name} ({describe_exit(code)}, {t - t0:.1f} s'
                           f'{escalated})'))
        if c.spec.kind == 'recorder' and code != 0:
            out += self._recording_lost(c, code, t - c.started_at)
        if self._stop_queue and self._stop_queue[0] is c:
            self._stop_queue.pop(0)
        if self.phase == 'stopping':
            out += self._advance_stop(t)
        return out

    def _finish(self):
        if self._inspecting or self.done:   # the summary names the state of the bag
            return []
        self.phase = 'done'
        return [Log(f'error: {text}') for text in self.lost] + [
            Log(f'bringup ended with exit code {self.exit_code}'), Exit(self.exit_code)]
