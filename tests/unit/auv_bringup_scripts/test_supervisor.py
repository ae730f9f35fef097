"""
The supervision policy of ``auv bringup`` (:class:`auv_bringup_scripts.launch.supervisor.Supervisor`)
without processes: events with explicit times in, actions out.

The same decisions with real processes over DDS: ``tests/integration/test_bringup.py``,
``test_bringup_faults.py``, ``test_bringup_real.py`` and ``tests/e2e/test_faults.py``.
"""
from collections import deque
import itertools
import textwrap

from auv_bringup_scripts.launch.processes import build_specs, ProcessSpec
from auv_bringup_scripts.yaml_lines import load_yaml_with_lines
from auv_bringup_scripts.launch.supervisor import Exit, InspectBag, Log, Signal, Start, Supervisor
from hypothesis import given, settings, strategies as st
import pytest


VEHICLE = """\
nodes:
  plant: {package: auv_model, executable: plant}
  speed_controller: {package: auv_adrc_controller, executable: speed_controller}
  depth_controller: {package: auv_adrc_controller, executable: depth_controller}
"""


def vehicle_specs(compose, namespace=None):
    """The specs of a three-node vehicle (one container with ``compose``)."""
    data = load_yaml_with_lines(textwrap.dedent(VEHICLE), 'system.yaml')
    return build_specs(data, 'system.yaml', resolver=lambda p, e: [f'/bin/{e}'],
                       share_dir=lambda p: f'/s/{p}', compose=compose, namespace=namespace)


def node(name, **kw):
    kw.setdefault('node_name', name)
    kw.setdefault('required', True)
    return ProcessSpec(name=name, argv=(f'/bin/{name}', '--ros-args'), **kw)


def recorder(out='run.mcap', **kw):
    return ProcessSpec(name='recorder', argv=('/bin/recorder', '-o', out), node_name='recorder',
                       kind='recorder', respawn=False, stop_timeout=10.0, **kw)


class Run:
    """
    A shell by hand: answers Start and InspectBag at once, keeps every action; checks that no
    start is asked for once the run stops.
    """

    def __init__(self, specs, fail_start=(), bag_state='is truncated: run auv bag repair X',
                 **kw):
        self.sup = Supervisor(specs, **kw)
        self.actions = []
        self.t = 0.0
        self.pids = itertools.count(100)
        self.pid = {}
        self.fail_start = set(fail_start)
        self.bag_state = bag_state

    def feed(self, actions):
        new = []
        queue = deque(actions)
        while queue:
            a = queue.popleft()
            new.append(a)
            more = []
            if isinstance(a, Start):
                # carried out when the supervisor's state is past the batch: never stopping
                assert not self.sup.stopping, 'a start decided together with a stop'
                if a.child in self.fail_start:
                    more = self.sup.start_failed(a.child, 'No such file or directory', self.t)
                else:
                    self.pid[a.child] = next(self.pids)
                    more = self.sup.started(a.child, self.pid[a.child], self.t)
            elif isinstance(a, InspectBag):
                more = self.sup.bag_inspected(a.child, self.bag_state)
            queue.extendleft(reversed(more))
        self.actions += new
        return new

    def at(self, t, event, *args, **kw):
        """Event ``event`` (a Supervisor method name) at time ``t``; its actions."""
        self.t = t
        if event in ('begin', 'tick'):
            return self.feed(getattr(self.sup, event)(t, *args, **kw))
        if event == 'ready':
            return self.feed(self.sup.ready(args[0], t, *args[1:]))
        if event == 'stop_requested':
            return self.feed(self.sup.stop_requested(args[0], t))
        return self.feed(getattr(self.sup, event)(*args, t))

    @property
    def lines(self):
        return [a.text for a in self.actions if isinstance(a, Log)]

    def text(self):
        return '\n'.join(self.lines)

    def starts(self, name=None):
        return [a for a in self.actions if isinstance(a, Start) and name in (None, a.child)]

    @property
    def exit_code(self):
        codes = [a.code for a in self.actions if isinstance(a, Exit)]
        assert len(codes) <= 1
        return codes[0] if codes else None


