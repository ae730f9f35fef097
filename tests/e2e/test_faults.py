"""Fault tests of issue 8 (item 2) under ``auv bringup`` with the real plant and ADRC controllers.

What is *not* repeated here because the integration suite already proves it:

* kill -9 of a controller during a dive: bringup respawns it and the depth error stays < 1 m
  (``tests/integration/test_bringup_real.py::test_default_bringup_dives_to_10_m_and_survives_a_
  killed_controller``; the respawn bookkeeping is also in ``test_bringup.py``);
* the plant stopped *outside* bringup (SIGINT): every controller in failsafe within
  ``state_timeout`` + 0.3 s, neutral commands, recovery on a new plant
  (``tests/integration/test_nodes.py::test_failsafe_when_plant_dies_and_recovery``).

What this file adds:

* kill -9 of the **recorder** under bringup during a dive: bringup goes on (the recorder is optional
  and not respawned, so nothing overwrites the file), ``auv bag info`` reads the file and reports it
  TRUNCATED with the topics that were recorded, ``auv bag repair`` finishes it; at the end bringup
  repeats what was lost and exits 1;
* kill -9 of the **plant** under bringup during a dive: every controller reports ERROR within
  ``state_timeout`` + 0.2 s of the kill (the tighter bound of the issue, from the controllers' own
  stamps), commands neutral until the respawned plant's first state (told apart by its stamps),
  then all three are OK again;
* a **stall of a controller at 2x sim time** (SIGSTOP 0.6 s): the plant waits for it (no gap);
  with that pacing off, the gap is logged, reported ERROR and resumed from the applied value (or,
  when the frozen queues kept the stall's states no more than state_timeout apart, they are taken
  late, with no gap and no reset);
* **SIGSTOP** of the depth controller for 2 s, then SIGCONT: the plant neutralises exactly its joint
  (``stale_joints`` = ``stern_plane``, the fin reaches 0), the other loops are unaffected, the
  controller resumes without a fin step the actuator could not follow, and the vehicle stays in a
  +-2 m band around the depth setpoint;
* a **stall of the real-time plant** itself (SIGSTOP 0.5 s, then 1.5 s): its model time keeps
  pace with the wall clock of its stamps (the missed periods are integrated, at most 1 s of them;
  the rest is skipped and reported).
"""
import math
import re
import os
import signal
import time

from diagnostic_msgs.msg import DiagnosticArray
from nav_msgs.msg import Odometry
import numpy as np
import pytest
from sensor_msgs.msg import JointState

from auv_msgs_py import convert, qos, topics
from tests.e2e.util import AUV, child_pid, CONTROLLERS, diag_values, first_fault, \
    joint_series, resets, run_cli, STOP_S, wait_for, wait_until
from tests.support.modes import per_node
from tests.support.probe import Probe

pytestmark = [pytest.mark.ros, pytest.mark.slow]

STATE_TIMEOUT = 0.5      #: controllers' default ``state_timeout`` [s]
CMD_TIMEOUT = 0.5        #: plant's default ``cmd_timeout`` [s]
FIN_RATE_MAX = 0.5       #: REMUS fin servo rate limit [rad/s] (Remus100Params.fin_rate_max)


def ground_truth_depths(probe, since=None):
    return [(t, convert.parse_odometry(m).depth) for t, m in probe.received(topics.ODOM_GROUND_TRUTH)
            if since is None or t >= since]


#: Every process here, the probe too, sends its data over UDP loopback with the project's profile
#: (auv_msgs_py.transport; tests/e2e/test_transport.py checks that none has a shared-memory port).
#: FASTDDS_BUILTIN_TRANSPORTS=UDPv4, set here until 2026-12-17, never took effect: under
#: ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST rmw_fastrtps (Jazzy) sets the transports itself.
def start_probe(ros_domain, setpoints, deep=False):
    probe = Probe(ros_domain)
    probe.subscribe(topics.DIAGNOSTICS, DiagnosticArray)
    probe.subscribe(topics.ODOM_GROUND_TRUTH, Odometry)
    # deep queues when the probe must not drop a sample it compares (a loaded machine lets its
    # executor fall behind; timing is then taken from the senders' stamps, not receipt times)
    spec = qos.QosSpec('reliable', 'volatile', 1000) if deep else None
    probe.subscribe(topics.ACTUATORS_CMD, JointState, spec=spec)
    probe.subscribe(topics.ACTUATORS_STATE, JointState, spec=spec)
    for kind, v in setpoints.items():  # latched: controllers that start later still get them
        probe.publish_setpoint(kind, v)
    return probe


