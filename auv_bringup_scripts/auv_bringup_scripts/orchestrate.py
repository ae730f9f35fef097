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
Run a list of :class:`~auv_bringup_scripts.processes.ProcessSpec`: ``auv bringup``'s launcher.

What it does, and nothing else (the list itself is decided by :mod:`processes`):

* starts every process in its own process group (``procutil.start_process``) with the isolated
  environment and the bringup's ``ROS_DOMAIN_ID``, the recorder first;
* prefixes every output line with the process name (coloured on a TTY);
* reports each node *ready* once a small monitor node in this process
  (:class:`auv_bringup_scripts.nodes.bringup_monitor.BringupMonitor`) sees it on the graph and,
  if the spec names a ``ready_topic``, sees it publish there and receives a message on that topic
  after it started; a node not ready within ``ready_timeout`` is named (and, if required, ends
  bringup);
* respawns a crashed process (non-zero exit or signal) per its policy and logs why it died;
* on SIGINT/SIGTERM, or when a required process dies for good, or a ``shutdown_on_exit``
  process (the mission player) finishes, stops everything in reverse start order: SIGINT, wait
  ``stop_timeout``, SIGTERM, SIGKILL, to the whole process group, so nothing is left behind.

``Orchestrator.run()`` returns the exit code: 0 after a clean Ctrl-C or a successful mission, 1 if
a required node died for good, never came up, or the mission failed; 1 also if nodes of the same
names are already on the graph (a second ``auv bringup``: nothing is started) or if a recorder
died (what it lost is repeated at the end).
"""
import os
import signal
import subprocess
import sys
import threading
import time

from auv_bringup_scripts.procutil import isolated_env, start_process, stop_process

__all__ = ['Orchestrator', 'describe_exit']

#: Seconds bringup watches the ROS graph for nodes of its own names before it starts anything:
#: one Fast DDS participant announcement period (3 s) and a margin. Discovery usually takes
#: well under a second, but a participant whose first announcements were missed is seen only
#: at its next periodic one (observed here: 3 s; with 1.5 s a second bringup got through).
GRAPH_CHECK_S = 3.5
#: After a clash: wait this long at most [s] for the other nodes to start to show up too.
CLASH_GATHER_MAX_S = 4.0

_COLORS = ('36', '33', '32', '35', '34', '91', '92', '93', '94', '95', '96')


def describe_exit(returncode):
    """Why a process ended, for the log: ``exit code 3`` or ``signal SIGKILL (-9)``."""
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


class _Child:
    """Supervision state of one spec."""

    def __init__(self, spec, index):
        self.spec = spec
        self.index = index
        self.proc = None
        self.started_at = None
        self.respawns = 0
        self.ready = False
        self.ready_reported = False
        self.timed_out = False
        self.respawn_at = None
        self.finished = False        # exited and will not be restarted
        self.last_code = None
        self.pump = None
        self.recording = False       # a recorder said it is recording (its signals are handled)
        self.ready_targets = set()   # a container: names of its member nodes that are ready
        self.msgs_at_start_of = {}   # node name -> ready-topic messages seen before it started
        self.failed_node = None      # a container: the node it said failed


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
    Start, watch, respawn and stop the processes of one bringup.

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
        self.children = [_Child(s, i) for i, s in enumerate(specs)]
        self.domain_id = domain_id
        self.out = out or sys.stdout
        if color is None:
            color = (hasattr(self.out, 'isatty') and self.out.isatty()
                     and 'NO_COLOR' not in os.environ)
        self.color = color
        self.ready_timeout = ready_timeout
        self.use_monitor = monitor
        self.poll_period = poll_period
        self._write_lock = threading.Lock()
        self._stop_signal = None
        self._signals_seen = 0
        self.exit_code = 0
        self.graph_check_s = graph_check_s
        self.lost = []               # what recorders lost, repeated at the end
        self.all_ready_reported = False
        width = max([len(c.spec.name) for c in self.children] + [7])
        self._width = width
        self.monitor = None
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

    def _pump(self, child, stream):
        prefix = self._prefix(child.spec.name, child.index)
        for raw in iter(stream.readline, b''):
            line = raw.decode(errors='replace').rstrip('\r\n')
            if child.spec.kind == 'recorder' and line.startswith('recorder: recording to '):
                child.recording = True
            if child.spec.kind == 'container' and ': node ' in line and ' failed: ' in line:
                child.failed_node = line.split(': node ', 1)[1].split(' failed: ', 1)[0]
            self._emit(prefix, line)
        stream.close()

    # ------------------------------------------------------------------ processes

    def _env(self, spec):
        return isolated_env(self.domain_id, extra=spec.env)

    def _carried_setpoints(self, child):
        """
        ``argv`` of a respawn: the controllers start with the setpoints they last reported
        active (parameter ``setpoint``, in a parameter file of their fully qualified names); the
        one-shot ``auv setpoint`` that sent them has exited, its latched sample with it.
        """
        spec = child.spec
        argv = list(spec.argv)
        if self.monitor is None or not child.respawns:
            return argv
        carried = {t.fqn: self.monitor.active[t.fqn] for t in spec.targets
                   if t.fqn in self.monitor.active}
        if not carried:
            return argv
        import tempfile
        fd, path = tempfile.mkstemp(prefix=f'auv_bringup_{os.getpid()}_', suffix='.yaml')
        with os.fdopen(fd, 'w') as f:
            for fqn, value in carried.items():
                f.write(f'{fqn}:\n  ros__parameters:\n    setpoint: {float(value)!r}\n')
        self._carry_files.append(path)
        self.log(f'{spec.name}: respawning with the active setpoint'
                 + ', '.join(f' {fqn} {v:g}' for fqn, v in carried.items()))
        if not spec.members:
            return argv + ['--params-file', path]
        argv = argv[:argv.index('--node')]   # a container: every member gets the file
        for m in spec.members:
            argv += ['--node', f'{m.package}/{m.executable}', *m.node_args, '--params-file', path]
        return argv

    def _start(self, child):
        spec = child.spec
        argv = self._carried_setpoints(child)
        if self.monitor is not None:
            for t in spec.targets:
                self.monitor.remember_setpoint(t)
        try:
            proc = start_process(argv, env=self._env(spec), stdout=subprocess.PIPE,
                                 stderr=subprocess.STDOUT, parent_death_signal=signal.SIGTERM)
        except OSError as e:
            self.log(f'cannot start {spec.name} ({spec.argv[0]}): {e.strerror}')
            child.proc = None
            child.last_code = 127
            return False
        child.proc = proc
        child.started_at = time.monotonic()
        child.ready = False
        child.ready_reported = False
        child.timed_out = False
        child.respawn_at = None
        child.ready_targets = set()
        child.failed_node = None
        if self.monitor is not None:
            for t in spec.targets:
                if t.ready_topic_fqn:
                    self.monitor.watch(t)
                    child.msgs_at_start_of[t.name] = self.monitor.count(t)
        child.pump = threading.Thread(target=self._pump, args=(child, proc.stdout),
                                      name=f'pump-{spec.name}', daemon=True)
        child.pump.start()
        what = 'respawned' if child.respawns else 'started'
        fqns = ', '.join(t.fqn for t in spec.targets if t.fqn)
        self.log(f'{what} {spec.name} (pid {proc.pid})' + (f' as {fqns}' if fqns else ''))
        return True

    def _timeout_of(self, spec):
        return self.ready_timeout if self.ready_timeout is not None else spec.ready_timeout

    def _target_ready(self, child, t, now):
        """Whether node spec ``t`` (the child itself, or a member of its container) is ready."""
        if self.monitor is None or not t.node_name:
            return now - child.started_at >= 0.5
        ok = self.monitor.node_seen(t)
        if ok and t.ready_topic_fqn:
            self.monitor.watch(t)
            ok = (self.monitor.publishes(t)
                  and self.monitor.count(t) > child.msgs_at_start_of.get(t.name, 0))
        return ok

    def _check_ready(self, child, now):
        spec = child.spec
        if child.ready or child.proc is None or child.proc.poll() is not None:
            return
        for t in spec.targets:
            if t.name not in child.ready_targets and self._target_ready(child, t, now):
                child.ready_targets.add(t.name)
                if spec.members:
                    self.log(f'{t.name} ready after {now - child.started_at:.1f} s (in '
                             f'{spec.name})')
        if len(child.ready_targets) == len(spec.targets):
            child.ready = True
            if spec.members:
                self.log(f'{spec.name} ready after {now - child.started_at:.1f} s '
                         f'({len(spec.members)} nodes)')
                return
            what = f' (publishing {spec.ready_topic_fqn}' if spec.ready_topic_fqn else ''
            if what:
                what += ''.join(f', {f}: {v}' for f, v in spec.ready_match) + ')'
            self.log(f'{spec.name} ready after {now - child.started_at:.1f} s{what}')
            return
        if not child.timed_out and now - child.started_at > self._timeout_of(spec):
            child.timed_out = True
            whys = []
            for t in spec.targets:
                if t.name in child.ready_targets:
                    continue
                seen = self.monitor is not None and self.monitor.node_seen(t)
                whys.append(f'it is on the graph but published nothing on {t.ready_topic_fqn}'
                            if seen else f'{t.fqn or t.name} never appeared on the ROS graph')
            msg = f'{spec.name} not ready after {self._timeout_of(spec):g} s: {"; ".join(whys)}'
            if spec.required:
                self.log(f'error: {msg}; it is required, shutting down')
                self.exit_code = 1
                self._request_stop('ready timeout')
            else:
                self.log(f'warning: {msg}')

    def _on_exit(self, child, now):
        spec = child.spec
        code = child.proc.returncode
        child.last_code = code
        child.proc.stdout and child.pump and child.pump.join(timeout=1.0)
        uptime = now - child.started_at
        crashed = code != 0
        if spec.members and crashed:
            who = (f'node {child.failed_node} failed' if child.failed_node else
                   'no node named')
            self.log(f'{spec.name} ({", ".join(m.name for m in spec.members)}) ended: {who}; '
                     'its nodes share the process and go together')
        if spec.shutdown_on_exit:
            child.finished = True
            child.proc = None
            if code != 0:
                self.log(f'{spec.name} finished ({describe_exit(code)}); ending bringup')
                self.exit_code = 1
                self._request_stop('finished')
            elif all(c.finished for c in self.children if c.spec.shutdown_on_exit):
                self.log(f'{spec.name} finished ({describe_exit(code)}); ending bringup')
                self._request_stop('finished')
            else:
                self.log(f'{spec.name} finished ({describe_exit(code)}); waiting for the others')
            return
        if crashed and spec.respawn and child.respawns < spec.max_respawns:
            child.respawns += 1
            child.respawn_at = now + spec.respawn_delay
            self.log(f'{spec.name} died: {describe_exit(code)} after {uptime:.1f} s; '
                     f'respawning in {spec.respawn_delay:g} s '
                     f'(respawn {child.respawns}/{spec.max_respawns})')
            child.proc = None
            return
        child.finished = True
        child.proc = None
        if spec.kind == 'recorder' and crashed:
            self._recording_lost(child, code, uptime)
        if crashed and spec.respawn:
            why = f'{describe_exit(code)}, gave up after {spec.max_respawns} respawns'
        else:
            why = describe_exit(code)
        if spec.required:
            self.log(f'error: required {spec.name} died for good ({why}); shutting down')
            self.exit_code = 1
            self._request_stop('required node died')
        else:
            self.log(f'{spec.name} ended ({why})' + ('' if not crashed else '; not restarted'))

    def _recording_lost(self, child, code, uptime):
        """Remember, for the end of the run, what a recorder that did not end cleanly lost."""
        from auv_bringup_scripts.bag.errors import BagError
        from auv_bringup_scripts.bag.reader import BagReader
        out = record_output(child.spec)
        try:
            state = ('is truncated: run auv bag repair ' + out if not BagReader(out).complete
                     else 'is finished but ends there')
        except (BagError, OSError, ValueError) as exc:
            state = f'cannot be read ({exc})'
        self.lost.append(f'recorder died ({describe_exit(code)}) at {uptime:.1f} s; {out} {state}')
        self.exit_code = 1

    def _request_stop(self, reason):
        if self._stop_signal is None:
            self._stop_signal = reason

    def _on_signal(self, signum, _frame):
        self._signals_seen += 1
        if self._stop_signal is None:
            self._stop_signal = signal.Signals(signum).name

    # ------------------------------------------------------------------ main loop

    def run(self):
        """Run until stopped; return the exit code."""
        old = {}
        in_main = threading.current_thread() is threading.main_thread()
        if in_main:
            for sig in (signal.SIGINT, signal.SIGTERM):
                old[sig] = signal.signal(sig, self._on_signal)
        try:
            if self.use_monitor:
                if self.domain_id is not None:
                    os.environ['ROS_DOMAIN_ID'] = str(int(self.domain_id))
                keep = ('ROS_AUTOMATIC_DISCOVERY_RANGE', 'RMW_IMPLEMENTATION')
                os.environ.update({k: v for k, v in isolated_env(self.domain_id).items()
                                   if k in keep})
                from auv_bringup_scripts.nodes.bringup_monitor import BringupMonitor
                self.monitor = BringupMonitor()
            running = self._already_running()
            if running:
                where = f'ROS domain {self.domain_id}' if self.domain_id is not None else \
                    'this ROS domain'
                self.log(f'error: {", ".join(running)} already running in {where} (another auv '
                         'bringup?); starting nothing. Stop it, or use another --ns or '
                         '--domain-id')
                self.exit_code = 1
                return self.exit_code
            self.log(f'starting {len(self.children)} processes'
                     + (f' in ROS domain {self.domain_id}' if self.domain_id is not None else '')
                     + '; Ctrl-C stops them all')
            self._start_all()
            while self._stop_signal is None:
                self._tick(time.monotonic())
                if self._stop_signal is None and all(c.finished for c in self.children):
                    self.log('every process has ended')
                    break
                self._wait(self.poll_period)
            if self._stop_signal in ('SIGINT', 'SIGTERM'):
                self.log(f'{self._stop_signal} received: stopping in reverse order')
        finally:
            self._shutdown()
            if self.monitor is not None:
                self.monitor.close()
            for path in self._carry_files:
                try:
                    os.unlink(path)
                except OSError:
                    pass
            for sig, handler in old.items():
                signal.signal(sig, handler)
        return self.exit_code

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
        wanted = {t.fqn for c in self.children if c.spec.kind != 'recorder'
                  for t in c.spec.targets if t.node_name and t.fqn}
        end = time.monotonic() + self.graph_check_s
        cap = None
        found = set()
        while time.monotonic() < end and self._stop_signal is None and found != wanted:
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

    def _start_all(self):
        for child in self.children:
            if self._stop_signal is not None:
                return
            if not self._start(child):
                self._handle_start_failure(child)
                continue
            if child.spec.kind == 'recorder':
                # let the recorder join the graph before the nodes it records start publishing
                deadline = time.monotonic() + min(5.0, self._timeout_of(child.spec))
                while time.monotonic() < deadline and self._stop_signal is None:
                    self._check_ready(child, time.monotonic())
                    if child.ready or child.proc.poll() is not None:
                        break
                    self._wait(self.poll_period)

    def _wait(self, seconds):
        if self.monitor is not None:
            self.monitor.spin(seconds)
        else:
            time.sleep(seconds)

    def _handle_start_failure(self, child):
        child.finished = True
        if child.spec.required:
            self.exit_code = 1
            self._request_stop('start failure')

    def _tick(self, now):
        for child in self.children:
            if child.proc is not None:
                if child.proc.poll() is not None:
                    self._on_exit(child, now)
                else:
                    self._check_ready(child, now)
            elif child.respawn_at is not None and now >= child.respawn_at:
                if not self._start(child):
                    self._handle_start_failure(child)
            if self._stop_signal is not None:
                return
        if self.monitor is not None:  # stop counting messages nobody waits for any more
            pending = {t.ready_topic_fqn for c in self.children
                       if c.proc is not None and not c.ready
                       for t in c.spec.targets if t.ready_topic_fqn}
            for topic in self.monitor.watched() - pending:
                self.monitor.unwatch(topic)
        if not self.all_ready_reported and all(c.ready or c.finished for c in self.children):
            self.all_ready_reported = True
            slowest = max(now - c.started_at for c in self.children if c.started_at)
            self.log(f'all {len(self.children)} processes ready ({slowest:.1f} s)')

    def _shutdown(self):
        for child in reversed(self.children):
            proc = child.proc
            if proc is None:
                continue
            running = proc.poll() is None
            spec = child.spec
            if spec.kind == 'recorder' and running:
                # A recorder still starting (importing rclpy) would die of SIGINT with a
                # traceback and no file: let it reach the point where it handles signals.
                deadline = time.monotonic() + self._timeout_of(spec)
                while (not child.recording and proc.poll() is None
                       and time.monotonic() < deadline and self._signals_seen < 2):
                    time.sleep(0.05)
            sigint_timeout = spec.stop_timeout if self._signals_seen < 2 else 0.5
            t0 = time.monotonic()
            sent = []
            # a node not ready yet may still be importing: SIGTERM ends it without a traceback
            # (the recorder was waited for above, so it finishes its file on SIGINT)
            code = stop_process(proc, sigint_timeout=sigint_timeout, sigterm_timeout=2.0,
                                on_signal=lambda sig: sent.append(signal.Signals(sig).name),
                                sigint=child.ready or spec.kind == 'recorder')
            if child.pump is not None:
                child.pump.join(timeout=1.0)
            if running:
                escalated = f', needed {" then ".join(sent)}' if len(sent) > 1 else ''
                self.log(f'stopped {spec.name} ({describe_exit(code)}, '
                         f'{time.monotonic() - t0:.1f} s{escalated})')
            child.proc = None
            child.last_code = code
            if spec.kind == 'recorder' and running and code != 0:
                self._recording_lost(child, code, time.monotonic() - child.started_at)
        for text in self.lost:
            self.log(f'error: {text}')
        self.log(f'bringup ended with exit code {self.exit_code}')