def signals(actions, name=None):
    return [(a.child, a.signal) for a in actions
            if isinstance(a, Signal) and name in (None, a.child)]


def up(specs, **kw):
    """A run whose children all started at t=0 and are ready at t=1."""
    run = Run(specs, **kw)
    run.at(0.0, 'begin')
    for s in specs:
        if run.sup.child(s.name).alive:
            run.at(1.0, 'ready', s.name)
    run.at(1.0, 'tick')
    return run


# ------------------------------------------------------------------ start and readiness

def test_start_in_order_then_all_ready_is_said_once():
    run = Run([node('plant', ready_topic='odom'), node('ctrl')])
    run.at(0.0, 'begin')
    assert [a.child for a in run.starts()] == ['plant', 'ctrl']
    assert run.lines[:3] == ['starting 2 processes; Ctrl-C stops them all',
                             'started plant (pid 100) as /plant',
                             'started ctrl (pid 101) as /ctrl']
    run.at(1.2, 'ready', 'plant')
    assert run.lines[-1] == 'plant ready after 1.2 s (publishing /odom)'
    run.at(1.3, 'tick')
    assert not any('all 2' in x for x in run.lines)
    run.at(1.5, 'ready', 'ctrl')
    run.at(1.5, 'tick')
    run.at(1.6, 'tick')
    assert [x for x in run.lines if x.startswith('all ')] == ['all 2 processes ready (1.5 s)']


def test_without_a_monitor_a_process_is_ready_half_a_second_after_its_start():
    run = Run([node('plant')], observed=False)
    run.at(0.0, 'begin')
    run.at(0.4, 'tick')
    assert not run.sup.child('plant').ready
    run.at(0.5, 'tick')
    assert run.lines[-2:] == ['plant ready after 0.5 s', 'all 1 processes ready (0.5 s)']


def test_the_next_start_waits_for_the_recorder():
    run = Run([recorder(), node('plant')])
    run.at(0.0, 'begin')
    assert [a.child for a in run.starts()] == ['recorder']
    run.at(0.5, 'tick')
    assert [a.child for a in run.starts()] == ['recorder']
    run.at(0.6, 'ready', 'recorder')
    assert [a.child for a in run.starts()] == ['recorder', 'plant']
    # a recorder that never gets ready holds the next start up for 5 s at most
    run = Run([recorder(), node('plant')])
    run.at(0.0, 'begin')
    run.at(4.9, 'tick')
    assert len(run.starts()) == 1
    run.at(5.0, 'tick')
    assert [a.child for a in run.starts()] == ['recorder', 'plant']


def test_ready_timeout_of_a_required_node_ends_the_run_and_says_why():
    specs = [node('silent', ready_topic='actuators/cmd', required=False), node('ghost')]
    run = Run(specs, ready_timeout=8.0)
    run.at(0.0, 'begin')
    run.at(2.0, 'node_seen', 'silent', 'silent')
    run.at(8.0, 'tick')
    assert run.exit_code is None and not signals(run.actions)
    run.at(8.1, 'tick')
    assert ('warning: silent not ready after 8 s: it is on the graph but published nothing on '
            '/actuators/cmd') in run.lines
    assert ('error: ghost not ready after 8 s: /ghost never appeared on the ROS graph; it is '
            'required, shutting down') in run.lines
    # not ready: stopped with SIGTERM (it may still be importing), ghost first (reverse order)
    assert signals(run.actions) == [('ghost', 'SIGTERM')]
    run.at(8.2, 'exited', 'ghost', -15)
    assert signals(run.actions)[-1] == ('silent', 'SIGTERM')
    run.at(8.3, 'exited', 'silent', -15)
    assert run.exit_code == 1 and run.lines[-1] == 'bringup ended with exit code 1'


