"""Fault tests of a composed vehicle (``auv bringup --compose``, issue 15).

A composed vehicle runs the plant and the three controllers as four nodes in one process
(``vehicle_container``), so a fault of that process is a fault of the whole vehicle -- the reason
process-per-node stays the default (README, "Composed vehicles"). What the process-per-node suite
(``test_faults.py``) does to one node's process, done here to the container:

* a **SIGSTOP of the vehicle for 2 s** (a loaded machine freezing the process): bringup neither
  declares it dead nor respawns it; the real-time plant catches up at most 1 s of model time and
  reports the rest skipped; every controller reports the stall (a state gap or its watchdog's
  FAILSAFE, ERROR on /diagnostics) and takes control back from the actuator value the plant
  applied at the state it resumes on (its own log line names the stamp and the value, compared
  with the plant's ``actuators/state`` of that stamp); the vehicle stays within +-2 m of its depth;
* the same stall **at 2x sim time**: the simulated time stops with the plant, so nobody notices --
  no gap, no failsafe, the loops' commands go on where they were.

A kill -9 of the container (the vehicle respawned as a unit, the dead node named) is
``tests/integration/test_bringup_real.py::test_composed_vehicle_is_the_same_graph_and_is_respawned_
as_a_unit``. The stall of a real-time plant outside bringup does not depend on the mode
(``test_faults.py::test_a_stalled_real_time_plant_keeps_its_model_time_on_its_stamps``).
"""
import os
import signal
import time

import numpy as np
import pytest

from auv_msgs_py import convert, topics
from tests.e2e.test_faults import FIN_RATE_MAX, ground_truth_depths, start_probe, \
    start_trimmed_vehicle
from tests.e2e.util import AUV, child_pid, CONTROLLERS, diag_values, first_fault, \
    joint_series, resets, STOP_S, wait_for

pytestmark = [pytest.mark.ros, pytest.mark.slow]

#: The joint each controller commands (``auv_msgs_py.loops``), in CONTROLLERS order.
JOINTS = {'speed_controller': 'propeller', 'depth_controller': 'stern_plane',
          'heading_controller': 'rudder'}


def stall_vehicle(procs, probe, seconds):
    """SIGSTOP the vehicle container for ``seconds``; returns (wall ns at SIGSTOP, at SIGCONT,
    the length of the bringup log at SIGCONT)."""
    pid = child_pid(procs, 'bringup', 'vehicle')
    w_stop = time.time_ns()
    os.kill(pid, signal.SIGSTOP)
    try:
        time.sleep(seconds)
        mark = len(procs.log('bringup'))
        w_cont = time.time_ns()
    finally:
        os.kill(pid, signal.SIGCONT)
    return w_stop, w_cont, mark