@per_node
def test_kill_9_recorder_then_plant_during_a_dive(procs, ros_domain, tmp_path):
    # deep queues: the respawned plant is found by its first actuators/state, which must not be
    # dropped by a probe that falls behind
    probe = start_probe(ros_domain, {'speed': 1.5, 'depth': 5.0, 'heading': 0.0}, deep=True)
    out = tmp_path / 'run.mcap'
    try:
        procs.start('bringup', [AUV, 'bringup', '--record', str(out),
                                '--set', 'plant.initial_speed:=1.5'])
        wait_for(procs, 'bringup', r'all 5 processes ready', timeout=90)
        assert probe.wait_for(lambda: any(z > 0.3 for _, z in ground_truth_depths(probe)), 30), \
            'the vehicle does not dive'
        env = procs.env()

        def info():
            code, text = run_cli([AUV, 'bag', 'info', str(out)], env)
            counts = {}
            for line in text.splitlines():
                if 'Topic: ' in line:
                    name = line.split('Topic: ')[1].split('|')[0].strip()
                    counts[name] = int(line.split('Count:')[1].split('|')[0])
            return code, text, counts

        # the recorder closes a chunk every second: wait until some are on disk (read back)
        assert wait_until(lambda: (lambda c: c.get('/odom', 0) > 50
                                   and c.get('/actuators/cmd', 0) > 50)(info()[2]), 60), info()

        # -- recorder: kill -9 leaves a readable, truncated file; the vehicle goes on ---------
        rec = child_pid(procs, 'bringup', 'recorder')
        os.kill(rec, signal.SIGKILL)
        wait_for(procs, 'bringup', r'recorder ended \(killed by SIGKILL \(-9\)\); not restarted')
        code, text, counts = info()
        assert code == 1, text
        assert 'Status:            TRUNCATED' in text and 'is truncated' in text, text
        assert 'auv bag repair' in text and 'Traceback' not in text, text
        assert counts.get('/odom', 0) > 50 and counts.get('/actuators/cmd', 0) > 50, counts
        fixed = tmp_path / 'fixed.mcap'
        code, text = run_cli([AUV, 'bag', 'repair', str(out), '-o', str(fixed)], env)
        assert code == 0, text
        code, text = run_cli([AUV, 'bag', 'info', str(fixed)], env)
        assert code == 0 and 'Status:            complete' in text, text
        assert procs.procs['bringup'].poll() is None, 'bringup ended with the optional recorder'

        # -- plant: kill -9 -> every controller in failsafe within state_timeout + 0.2 s --------
        n_before = len(ground_truth_depths(probe))
        assert probe.wait_for(lambda: len(ground_truth_depths(probe)) > n_before + 20, 5)
        plant = child_pid(procs, 'bringup', 'plant')
        w_kill, m_kill = time.time_ns(), time.monotonic()
        os.kill(plant, signal.SIGKILL)
        # latency = the controller's own stamp of its ERROR status (real time: the system clock)
        # minus the receipt of the last odom it took (reported with the status), so neither a
        # probe nor a controller that falls behind on a loaded machine decides the verdict: a
        # controller still draining odom queued before the kill counts from the last one it took
        latency, lag = {}, {}
        for c in CONTROLLERS:
            got = probe.wait_for(lambda c=c: [
                (convert.stamp_to_ns(arr.header.stamp),
                 {kv.key: kv.value for kv in arr.status[0].values}['last_odom_received'])
                for _, arr in probe.received(topics.DIAGNOSTICS)
                if arr.status[0].name == f'/{c}' and arr.status[0].level == convert.DIAG_ERROR
                and convert.stamp_to_ns(arr.header.stamp) > w_kill], 10)
            assert got, f'{c} reported no ERROR after the plant was killed'
            error_ns, last_odom_s = got[0][0], float(got[0][1])
            latency[c] = error_ns * 1e-9 - last_odom_s
            lag[c] = last_odom_s - w_kill * 1e-9    # odom the controller took after the kill
        print('failsafe latency after the last odom [s]:',
              {c: round(v, 3) for c, v in latency.items()},
              '; last odom taken after the kill [s]:', {c: round(v, 3) for c, v in lag.items()})
        if not all(STATE_TIMEOUT <= v <= STATE_TIMEOUT + 0.2 for v in latency.values()):
            # seen in 2 of 7 busy-core CI runs: all three controllers late together by 1.02-1.03 s
            # or 2.03 s. What the probe received after the kill (s after it, its clock) tells a
            # stalled sender from a stalled probe: commands (failsafe ones) and statuses by node.
            heard = {}
            for joint in ('propeller', 'stern_plane', 'rudder'):
                got = [(round(t - m_kill, 3), v) for t, _, v in
                       joint_series(probe, topics.ACTUATORS_CMD, joint) if t >= m_kill]
                heard[joint] = {'last loop command': max((t for t, v in got if v != 0.0),
                                                         default=None),
                                'first failsafe ones': [t for t, v in got if v == 0.0][:3]}
            for t, arr in probe.received(topics.DIAGNOSTICS):
                if t >= m_kill:
                    heard.setdefault(arr.status[0].name, []).append(
                        (round(t - m_kill, 3), arr.status[0].level))
            pytest.fail(f'failsafe latency {latency} not within [{STATE_TIMEOUT}, '
                        f'{STATE_TIMEOUT + 0.2}] s; received after the kill: {heard}')
        wait_for(procs, 'bringup', r'plant died: killed by SIGKILL \(-9\)')
        wait_for(procs, 'bringup', r'respawned plant \(pid \d+\)')
        # The respawned plant is told apart by its stamps (real time: its clock), not by when it
        # is assumed to be up: every state of the killed plant is stamped before the kill.
        # (actuators/state carries the stamp of every state, like odom, on a deep queue)
        new = probe.wait_for(lambda: [(t, convert.stamp_to_ns(m.header.stamp)) for t, m in
                                      probe.received(topics.ACTUATORS_STATE)
                                      if convert.stamp_to_ns(m.header.stamp) > w_kill], 40)
        assert new, 'the respawned plant never published'
        first_new = min(st for _, st in new)
        # controllers are OK again once the respawned plant publishes (their own stamps)
        for c in CONTROLLERS:
            assert probe.wait_for(lambda c=c: [
                arr for _, arr in probe.received(topics.DIAGNOSTICS)
                if arr.status[0].name == f'/{c}' and arr.status[0].level == convert.DIAG_OK
                and convert.stamp_to_ns(arr.header.stamp) > first_new], 20), c
        # Between the kill and the new plant every loop commanded neutral. A loop command carries
        # the stamp of the odom it answers -- the killed plant's are all before the kill, so any
        # command stamped after it is either a failsafe one (exactly 0, the controller's clock)
        # or answers the new plant. Per joint, in arrival order (one publisher each), the
        # commands stamped after the kill must start with failsafe zeros; the first non-zero
        # one is the loop resuming on the new plant's state. No assumed respawn time.
        for joint in ('stern_plane', 'rudder', 'propeller'):
            after = [(st, v) for _, st, v in joint_series(probe, topics.ACTUATORS_CMD, joint)
                     if st > w_kill]
            k = next((i for i, (_, v) in enumerate(after) if v != 0.0), len(after))
            resumed = after[k][0] if k < len(after) else None
            print(f'{joint}: {k} failsafe commands, then the loop on the new plant '
                  f'({(resumed - w_kill) * 1e-9 if resumed else float("nan"):.2f} s after the '
                  'kill)')
            # failsafe before anything else (unless a new plant answered within state_timeout)
            assert k >= 1 or after[0][0] - w_kill < STATE_TIMEOUT * 1e9, (joint, after[:5])
        assert procs.procs['bringup'].poll() is None
    finally:
        probe.close()
    # the recorder's death is repeated at the end and makes the run fail: its file is cut short
    assert procs.stop('bringup', sigint_timeout=STOP_S) == 1, procs.log('bringup')[-3000:]
    assert re.search(r'error: recorder died \(killed by SIGKILL \(-9\)\) at [\d.]+ s; .*run\.mcap '
                     r'is truncated: run auv bag repair', procs.log('bringup'))