def test_a_node_ready_in_time_never_times_out():
    run = Run([node('plant', ready_timeout=3.0)])
    run.at(0.0, 'begin')
    run.at(2.9, 'ready', 'plant')
    for t in (3.5, 10.0, 100.0):
        run.at(t, 'tick')
    assert not [x for x in run.lines if 'not ready' in x] and run.exit_code is None


def test_a_container_is_ready_when_all_its_nodes_are():
    (spec,) = vehicle_specs(True)
    run = Run([spec])
    run.at(0.0, 'begin')
    names = [t.name for t in spec.targets]
    for k, name in enumerate(names):
        run.at(1.0 + k, 'ready', spec.name, name)
    assert run.lines[-2:] == [f'{names[-1]} ready after 3.0 s (in {spec.name})',
                              f'{spec.name} ready after 3.0 s (3 nodes)']
    with pytest.raises(ValueError):
        run.sup.ready(spec.name, 4.0, 'no_such_node')


# ------------------------------------------------------------------ exits

def test_a_required_node_that_exits_stops_everything_and_the_summary_names_it():
    run = up([node('plant'), node('ctrl', respawn=False)])
    run.at(4.0, 'exited', 'ctrl', 3)
    assert run.lines[-1] == ('error: required ctrl died for good (exit code 3); shutting down')
    assert signals(run.actions) == [('plant', 'SIGINT')]
    run.at(4.3, 'exited', 'plant', 0)
    assert run.lines[-2:] == ['stopped plant (exit code 0, 0.3 s)',
                              'bringup ended with exit code 1']
    assert run.exit_code == 1


def test_respawn_after_respawn_delay_up_to_max_respawns_then_give_up():
    run = up([node('plant'), node('ctrl', respawn_delay=0.3, max_respawns=2)])
    for k, t, uptime in ((1, 5.0, 5.0), (2, 7.0, 1.7)):
        run.at(t, 'exited', 'ctrl', -9)
        assert run.lines[-1] == (f'ctrl died: killed by SIGKILL (-9) after {uptime} s; '
                                 f'respawning in 0.3 s (respawn {k}/2)')
        run.at(t + 0.29, 'tick')
        assert len(run.starts('ctrl')) == k
        run.at(t + 0.3, 'tick')
        assert len(run.starts('ctrl')) == k + 1
        assert run.lines[-1] == f'respawned ctrl (pid {run.pid["ctrl"]}) as /ctrl'
    t = 9.0
    run.at(t, 'exited', 'ctrl', 3)
    assert run.lines[-1] == ('error: required ctrl died for good (exit code 3, gave up after 2 '
                             'respawns); shutting down')
    run.at(t + 1.0, 'tick')
    assert len(run.starts('ctrl')) == 3
    assert signals(run.actions) == [('plant', 'SIGINT')]


def test_the_died_line_gives_the_uptime_and_the_respawn_count():
    run = up([node('ctrl', respawn_delay=1.5, max_respawns=3)])
    run.at(6.25, 'exited', 'ctrl', -9)
    assert run.lines[-1] == ('ctrl died: killed by SIGKILL (-9) after 6.2 s; respawning in '
                             '1.5 s (respawn 1/3)')


def test_an_optional_node_that_ends_is_not_restarted_and_the_run_goes_on():
    run = up([node('plant'), node('ctrl', required=False, respawn=False)])
    run.at(3.0, 'exited', 'ctrl', -6)
    assert run.lines[-1] == 'ctrl ended (killed by SIGABRT (-6)); not restarted'
    run.at(10.0, 'tick')
    assert run.exit_code is None and not signals(run.actions) and run.sup.phase == 'running'


def test_every_process_ending_on_its_own_ends_the_run_with_0():
    run = up([node('a', required=False, respawn=False)])
    run.at(3.0, 'exited', 'a', 0)
    assert run.lines[-1] == 'a ended (exit code 0)'
    run.at(3.1, 'tick')
    assert run.lines[-2:] == ['every process has ended', 'bringup ended with exit code 0']
    assert run.exit_code == 0