def test_sigstop_of_a_composed_vehicle_for_2_s(procs, ros_domain):
    setpoint = 3.0
    probe = start_probe(ros_domain, {'speed': 1.5, 'depth': setpoint, 'heading': 0.0}, deep=True)
    try:
        start_trimmed_vehicle(procs, probe, setpoint, extra=('--compose',), processes=1)
        w_stop, w_cont, mark = stall_vehicle(procs, probe, 2.0)
        # the aftermath: each controller's own OK, stamped after the resume, and 6 s of vehicle
        for c in CONTROLLERS:
            assert probe.wait_for(lambda c=c: [
                v for _, lv, _, v in diag_values(probe, f'/{c}') if lv == convert.DIAG_OK
                and float(v.get('last_odom_received', 0.0)) * 1e9 > w_cont + 5e8], 30), c
        assert probe.wait_for(lambda: sum(
            1 for _, m in probe.received(topics.ODOM_GROUND_TRUTH)
            if convert.stamp_to_ns(m.header.stamp) > w_cont) > 300, 60)
        assert procs.procs['bringup'].poll() is None
    finally:
        probe.close()
    log = procs.log('bringup')
    assert 'vehicle died' not in log and 'respawned vehicle' not in log, log[-3000:]
    after = log[mark:]
    # 1. loud: the plant says what it skipped; each loop says it lost its state
    assert 's of model time skipped (at most 1 s is caught up)' in after, after[-3000:]
    for c in CONTROLLERS:
        assert first_fault(after, c), (c, after)
        errors = [arr.status[0].message for _, arr in probe.received(topics.DIAGNOSTICS)
                  if arr.status[0].name == f'/{c}' and arr.status[0].level == convert.DIAG_ERROR
                  and convert.stamp_to_ns(arr.header.stamp) > w_stop]
        assert errors, (c, diag_values(probe, f'/{c}')[-5:])
    # 2. bumpless: each loop took control back at a state of the plant's, from the value the
    #    plant applied at that state (selected by its log line and the plant's stamps), and its
    #    first command there starts at that value
    for c in CONTROLLERS:
        joint = JOINTS[c]
        taken = resets(after, c)
        assert taken, (c, after[-3000:])
        at, taken = taken[0]
        applied = {s: v for _, s, v in joint_series(probe, topics.ACTUATORS_STATE, joint)}
        stamp = min(applied, key=lambda s: abs(s - at * 1e9))
        assert abs(stamp - at * 1e9) < 1e6, (c, at, taken)  # printed to 1 ms
        assert taken == pytest.approx(applied[stamp], rel=1e-3, abs=1e-4), \
            (c, at, taken, applied[stamp])
        first = next((v for _, s, v in joint_series(probe, topics.ACTUATORS_CMD, joint)
                      if s == stamp), None)
        assert first is not None, (c, 'no command answers the state it took control at')
        bound = 0.05 * abs(taken) if joint == 'propeller' else FIN_RATE_MAX * 0.01 + 1e-4
        print(f'{c}: in control at {(stamp - w_cont) * 1e-9:+.3f} s from the applied {joint} '
              f'{taken:.4g}, first command {first:.4g}')
        assert abs(first - taken) <= bound, (c, first, taken)
    # 3. the vehicle stayed in a +-2 m band around its depth
    z = np.array([d for _, d in ground_truth_depths(probe, None)])
    print(f'composed SIGSTOP: depth {z.min():.2f}..{z.max():.2f} m around {setpoint} m')
    assert np.max(np.abs(z - setpoint)) < 2.0
    assert procs.stop('bringup', sigint_timeout=STOP_S) == 0


def test_a_composed_vehicle_stalled_at_2x_sim_time_stops_its_clock_and_nobody_notices(
        procs, ros_domain):
    """The process-per-node stall at 2x sim time is a controller falling behind a plant that runs
    on (``test_faults.py``); composed, the plant stops with its controllers, and so does /clock --
    even with the plant's pacing off (max_lead 0: nothing waits for anything)."""
    probe = start_probe(ros_domain, {'speed': 1.5, 'depth': 1.0, 'heading': 0.0}, deep=True)
    try:
        procs.start('bringup', [AUV, 'bringup', '--compose', '--sim-time',
                                '--set', 'plant.real_time_factor:=2.0',
                                '--set', 'plant.initial_speed:=1.5',
                                '--set', 'plant.max_lead:=0.0'])
        wait_for(procs, 'bringup', r'all 1 processes ready', timeout=90)
        assert probe.wait_for(lambda: len([v for _, _, v in joint_series(
            probe, topics.ACTUATORS_CMD, 'propeller') if v > 100.0]) > 200, 60)
        before = [(s, v) for _, s, v in joint_series(probe, topics.ACTUATORS_CMD, 'propeller')]
        _, _, mark = stall_vehicle(procs, probe, 1.0)
        n = len(before)
        assert probe.wait_for(lambda: len(joint_series(
            probe, topics.ACTUATORS_CMD, 'propeller')) > n + 300, 30), 'no commands after SIGCONT'
        assert procs.procs['bringup'].poll() is None
    finally:
        probe.close()
    assert procs.stop('bringup', sigint_timeout=STOP_S) == 0
    after = procs.log('bringup')[mark:]
    assert 'state gap' not in after and 'FAILSAFE' not in after, after[-3000:]
    # the cruise commands from 50 before the stall to 300 after it: their sim-time stamps go on
    # by a period or so (no gap), their values without a drop
    cmds = [(s, v) for _, s, v in joint_series(probe, topics.ACTUATORS_CMD, 'propeller')]
    window = cmds[len(before) - 50:len(before) + 300]
    steps = np.diff([s for s, _ in window]) * 1e-9
    print(f'composed stall at 2x: largest stamp step {steps.max():.3f} s across the stall')
    assert np.all(steps > 0) and steps.max() < 0.5, steps.max()
    values = np.array([v for _, v in window])
    assert values.min() > 0.9 * np.median(values), values.min()