def start_trimmed_vehicle(procs, probe, setpoint, extra=(), processes=4):
    """``auv bringup`` (and ``extra``) of a vehicle started at ``setpoint`` m and 1.5 m/s,
    at 50 Hz (half what the in-test probe must keep up with: it compares every command); returns
    once the depth loop has trimmed the buoyant vehicle there (5 s of its commands)."""
    procs.start('bringup', [AUV, 'bringup', *extra, '--set', 'plant.initial_speed:=1.5',
                            '--set', f'plant.initial_depth:={setpoint}',
                            '--set', 'plant.publish_rate:=50.0'])
    wait_for(procs, 'bringup', rf'all {processes} processes ready', timeout=90)
    assert probe.wait_for(lambda: len(joint_series(probe, topics.ACTUATORS_CMD,
                                                   'stern_plane')) > 250, 60)


@per_node
def test_sigstop_depth_controller_for_2_s(procs, ros_domain):
    setpoint = 3.0
    probe = start_probe(ros_domain, {'speed': 1.5, 'depth': setpoint, 'heading': 0.0}, deep=True)
    pid = None
    try:
        start_trimmed_vehicle(procs, probe, setpoint)
        pid = child_pid(procs, 'bringup', 'depth_controller')
        t_stop, w_stop = time.monotonic(), time.time_ns()
        os.kill(pid, signal.SIGSTOP)
        time.sleep(2.0)
        t_cont, w_cont = time.monotonic(), time.time_ns()
        os.kill(pid, signal.SIGCONT)
        pid = None
        # the aftermath: the controller's own OK after the resume, and 6 s of the vehicle (50 Hz)
        assert probe.wait_for(lambda: [
            arr for _, arr in probe.received(topics.DIAGNOSTICS)
            if arr.status[0].name == '/depth_controller' and arr.status[0].level == convert.DIAG_OK
            and convert.stamp_to_ns(arr.header.stamp) > w_cont + 500_000_000], 30)
        assert probe.wait_for(lambda: sum(
            1 for _, m in probe.received(topics.ODOM_GROUND_TRUTH)
            if convert.stamp_to_ns(m.header.stamp) > w_cont) > 300, 60)
        assert procs.procs['bringup'].poll() is None
        assert 'depth_controller died' not in procs.log('bringup')
    finally:
        if pid is not None:
            os.kill(pid, signal.SIGCONT)
        probe.close()
    # Windows use the plant's stamps (real time: the system clock), not the probe's receipt
    # times, which lag on a loaded machine.
    fin = joint_series(probe, topics.ACTUATORS_STATE, 'stern_plane')
    before = [v for _, st, v in fin if w_stop - 2e9 < st < w_stop]
    assert before, 'no actuator state before the stop'
    # 1. the plant neutralised the stern plane: after cmd_timeout the servo travels at
    #    fin_rate_max down to ~0.05 rad (where |angle| / T_delta < the rate limit), then decays
    #    with T_delta = 0.1 s to < 1e-3 rad (0.1 * ln(50) = 0.39 s); 0.2 s margin
    trim = max(abs(v) for v in before)
    settle = (CMD_TIMEOUT + max(0.0, trim - 0.05) / FIN_RATE_MAX
              + 0.1 * math.log(max(trim, 0.05) / 1e-3) + 0.2)
    settled = [v for _, st, v in fin if w_stop + settle * 1e9 < st < w_cont]
    # (sample counts are kept low: an overloaded machine makes the in-test probe miss samples)
    assert len(settled) >= 3 and max(abs(v) for v in settled) < 1e-3, (trim, settle, settled[:5])
    # ... and reported exactly that joint stale (the other loops kept commanding)
    stale = []
    for _, arr in probe.received(topics.DIAGNOSTICS):
        st = arr.status[0]
        if st.name == '/plant' and \
                w_stop + (CMD_TIMEOUT + 0.1) * 1e9 < convert.stamp_to_ns(arr.header.stamp) < w_cont:
            stale.append({kv.key: kv.value for kv in st.values}.get('stale_joints'))
    assert 'stern_plane' in stale, stale
    assert set(stale) <= {'stern_plane'}, stale
    # 2. resume without a jump. The plant applies commands in arrival order; between two of them
    #    the fin servo can travel at most fin_rate_max * dt (dt = the stamp difference of the
    #    states they answer, at least one 10 ms period). A loop that resumed on its stale internal
    #    state (2 s of integration in one step) would step by up to 2 * 0.237 rad; the bound here is
    #    what the actuator itself can follow. The first command after the resume must also start
    #    at the fin's angle the plant applied at the state it answers: the state the loop resumes
    #    at can be one the frozen process's queues kept from the stall (busy-core CI on 00ed3ad:
    #    a state 1 s before the SIGCONT, applied -0.5 mrad, where the fin was neutral by the
    #    SIGCONT), and the reset takes the value of its own state, as in the state-gap test.
    cmds = [(s, v) for t, s, v in joint_series(probe, topics.ACTUATORS_CMD, 'stern_plane')
            if s > w_stop]  # in arrival order; the paused controller sent nothing stamped later
    assert len(cmds) > 30, len(cmds)
    fin_at_resume = [v for _, st, v in fin if st < w_cont][-1]
    first_stamp, first_loop = next((s, v) for s, v in cmds if v != 0.0)
    # the value the plant applied at the state the first loop command answers (or, if the probe
    # missed that one, at the newest step before it)
    fin_then = [v for _, st, v in sorted(fin, key=lambda x: x[1]) if st <= first_stamp][-1]
    steps = [(abs(v1 - v0), max(abs(s1 - s0), 10_000_000) * 1e-9) for (s0, v0), (s1, v1)
             in zip(cmds, cmds[1:])]
    worst = max(d - FIN_RATE_MAX * dt for d, dt in steps)
    print(f'SIGSTOP: fin at resume {fin_at_resume:.4f} rad, at the state the first loop command '
          f'answers ({(first_stamp - w_cont) * 1e-6:+.0f} ms) {fin_then:.4f} rad, that command '
          f'{first_loop:.4f} '
          f'rad, largest step {max(d for d, _ in steps):.4f} rad, worst excess over the rate '
          f'limit {worst:.2e} rad')
    # After the gap the loop is reset to the measured state with the fin applied at that state
    # and its first step uses nominal_dt = 0.01 s, so the first command is within
    # fin_rate_max * 0.01 = 5 mrad of that fin; a loop resuming on its 2 s old internal state
    # (dt = 2 s) could command up to u_max = 0.237 rad at once.
    odom = sorted(convert.stamp_to_ns(m.header.stamp) for _, m in
                  probe.received(topics.ODOM_GROUND_TRUTH))
    around = [round((s - w_cont) * 1e-6) for s in odom if w_cont - 4e8 < s < w_cont + 2e8]
    trace = [(round((s - w_cont) * 1e-6, 1), round(v, 4)) for s, v in cmds[:25]]
    assert abs(first_loop - fin_then) <= FIN_RATE_MAX * 0.01 + 1e-4, \
        (first_loop, fin_then, fin_at_resume, 'commands (ms after SIGCONT, rad):', trace,
         'odom stamps around SIGCONT (ms):', around)
    assert worst <= 1e-6, 'a stern-plane step faster than the servo can follow'
    # the controller is tracking again (its own OK status, stamped after the resume)
    levels = [arr.status[0].level for _, arr in probe.received(topics.DIAGNOSTICS)
              if arr.status[0].name == '/depth_controller'
              and convert.stamp_to_ns(arr.header.stamp) > w_cont + 500_000_000]
    assert convert.DIAG_OK in levels, levels
    # 3. the vehicle stayed in a +-2 m band around the setpoint (and is back near it)
    z = np.array([d for _, d in ground_truth_depths(probe, t_stop - 1.0)])
    print(f'SIGSTOP: depth {z.min():.2f}..{z.max():.2f} m around {setpoint} m')
    assert np.max(np.abs(z - setpoint)) < 2.0
    assert procs.stop('bringup', sigint_timeout=STOP_S) == 0