def test_a_respawn_carries_the_setpoint_the_controller_reported_active():
    run = up([node('plant'), node('depth_controller', respawn_delay=0.5)])
    run.at(2.0, 'setpoint_active', '/depth_controller', 10.0)
    run.at(2.0, 'setpoint_active', '/elsewhere', 1.0)
    run.at(3.0, 'exited', 'depth_controller', -9)
    run.at(3.5, 'tick')
    start = run.starts('depth_controller')[-1]
    assert start.setpoints == (('/depth_controller', 10.0),)
    assert run.lines[-2:] == ['depth_controller: respawning with the active setpoint '
                              '/depth_controller 10', 'respawned depth_controller (pid 102) as '
                              '/depth_controller']
    assert run.starts('plant')[0].setpoints == ()   # a first start carries nothing


def test_a_mission_that_ends_ends_the_run_with_its_verdict():
    mission = ProcessSpec(name='mission_player', argv=('/bin/m',), shutdown_on_exit=True,
                          respawn=False, kind='mission')
    for code, exit_code in ((0, 0), (1, 1)):
        run = up([node('plant'), mission], observed=False)
        run.at(5.0, 'exited', 'mission_player', code)
        assert run.lines[-1] == (f'mission_player finished (exit code {code}); ending bringup')
        run.at(5.2, 'exited', 'plant', 0)
        assert run.exit_code == exit_code


# ------------------------------------------------------------------ stopping

def test_ctrl_c_stops_in_reverse_order_with_sigint_then_sigterm_and_sigkill():
    run = up([node('plant'), node('stubborn', stop_timeout=1.0)])
    run.at(10.0, 'stop_requested', 'SIGINT')
    assert run.lines[-1] == 'SIGINT received: stopping in reverse order'
    assert signals(run.actions) == [('stubborn', 'SIGINT')]
    run.at(10.99, 'tick')
    assert signals(run.actions) == [('stubborn', 'SIGINT')]
    run.at(11.0, 'tick')
    assert signals(run.actions)[-1] == ('stubborn', 'SIGTERM')
    run.at(12.99, 'tick')
    run.at(13.0, 'tick')
    assert signals(run.actions)[-1] == ('stubborn', 'SIGKILL')
    assert not signals(run.actions, 'plant')        # one at a time
    run.at(13.1, 'exited', 'stubborn', -9)
    assert run.lines[-1] == ('stopped stubborn (killed by SIGKILL (-9), 3.1 s, needed SIGINT '
                             'then SIGTERM then SIGKILL)')
    assert signals(run.actions)[-1] == ('plant', 'SIGINT')
    run.at(13.5, 'exited', 'plant', 0)
    assert run.lines[-2:] == ['stopped plant (exit code 0, 0.4 s)',
                              'bringup ended with exit code 0']
    assert run.exit_code == 0 and run.sup.done


def test_a_second_ctrl_c_shortens_the_sigint_grace():
    run = up([node('a', stop_timeout=5.0), node('b', stop_timeout=5.0)])
    run.at(10.0, 'stop_requested', 'SIGINT')
    run.at(10.2, 'stop_requested', 'SIGINT')
    run.at(12.0, 'exited', 'b', 0)                 # the grace of b was set before
    run.at(12.0, 'tick')
    run.at(12.5, 'tick')
    assert signals(run.actions, 'a') == [('a', 'SIGINT'), ('a', 'SIGTERM')]


def test_a_recorder_is_given_time_to_start_recording_before_its_sigint():
    run = Run([recorder(), node('plant')])
    run.at(0.0, 'begin')
    run.at(0.1, 'ready', 'recorder')
    run.at(0.2, 'stop_requested', 'SIGINT')
    assert signals(run.actions) == [('plant', 'SIGTERM')]   # not ready yet: SIGTERM
    run.at(0.3, 'exited', 'plant', -15)
    run.at(1.0, 'tick')
    assert not signals(run.actions, 'recorder')     # still importing: it would leave no file
    run.at(1.5, 'recording', 'recorder')
    assert signals(run.actions, 'recorder') == [('recorder', 'SIGINT')]
    run.at(2.0, 'exited', 'recorder', 0)
    assert run.lines[-2] == 'stopped recorder (exit code 0, 0.5 s)' and run.exit_code == 0


