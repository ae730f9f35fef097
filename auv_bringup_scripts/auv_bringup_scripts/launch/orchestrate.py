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
Run a list of :class:`~.processes.ProcessSpec`: ``auv bringup``'s launcher.

The list is decided by :mod:`~auv_bringup_scripts.launch.processes`, every supervision decision
by the pure state machine :class:`~auv_bringup_scripts.launch.supervisor.Supervisor` (start order,
readiness
and ``ready_timeout``, respawns and the setpoints they carry, when the run ends, how a process
is stopped, the exit code and the lines that say so). :class:`Orchestrator` is its shell; it
carries out the supervisor's actions and tells it what happens, and does nothing else:

* starts every process in its own process group (``procutil.start_process``) with the isolated
  environment and the bringup's ``ROS_DOMAIN_ID``;
* prefixes every output line with the process name (coloured on a TTY), and tells the
  supervisor when the recorder says it records and when a container names a failed node;
* observes readiness with a small monitor node in this process
  (:class:`auv_bringup_scripts.nodes.bringup_monitor.BringupMonitor`): a node is on the graph;
  it publishes its ``ready_topic`` and a (matching) message arrived there after it started;
  the setpoints the controllers report active (a respawn starts with them);
* sends the signals the supervisor asks for to the whole process group, and reports a process
  as ended when it has exited (once it has been signalled: when its whole group is gone);
* turns SIGINT/SIGTERM into stop requests, and looks for nodes of the same names on the graph
  before anything starts (a second ``auv bringup``).