def stall_speed_controller_at_2x(procs, ros_domain, stall, extra=()):
    """``auv bringup --sim-time`` at real_time_factor 2 cruising at 1.5 m/s; the speed controller
    is frozen (SIGSTOP) for ``stall`` wall seconds -- what a loaded machine does to a process --
    (or, ``'sim'``, until the plant is 2 * state_timeout of simulated time further), then
    resumed. Returns (probe (closed), bringup log, median propeller command before, number
    of propeller commands the probe had received before the stall)."""
    probe = start_probe(ros_domain, {'speed': 1.5, 'depth': 1.0, 'heading': 0.0}, deep=True)
    pid = None
    try:
        procs.start('bringup', [AUV, 'bringup', '--sim-time',
                                '--set', 'plant.real_time_factor:=2.0',
                                '--set', 'plant.initial_speed:=1.5', *extra])
        wait_for(procs, 'bringup', r'all 4 processes ready', timeout=90)
        cruising = probe.wait_for(lambda: len([v for _, _, v in joint_series(
            probe, topics.ACTUATORS_CMD, 'propeller') if v > 100.0]) > 200, 60)
        assert cruising, 'the speed loop never drove the propeller up'
        pid = child_pid(procs, 'bringup', 'speed_controller')
        before = [v for _, _, v in joint_series(probe, topics.ACTUATORS_CMD, 'propeller')]
        os.kill(pid, signal.SIGSTOP)
        if stall == 'sim':
            # frozen until the plant has run 2 * state_timeout of simulated time past the last
            # command (its stamps): how long that takes in wall time depends on the machine.
            # The last command is the newest once the probe has drained what was sent before
            # the stop (no new one for 0.5 s): a probe lagging on a loaded machine otherwise
            # names an older one and the stall ends too early to be a gap (seen once)
            def n_cmds():
                return len(joint_series(probe, topics.ACTUATORS_CMD, 'propeller'))
            counts = [n_cmds()]
            while len(counts) < 100 and not (len(counts) > 10 and counts[-1] == counts[-11]):
                time.sleep(0.05)
                counts.append(n_cmds())
            # what came before the stall is what the drained probe holds, not the count at the
            # SIGSTOP: the resume checks tell the commands after the gap apart by it (a probe
            # 2.5 s of sim time behind once made a start-up command the "first after the gap")
            drained = joint_series(probe, topics.ACTUATORS_CMD, 'propeller')
            before = [v for _, _, v in drained]
            last = max(st for _, st, _ in drained)
            assert probe.wait_for(lambda: any(
                convert.stamp_to_ns(m.header.stamp) > last + 2 * STATE_TIMEOUT * 1e9
                for _, m in probe.received(topics.ODOM_GROUND_TRUTH)[-5:]), 30)
        else:
            time.sleep(stall)
        os.kill(pid, signal.SIGCONT)
        pid = None
        n = len(joint_series(probe, topics.ACTUATORS_CMD, 'propeller'))
        assert probe.wait_for(lambda: len(joint_series(
            probe, topics.ACTUATORS_CMD, 'propeller')) > n + 300, 30), 'no commands after SIGCONT'
        # Those can all be the backlog the frozen process drains, answered before it reaches
        # the state that reveals the gap (seen once in CI: the log said "state gap", no status
        # the probe heard did). So wait until it has caught up -- it answers a state at least as
        # new as the plant's newest now -- and for a status of its own after that: every
        # report of the stall (log line, ERROR status, state_gaps count) has then been made.
        newest = max(convert.stamp_to_ns(m.header.stamp)
                     for _, m in probe.received(topics.ODOM_GROUND_TRUTH)[-5:])
        assert probe.wait_for(lambda: any(st >= newest for _, st, _ in joint_series(
            probe, topics.ACTUATORS_CMD, 'propeller')[-20:]), 30), \
            'the speed controller never caught up with the plant after SIGCONT'
        k = len(diag_values(probe, '/speed_controller'))
        assert probe.wait_for(lambda: len(diag_values(probe, '/speed_controller')) > k, 10), \
            'no /diagnostics status from the speed controller after it caught up'
        assert procs.procs['bringup'].poll() is None
    finally:
        if pid is not None:
            os.kill(pid, signal.SIGCONT)
        probe.close()
    assert procs.stop('bringup', sigint_timeout=STOP_S) == 0
    return probe, procs.log('bringup'), float(np.median(before[-100:])), len(before)