def test_a_signal_before_the_start_starts_nothing():
    run = Run([node('plant')])
    run.at(0.0, 'stop_requested', 'SIGINT')
    run.at(0.1, 'begin')
    assert not run.starts() and run.exit_code == 0
    assert run.lines == ['starting 1 processes; Ctrl-C stops them all',
                         'SIGINT received: stopping in reverse order',
                         'bringup ended with exit code 0']


def test_a_signal_while_a_start_is_out_starts_no_more_and_stops_that_one():
    sup = Supervisor([node('plant'), node('ctrl')])
    assert sup.begin(0.0)[-1] == Start('plant')
    assert sup.stop_requested('SIGINT', 0.01) == [
        Log('SIGINT received: stopping in reverse order')]
    assert sup.started('plant', 100, 0.02) == [Log('started plant (pid 100) as /plant'),
                                               Signal('plant', 'SIGTERM')]
    assert sup.exited('plant', -15, 0.1)[-1] == Exit(0)
    # the same when the start fails
    sup = Supervisor([node('plant'), node('ctrl')])
    sup.begin(0.0)
    sup.stop_requested('SIGTERM', 0.01)
    assert sup.start_failed('plant', 'Permission denied', 0.02)[-1] == Exit(0)


def test_nodes_already_on_the_graph_start_nothing():
    run = Run([node('plant'), node('ctrl')], domain_id=42)
    run.at(0.0, 'begin', ['/ctrl', '/plant'])
    assert not run.starts() and run.exit_code == 1
    assert run.lines == ['error: /ctrl, /plant already running in ROS domain 42 (another auv '
                         'bringup?); starting nothing. Stop it, or use another --ns or '
                         '--domain-id', 'bringup ended with exit code 1']


# ------------------------------------------------------------------ recorder loss, start failure

def test_a_recorder_that_dies_mid_run_fails_the_run_naming_what_was_lost():
    run = up([recorder('/tmp/x/run.mcap'), node('plant')],
             bag_state='is truncated: run auv bag repair /tmp/x/run.mcap')
    run.at(4.0, 'exited', 'recorder', -9)
    assert run.lines[-1] == 'recorder ended (killed by SIGKILL (-9)); not restarted'
    assert [a for a in run.actions if isinstance(a, InspectBag)] == [
        InspectBag('recorder', '/tmp/x/run.mcap')]
    run.at(10.0, 'tick')
    assert run.exit_code is None                         # the vehicle goes on
    run.at(20.0, 'stop_requested', 'SIGINT')
    run.at(20.5, 'exited', 'plant', 0)
    assert run.lines[-2:] == ['error: recorder died (killed by SIGKILL (-9)) at 4.0 s; '
                              '/tmp/x/run.mcap is truncated: run auv bag repair /tmp/x/run.mcap',
                              'bringup ended with exit code 1']
    assert run.exit_code == 1


def test_a_recorder_that_fails_its_stop_fails_the_run():
    run = up([recorder(), node('plant')], bag_state='cannot be read (bad magic)')
    run.at(1.5, 'recording', 'recorder')
    run.at(5.0, 'stop_requested', 'SIGINT')
    run.at(5.1, 'exited', 'plant', 0)
    run.at(5.3, 'exited', 'recorder', 1)
    assert run.lines[-3:] == ['stopped recorder (exit code 1, 0.2 s)',
                              'error: recorder died (exit code 1) at 5.3 s; run.mcap cannot be '
                              'read (bad magic)', 'bringup ended with exit code 1']


def test_a_required_process_that_cannot_start_ends_the_run():
    run = Run([node('plant'), node('ctrl'), node('late')], fail_start={'ctrl'})
    run.at(0.0, 'begin')
    assert run.lines[2] == 'cannot start ctrl (/bin/ctrl): No such file or directory'
    assert [a.child for a in run.starts()] == ['plant', 'ctrl']   # nothing after it
    assert signals(run.actions) == [('plant', 'SIGTERM')]
    run.at(0.1, 'exited', 'plant', -15)
    assert run.exit_code == 1