``Orchestrator.run()`` returns the supervisor's exit code.
"""
from collections import deque
import os
import signal
import subprocess
import sys
import threading
import time

from auv_bringup_scripts.launch import supervisor as sv
from auv_bringup_scripts.launch.procutil import group_alive, isolated_env, signal_group, \
    start_process, stop_process
from auv_bringup_scripts.launch.supervisor import describe_exit, record_output
from auv_msgs_py import transport

__all__ = ['Orchestrator', 'describe_exit', 'record_output']

#: Seconds bringup watches the ROS graph for nodes of its own names before it starts anything:
#: one Fast DDS participant announcement period (3 s) and a margin. Discovery usually takes
#: well under a second, but a participant whose first announcements were missed is seen only
#: at its next periodic one (observed here: 3 s; with 1.5 s a second bringup got through).
GRAPH_CHECK_S = 3.5
#: After a clash: wait this long at most [s] for the other nodes to start to show up too.
CLASH_GATHER_MAX_S = 4.0
#: How often a process being stopped is polled [s] (as ``procutil.stop_process`` does).
STOP_POLL_S = 0.02

_COLORS = ('36', '33', '32', '35', '34', '91', '92', '93', '94', '95', '96')


class _Process:
    """One started process of a spec: its ``Popen``, its output pump and what the pump saw."""

    def __init__(self, spec, index, proc):
        self.spec = spec
        self.index = index
        self.proc = proc
        self.pump = None
        self.signalled = False       # the supervisor had it signalled: ended once its group is
        self.recording = False       # a recorder said it is recording (its signals are handled)
        self.recording_told = False
        self.failed_node = None      # a container: the node it said failed
        self.failed_told = None
        self.msgs_at_start_of = {}   # node name -> ready-topic messages seen before it started


def _field_matches(msg, field, value):
    """``msg.field`` (dotted) equals ``value``, or contains it if it is a sequence."""
    obj = msg
    for part in field.split('.'):
        obj = getattr(obj, part, None)
        if obj is None:
            return False
    if isinstance(obj, (list, tuple)) or (hasattr(obj, '__len__') and not isinstance(obj, str)):
        try:
            return value in list(obj)
        except TypeError:
            return False
    return obj == value


def _contract_type(topic):
    """ROS type of a contract topic given by its relative (or absolute global) name, or None."""
    from auv_msgs_py import topics
    return topics.TOPIC_TYPES.get(topic)


class Orchestrator:
    """
    Start, watch, respawn and stop the processes of one bringup, as its supervisor says.

    Parameters
    ----------
    specs : list of ProcessSpec
        In start order; stopped in reverse.
    domain_id : int, optional
        ``ROS_DOMAIN_ID`` of every child and of the monitor (default: inherited).
    out : file, optional
        Where prefixed output goes (default ``sys.stdout``).
    color : bool, optional
        Colour the prefixes (default: when ``out`` is a TTY and ``NO_COLOR`` is unset).
    ready_timeout : float, optional
        Overrides every spec's ``ready_timeout``.
    monitor : bool
        Watch readiness over ROS (False: a process counts as ready once it is running).
    graph_check_s : float
        Seconds to look for nodes of the same names on the graph before starting (0: do not);
        if any is there, nothing is started and ``run()`` returns 1.

    """

    def __init__(self, specs, domain_id=None, out=None, color=None, ready_timeout=None,
                 monitor=True, poll_period=0.05, graph_check_s=GRAPH_CHECK_S):
        self.specs = list(specs)
        self._index = {s.name: i for i, s in enumerate(self.specs)}
        self.supervisor = sv.Supervisor(self.specs, ready_timeout=ready_timeout,
                                        observed=monitor, domain_id=domain_id)
        self.domain_id = domain_id
        self.out = out or sys.stdout
        if color is None:
            color = (hasattr(self.out, 'isatty') and self.out.isatty()
                     and 'NO_COLOR' not in os.environ)
        self.color = color
        self.use_monitor = monitor
        self.poll_period = poll_period
        self._write_lock = threading.Lock()
        self._signals = []           # signals received, not told to the supervisor yet
        self.exit_code = 0
        self.graph_check_s = graph_check_s
        self._width = max([len(s.name) for s in self.specs] + [7])
        self.monitor = None
        self._running = {}           # spec name -> _Process not seen to end
        self._started = []           # every _Process, for the final sweep
        self._told_active = {}       # setpoints told to the supervisor
        self._carry_files = []       # parameter files of respawns (carried setpoints)

    # ------------------------------------------------------------------ output

    def _prefix(self, name, index):
        label = f'[{name}]'.ljust(self._width + 2)
        if not self.color:
            return label
        code = '1' if index is None else _COLORS[index % len(_COLORS)]
        return f'\033[{code}m{label}\033[0m'

    def _emit(self, prefix, text):
        with self._write_lock:
            try:
                self.out.write(f'{prefix} {text}\n')
                self.out.flush()
            except (ValueError, OSError):  # closed pipe: keep supervising anyway
                pass

    def log(self, text):
        """A line of the bringup itself."""
        self._emit(self._prefix('bringup', None), text)

    def _pump(self, p, stream):
        prefix = self._prefix(p.spec.name, p.index)
        for raw in iter(stream.readline, b''):
            line = raw.decode(errors='replace').rstrip('\r\n')
            if p.spec.kind == 'recorder' and line.startswith('recorder: recording to '):
                p.recording = True
            if p.spec.kind == 'container' and ': node ' in line and ' failed: ' in line:
                p.failed_node = line.split(': node ', 1)[1].split(' failed: ', 1)[0]
            self._emit(prefix, line)
        stream.close()

    # ------------------------------------------------------------------ actions

    def _do(self, actions):
        """Carry out ``actions`` in order; the actions of an answer come right after it."""
        queue = deque(actions)
        while queue:
            queue.extendleft(reversed(self._execute(queue.popleft())))

    def _execute(self, action):
        sup = self.supervisor
        if isinstance(action, sv.Log):
            self.log(action.text)
        elif isinstance(action, sv.Start):
            return self._start(action)
        elif isinstance(action, sv.Signal):
            p = self._running.get(action.child)
            if p is not None:
                p.signalled = True
                signal_group(p.proc.pid, signal.Signals[action.signal])
        elif isinstance(action, sv.InspectBag):
            return sup.bag_inspected(action.child, self._bag_state(action.path))
        elif isinstance(action, sv.Exit):
            self.exit_code = action.code
        return []

    def _start(self, action):
        sup = self.supervisor
        self._tell_signals()   # a Ctrl-C while starting: the supervisor starts no more after
        spec = self.specs[self._index[action.child]]
        argv = list(spec.argv)
        if action.setpoints:
            argv = sv.respawn_argv(spec, self._setpoints_file(action.setpoints))
        if self.monitor is not None:
            for t in spec.targets:
                self.monitor.remember_setpoint(t)
        try:
            proc = start_process(argv, env=isolated_env(self.domain_id, extra=spec.env),
                                 stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                                 parent_death_signal=signal.SIGTERM)
        except OSError as e:
            return sup.start_failed(spec.name, e.strerror, time.monotonic())
        p = _Process(spec, self._index[spec.name], proc)
        if self.monitor is not None:
            for t in spec.targets:
                if t.ready_topic_fqn:
                    self.monitor.watch(t)
                    p.msgs_at_start_of[t.name] = self.monitor.count(t)
        p.pump = threading.Thread(target=self._pump, args=(p, proc.stdout),
                                  name=f'pump-{spec.name}', daemon=True)
        p.pump.start()
        self._running[spec.name] = p
        self._started.append(p)
        return sup.started(spec.name, proc.pid, time.monotonic())

    def _setpoints_file(self, setpoints):
        """A parameter file with the setpoints a respawn carries (removed at the end)."""
        import tempfile
        fd, path = tempfile.mkstemp(prefix=f'auv_bringup_{os.getpid()}_', suffix='.yaml')
        with os.fdopen(fd, 'w') as f:
            f.write(sv.setpoints_yaml(setpoints))
        self._carry_files.append(path)
        return path

    @staticmethod
    def _bag_state(path):
        """In what state a recorder that did not end cleanly left its file."""
        from auv_bringup_scripts.bag.errors import BagError
        from auv_bringup_scripts.bag.reader import BagReader
        try:
            return ('is truncated: run auv bag repair ' + path if not BagReader(path).complete
                    else 'is finished but ends there')
        except (BagError, OSError, ValueError) as exc:
            return f'cannot be read ({exc})'

    # ------------------------------------------------------------------ observations

    def _on_signal(self, signum, _frame):
        self._signals.append(signal.Signals(signum).name)

    def _tell_signals(self):
        while self._signals:
            self._do(self.supervisor.stop_requested(self._signals.pop(0), time.monotonic()))

    def _ended(self, p):
        """The exit code of ``p`` if it has ended (once signalled: its whole group), else None."""
        code = p.proc.poll()
        if code is None or (p.signalled and group_alive(p.proc.pid)):
            return None
        return code

    def _tell_pump(self, p, now):
        sup = self.supervisor
        if p.recording and not p.recording_told:
            p.recording_told = True
            self._do(sup.recording(p.spec.name, now))
        if p.failed_node != p.failed_told:
            p.failed_told = p.failed_node
            self._do(sup.node_failed(p.spec.name, p.failed_node, now))

    def _observe_ready(self, p, now):
        """Tell the supervisor which of the targets it waits for are on the graph and ready."""
        sup = self.supervisor
        name = p.spec.name
        for t in sup.awaited_targets(name):
            if not self.monitor.node_seen(t):
                continue
            self._do(sup.node_seen(name, t.name, now))
            if t.ready_topic_fqn:
                self.monitor.watch(t)
                if not (self.monitor.publishes(t)
                        and self.monitor.count(t) > p.msgs_at_start_of.get(t.name, 0)):
                    continue
            self._do(sup.ready(name, now, t.name))

    def _tell_setpoints(self, now):
        for fqn, value in list(self.monitor.active.items()):
            if self._told_active.get(fqn) != value:
                self._told_active[fqn] = value
                self._do(self.supervisor.setpoint_active(fqn, value, now))

    def _unwatch(self):
        """Stop counting messages on ready topics nobody waits for any more."""
        pending = {t.ready_topic_fqn for name in self.supervisor.waiting_for_ready()
                   for t in self.specs[self._index[name]].targets if t.ready_topic_fqn}
        for topic in self.monitor.watched() - pending:
            self.monitor.unwatch(topic)

    # ------------------------------------------------------------------ main loop

    def run(self):
        """Run until the supervisor says the run is over; return the exit code."""
        old = {}
        in_main = threading.current_thread() is threading.main_thread()
        if in_main:
            for sig in (signal.SIGINT, signal.SIGTERM):
                old[sig] = signal.signal(sig, self._on_signal)
        sup = self.supervisor
        try:
            if self.use_monitor:
                if self.domain_id is not None:
                    os.environ['ROS_DOMAIN_ID'] = str(int(self.domain_id))
                keep = ('ROS_AUTOMATIC_DISCOVERY_RANGE', 'RMW_IMPLEMENTATION')
                os.environ.update({k: v for k, v in isolated_env(self.domain_id).items()
                                   if k in keep})
                transport.use_loopback()  # the monitor's participant too (auv_msgs_py.transport)
                from auv_bringup_scripts.nodes.bringup_monitor import BringupMonitor
                self.monitor = BringupMonitor()
            running = self._already_running()
            self._tell_signals()
            self._do(sup.begin(time.monotonic(), running))
            while not sup.done:
                self._step()
        finally:
            self._cleanup()
            for sig, handler in old.items():
                signal.signal(sig, handler)
        return self.exit_code

    def _step(self):
        """One poll: signals, exits, pump news, readiness, setpoints, then the tick."""
        sup = self.supervisor
        self._tell_signals()
        now = time.monotonic()
        for name, p in sorted(self._running.items(), key=lambda item: item[1].index):
            code = self._ended(p)
            if code is None:
                self._tell_pump(p, now)
                if self.monitor is not None:
                    self._observe_ready(p, now)
                continue
            del self._running[name]
            p.pump.join(timeout=1.0)   # its last lines come before what is said about it
            self._tell_pump(p, now)
            self._do(sup.exited(name, code, time.monotonic()))
        if self.monitor is not None:
            self._tell_setpoints(now)
        self._do(sup.tick(now))
        if sup.done:
            return
        if sup.stopping:
            time.sleep(STOP_POLL_S)
            return
        if self.monitor is not None:
            self._unwatch()
            self.monitor.spin(self.poll_period)
        else:
            time.sleep(self.poll_period)

    def _cleanup(self):
        """Nothing outlives the run: not a process the run left (an error), nor a group member."""
        for p in sorted(self._running.values(), key=lambda p: -p.index):
            stop_process(p.proc, sigint_timeout=p.spec.stop_timeout, sigterm_timeout=2.0)
        for p in self._started:
            if group_alive(p.proc.pid):
                signal_group(p.proc.pid, signal.SIGKILL)
        if self.monitor is not None:
            self.monitor.close()
        for path in self._carry_files:
            try:
                os.unlink(path)
            except OSError:
                pass

    def _already_running(self):
        """
        Fully qualified names of the nodes to start that are on the graph already.

        Discovery takes up to about a second on localhost, so the graph is watched for
        ``graph_check_s``. Once a clash shows up, the other running processes (each its own DDS
        participant, discovered one by one: on a busy machine seconds apart) are gathered until
        every node to start is found or :data:`CLASH_GATHER_MAX_S` has passed, so the refusal
        names them all. (A refusal after a pause for a partial clash -- a node started by hand --
        costs nothing; a settle time after the last new one did miss nodes on a loaded machine.)
        The recorder is left out: it is ``/recorder`` whatever the vehicle namespace.
        """
        if self.monitor is None or self.graph_check_s <= 0:
            return []
        wanted = {t.fqn for s in self.specs if s.kind != 'recorder'
                  for t in s.targets if t.node_name and t.fqn}
        end = time.monotonic() + self.graph_check_s
        cap = None
        found = set()
        while time.monotonic() < end and not self._signals and found != wanted:
            self.monitor.spin(0.05)
            try:
                names = self.monitor.node.get_node_names_and_namespaces()
            except RuntimeError:
                return []
            now_found = wanted & {(ns.rstrip('/') + '/' + n) for n, ns in names}
            if now_found and cap is None:  # a clash: gather the others, discovered later
                cap = time.monotonic() + CLASH_GATHER_MAX_S
                end = cap
            found = now_found
        return sorted(found)