@per_node
def test_a_controller_stall_at_2x_sim_time_pauses_the_simulation(procs, ros_domain):
    """The cause of the demo's silent propeller drop (159.7 -> 0.25 rad/s for 0.6 s): at
    real_time_factor 2 a wall-clock stall of a controller lasts twice as long in the simulated
    time its state_timeout (and the plant's cmd_timeout) are measured in. The plant now waits for
    a controller more than max_lead behind, so the loop neither fails safe nor loses its
    command."""
    probe, log, cruise, n = stall_speed_controller_at_2x(procs, ros_domain, stall=0.6)
    assert 'state gap' not in log and 'FAILSAFE' not in log, log[-3000:]
    low = min(v for _, _, v in joint_series(probe, topics.ACTUATORS_CMD, 'propeller')[n:])
    print(f'2x stall: cruise command {cruise:.1f} rad/s, lowest afterwards {low:.1f} rad/s')
    assert low > 0.8 * cruise, (low, cruise)
    errors = [m for _, lv, m, _ in diag_values(probe, '/speed_controller')
              if lv == convert.DIAG_ERROR and 'no odom yet' not in m]
    assert not errors, errors
    # the plant's statuses from the stall on (its simulated time): at start-up, before the
    # controllers' first commands, every joint is stale, and a loaded machine shows that
    cmds = joint_series(probe, topics.ACTUATORS_CMD, 'propeller')
    t_stall = cmds[n - 1][1] * 1e-9
    stale = [v.get('stale_joints') for _, _, _, v in diag_values(probe, '/plant')
             if float(v.get('t_sim_s', 0.0)) >= t_stall]
    assert len(stale) >= 2, stale
    assert not any('propeller' in (s or '') for s in stale), stale