def test_an_optional_process_that_cannot_start_is_skipped():
    run = Run([node('plant'), node('viewer', required=False), node('ctrl')],
              fail_start={'viewer'})
    run.at(0.0, 'begin')
    assert [a.child for a in run.starts()] == ['plant', 'viewer', 'ctrl']
    run.at(1.0, 'ready', 'plant')
    run.at(1.0, 'ready', 'ctrl')
    run.at(1.0, 'tick')
    assert run.lines[-1] == 'all 3 processes ready (1.0 s)' and run.exit_code is None


# ------------------------------------------------------------------ properties

@st.composite
def histories(draw):
    n = draw(st.integers(1, 4))
    specs = [node(f'n{i}', required=draw(st.booleans()), respawn=draw(st.booleans()),
                  max_respawns=draw(st.integers(0, 2)),
                  respawn_delay=draw(st.sampled_from([0.0, 0.3, 1.0])),
                  ready_timeout=draw(st.sampled_from([2.0, 30.0])),
                  stop_timeout=draw(st.sampled_from([0.5, 5.0])))
             for i in range(n)]
    if draw(st.booleans()):
        specs.insert(0, recorder())
    kinds = st.sampled_from(['tick'] * 4 + ['exit'] * 4 + ['ready', 'seen', 'signal',
                                                           'recording'])
    events = draw(st.lists(st.tuples(kinds, st.integers(0, 4), st.sampled_from([0, 1, -9, -15]),
                                     st.floats(0.0, 3.0)), max_size=60))
    stubborn = draw(st.lists(st.sampled_from(['SIGINT', 'SIGTERM', 'SIGKILL']), min_size=5,
                             max_size=5))
    fail_start = draw(st.sets(st.sampled_from([s.name for s in specs])))
    return specs, events, stubborn, fail_start


@settings(max_examples=200, deadline=None)
@given(histories())
def test_any_history_respects_max_respawns_and_a_stop_stops_every_child(history):
    specs, events, stubborn, fail_start = history
    run = Run(specs, fail_start=fail_start)
    alive = set()
    order = ['SIGINT', 'SIGTERM', 'SIGKILL']
    t = 0.0

    def world(actions):
        """Children start, and exit on the first signal they do not ignore (SIGKILL: always)."""
        queue = deque(actions)
        while queue:
            a = queue.popleft()
            if isinstance(a, Start) and a.child not in run.fail_start:
                alive.add(a.child)
            elif isinstance(a, Signal) and a.child in alive:
                i = [s.name for s in specs].index(a.child)
                if order.index(a.signal) >= order.index(stubborn[i % 5]):
                    alive.discard(a.child)
                    queue.extend(run.at(t, 'exited', a.child, -order.index(a.signal) - 2))

    world(run.at(t, 'begin'))
    for kind, k, code, dt in events:
        t += dt
        name = specs[k % len(specs)].name
        if kind == 'tick':
            world(run.at(t, 'tick'))
        elif kind == 'exit' and name in alive:
            alive.discard(name)
            world(run.at(t, 'exited', name, code))
        elif kind == 'ready' and name in alive:
            world(run.at(t, 'ready', name))
        elif kind == 'seen':
            world(run.at(t, 'node_seen', name, name))
        elif kind == 'recording':
            world(run.at(t, 'recording', name))
        elif kind == 'signal':
            world(run.at(t, 'stop_requested', 'SIGINT'))
    world(run.at(t, 'stop_requested', 'SIGTERM'))
    for _ in range(200):
        if run.sup.done:
            break
        t += 0.5
        world(run.at(t, 'tick'))
    assert run.sup.done and run.exit_code is not None, run.text()
    assert not alive, (alive, run.text())
    for s in specs:
        assert len(run.starts(s.name)) <= 1 + (s.max_respawns if s.respawn else 0)
    assert isinstance(run.actions[-1], Exit)   # nothing after the exit