#: [rad/s] how far the speed loop's first command after a reset may be from the applied shaft
#: speed it starts from, when 5 % of that speed is less: one step of the loop towards 1.5 m/s
FIRST_STEP = 3.0


@per_node
def test_a_state_gap_is_loud_and_resumes_from_the_applied_value(procs, ros_domain):
    """With the plant's pacing off (max_lead 0) the stall is a real gap of > state_timeout in
    simulated time (it lasts until the plant's stamps say so). Whichever finds it first -- the
    watchdog (FAILSAFE) or, in sim time usually, on_state (``state gap``: the watchdog cannot run
    before the /clock that reveals the gap, or the frozen queue held only the newest states) --
    it is logged and reported ERROR on /diagnostics, and the loop resumes from the propeller
    speed the plant applies, not from zero as it silently did. Unless the frozen process's
    queues kept the stall's states: then the controller takes them all, late, none more than
    state_timeout after the one before. It has no gap to report and must not reset; the plant's
    timeout of its command shows in the shaft speed the plant reports."""
    probe, log, cruise, n = stall_speed_controller_at_2x(procs, ros_domain, stall='sim',
                                                         extra=('--set', 'plant.max_lead:=0.0'))
    found = first_fault(log, 'speed_controller')  # (CI: a depth_controller gap taken for it)
    cmds = [(s, v) for _, s, v in joint_series(probe, topics.ACTUATORS_CMD, 'propeller')]
    last_before = max(st for st, _ in cmds[:n])
    # the stamps of the states the controller answered, from its last command before the stall
    answered = [st * 1e-9 for st, _ in cmds[max(n - 1, 0):]]
    widest = max((b - a for a, b in zip(answered, answered[1:])), default=0.0)
    applied = {s: v for _, s, v in joint_series(probe, topics.ACTUATORS_STATE, 'propeller')}
    if not found and widest <= STATE_TIMEOUT:
        # The frozen process's queues held enough of the stall's states that the controller,
        # resumed, answered them all in order and late, never more than state_timeout apart (CI
        # on 66251ee: 369 states, at most 0.380 s apart). It had no gap to report and must not
        # reset. The plant, which did not wait, timed its late command out: the shaft it
        # reports ran down during the stall.
        taken = resets(log, 'speed_controller')
        assert all(t * 1e9 <= last_before for t, _ in taken), taken
        assert all(v != 0.0 for _, v in cmds[n:]), 'failsafe commands without a failsafe'
        during = [applied[s] for s in sorted(applied)
                  if last_before <= s <= last_before + 2 * STATE_TIMEOUT * 1e9]
        # (a shaft still spinning up to the command would only rise)
        assert during and min(during) < 0.9 * during[0], (during[0], during[-5:])
        print(f'no gap in the stream the speed controller took ({len(answered)} states, at most '
              f'{widest:.3f} s apart): answered late, no reset; the plant timed the command '
              f'out (shaft {during[0]:.1f} -> {min(during):.1f} rad/s)')
        return
    if not found:  # a gap in what the controller took, and nothing said: the bug of issue 11
        pytest.fail(f'no gap reported; the states the speed controller answered from its last '
                    f'command before the stall on ({len(answered)}, {answered[0]:.3f} -> '
                    f'{answered[-1]:.3f} s) are up to {widest:.3f} s apart; its lines:\n'
                    + '\n'.join(x for x in log.splitlines() if '[speed_controller]' in x))
    errors = [m for _, lv, m, _ in diag_values(probe, '/speed_controller')
              if lv == convert.DIAG_ERROR and ('state gap' in m or 'odom older' in m)]
    assert errors, diag_values(probe, '/speed_controller')[-5:]
    if found.group(1).startswith('state gap'):
        gaps = [int(v.get('state_gaps', 0)) for _, _, _, v in
                diag_values(probe, '/speed_controller')]
        assert max(gaps) >= 1, gaps
    own = [ln for ln in log.splitlines() if 'speed_controller' in ln and (
        'gap' in ln or 'FAILSAFE' in ln or 'in control' in ln or 'fresh odom' in ln)]
    # The first loop command after the gap (failsafe commands are exactly 0), judged against what
    # the plant applied at the state it answers, is the one answering the state the controller
    # says it took control back at (its first reset after the stall), not the first command
    # stamped state_timeout after its last one before the stall: a gap in receipt time (it drained
    # the stall's states, then its clock's backlog moved its clock on) resets at a state only
    # 10 ms after the last one taken (busy-core CI on dc0ccd3: last command before the stall
    # 5.390 s, reset at 5.830 s from 147.3 rad/s; the first command stamped after 5.890 s
    # answered 6.350 s, the loop saturated at 159.7 while the plant's shaft had run down to 94.5)
    after_stall = [(t, v) for t, v in resets(log, 'speed_controller') if t * 1e9 > last_before]
    assert after_stall, ('the controller logged no reset after the stall', own[-8:])
    took_back = after_stall[0][0] * 1e9 - 1e6  # (the log gives the stamp to the millisecond)
    i = next(i for i in range(n, len(cmds)) if cmds[i][0] >= took_back and cmds[i][1] != 0.0)
    stamp, first = cmds[i]
    after = cmds[i:i + 100]
    # the drained backlog can hold more than one gap (the frozen queue kept only some states):
    # each resets the loop, from the shaft speed the plant applied at that step, which falls
    # while the plant's command has timed out. So each command is judged against what the plant
    # applied at the state it answers, not against the first resume's value (seen in CI: three
    # resets at 57.4, 49.9 and 25.3 rad/s, each exact)
    ratios = [(v / applied[s], s, v) for s, v in after if applied.get(s, 0.0) > 1.0]
    low = min(ratios) if ratios else (float('nan'), stamp, float('nan'))
    print(f'{found.group(1)}: cruise {cruise:.1f}, applied at resume {applied[stamp]:.1f}, '
          f'first command {first:.1f}, lowest command / applied in the next 100 {low[0]:.2f}')
    # On a failure say what happened, not only that it did: each command of the second after the
    # resume with its stamp, the value the plant applied at that step and the surge speed, and
    # the speed controller's own lines about the gap (two failures seen, one of each check).
    surge = {convert.stamp_to_ns(m.header.stamp): m.twist.twist.linear.x
             for _, m in probe.received(topics.ODOM_GROUND_TRUTH)}
    nan = float('nan')
    trail = [f'{(s - stamp) * 1e-6:+.0f} ms: cmd {v:.1f}, applied {applied.get(s, nan):.1f}, '
             f'u {surge.get(s, nan):.3f}' for s, v in after]
    # within 5 % of the applied value, or within one first loop step (1.7 rad/s in every run seen)
    # when a long stall has let the shaft run down almost to rest (CI: 2.4 from 0.7 rad/s)
    assert abs(first - applied[stamp]) < max(0.05 * applied[stamp], FIRST_STEP), '\n'.join(
        [f'first command {first:.1f} vs applied {applied[stamp]:.1f} at the state stamped '
         f'{stamp * 1e-9:.3f} s (last command before the stall: {last_before * 1e-9:.3f} s)']
        + own[-8:] + trail)
    assert len(ratios) > 20 and low[0] > 0.5, '\n'.join(
        [f'{len(ratios)} commands judged; lowest {low[2]:.1f} at {low[1] * 1e-9:.3f} s < half '
         f'the applied {applied.get(low[1], nan):.1f}'] + own[-8:] + trail)
    # every reset after the stall took the value the plant applied at its own state
    checked = 0
    for t, v in after_stall:
        near = [s for s in applied if abs(s - t * 1e9) < 1e6]
        if near:  # (a state whose actuators/state the probe missed cannot be judged)
            checked += 1
            assert abs(v - applied[near[0]]) <= 0.05 * abs(applied[near[0]]) + 0.01, \
                (t, v, applied[near[0]], own[-8:])
    assert checked, ('no reset after the stall could be judged', after_stall, own[-8:])


@pytest.mark.parametrize('stall_s, skipped_s', [(0.5, 0.0), (1.5, 0.5)])
def test_a_stalled_real_time_plant_keeps_its_model_time_on_its_stamps(procs, ros_domain,
                                                                      stall_s, skipped_s):
    """Before d76c1a8 a stall lost the model time it lasted while the stamps (wall clock) did not:
    every controller then integrated a 0.37 s dt over a state that had not moved."""
    probe = start_probe(ros_domain, {})
    try:
        procs.start('plant', [os.path.join(os.path.dirname(AUV), 'plant'), '--ros-args',
                              '-p', 'initial_speed:=1.5'])

        def offsets(since_ns=0, until_ns=None):
            """(stamp - model time) [s] of the plant's 1 Hz reports, and their counters."""
            out = []
            for _, arr in probe.received(topics.DIAGNOSTICS):
                st = arr.status[0]
                stamp = convert.stamp_to_ns(arr.header.stamp)
                if st.name == '/plant' and since_ns < stamp and (until_ns is None
                                                                 or stamp < until_ns):
                    v = {kv.key: kv.value for kv in st.values}
                    out.append((stamp * 1e-9 - float(v['t_sim_s']),
                                int(v['caught_up_periods']), float(v['skipped_s'])))
            return out
        assert probe.wait_for(lambda: len(offsets()) >= 3, 60), procs.log('plant')
        w_stop = time.time_ns()
        before = offsets(until_ns=w_stop)
        os.kill(procs.procs['plant'].pid, signal.SIGSTOP)
        time.sleep(stall_s)
        w_cont = time.time_ns()
        os.kill(procs.procs['plant'].pid, signal.SIGCONT)
        # reports a second after the resume: the late tick has caught up by then
        assert probe.wait_for(lambda: len(offsets(w_cont + 1_000_000_000)) >= 3, 30)
        after = offsets(w_cont + 1_000_000_000)
    finally:
        probe.close()
    # a report reads the model time between two ticks: within a period or two of its stamp
    lead = np.median([o for o, _, _ in before])
    late = np.median([o for o, _, _ in after])
    # the model owes nothing after the stall but what was skipped beyond the 1 s bound
    assert late - lead == pytest.approx(skipped_s, abs=0.03), (before, after)
    caught_up, skipped = after[-1][1], after[-1][2]
    assert caught_up >= (min(stall_s, 1.0) - 0.1) / 0.01, after[-1]
    assert skipped == pytest.approx(skipped_s, abs=0.03), after[-1]
    if skipped_s:
        assert 's of model time skipped (at most 1 s is caught up)' in procs.log('plant')
