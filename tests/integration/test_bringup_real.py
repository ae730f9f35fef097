"""``auv bringup`` with the real plant and ADRC controllers (the shipped system file).

Acceptance tests of issue 6: the default bringup dives to 10 m on ``auv setpoint depth 10 --wait``,
a controller killed with -9 at 10 m is respawned with the setpoint it had, and two vehicles
(``--vehicles 2``) each follow their own setpoint.

The depth error of a killed controller depends on how long the respawn took (the heave-pitch mode
is open-loop unstable: under 1 m for outages up to 3.5 s, ``test_outage.py``; about 1.5 m after
5 s, a respawn on a busy machine). So the test takes the outage from the stamps and the logs and
checks that the vehicle did what the headless core does for that outage, to centimetres.
"""
import json
import os
import re
import signal
import sys
import time

import numpy as np
import pytest

from auv_bringup_scripts.launch.procutil import pid_alive
from tests.integration import test_bringup
from tests.integration.test_bringup import STOP_S
from tests.support.modes import per_node, processes

pytestmark = [pytest.mark.ros, pytest.mark.slow]


HERE = os.path.dirname(os.path.abspath(__file__))
PROBE = os.path.join(HERE, 'bringup_fixtures', 'odom_probe.py')
AUV = os.path.join(os.path.dirname(sys.executable), 'auv')

#: Documented time for the default vehicle to reach 10 m from the surface at 1.5 m/s.
DIVE_TIMEOUT = 90.0
#: Window of the killed-controller probe [s]: the kill, a respawn (seconds on a busy machine) and
#: the recovery.
WATCH_S = 20.0
#: Largest depth difference [m] between the graph and the headless core replaying the same outage
#: (3 mm seen on an idle machine; the graph applies a command when it arrives, the core at once).
DEPTH_TOL = 0.1


def wait_for(procs, name, pattern, timeout=30.0):
    """:func:`tests.integration.test_bringup.wait_for` with a longer default (a real vehicle)."""
    return test_bringup.wait_for(procs, name, pattern, timeout)


def setpoint(procs, name, *argv, timeout=DIVE_TIMEOUT + 20):
    p = procs.start(name, [AUV, 'setpoint', *argv])
    code = p.wait(timeout=timeout)
    return code, procs.log(name)


def probe(procs, name, topic, seconds):
    p = procs.python(name, PROBE, topic, str(seconds))
    assert p.wait(timeout=seconds + 40) == 0, procs.log(name)
    return json.loads(procs.log(name).strip().splitlines()[-1])


def replay_outage(rec, back_s):
    """Replay the depth controller's outage of a probe record through the headless core.

    The outage is selected from what happened, in plant time: it starts at the stamp of the old
    controller's last ``stern_plane`` command and ends at ``back_s``, the stamp of the state the
    respawned controller says it took control at (its log: the probe may match the new publisher
    later than the plant does). The core (:func:`auv_adrc_controller.engine.run_outage`) starts
    from the logged state and applied actuators of the old controller's last step and gets the
    same outage; the record and the replay are compared on the stamps of the record.
    """
    from auv_adrc_controller.engine import run_outage
    from auv_adrc_controller.runtime import build_loop
    from auv_model.state import VehicleState
    odom = sorted(rec['odom'])
    stamps = np.array([o[0] for o in odom])
    back_ns = stamps[np.argmin(np.abs(stamps * 1e-9 - back_s))]   # the log has ms
    t0, last = max((t, v['stern_plane']) for t, v in rec['cmd']
                   if 'stern_plane' in v and t < back_ns)
    k0 = int(np.searchsorted(stamps, t0, side='right')) - 1   # the state the last command answered
    assert k0 >= 0, f'the last command before the takeover ({t0} ns) answers no recorded state'
    _, pos, quat, nu = odom[k0]
    applied = [v for t, v in sorted(rec['state'], key=lambda e: e[0]) if t <= stamps[k0]][-1]
    loops = {kind: build_loop(kind, {}) for kind in ('speed', 'depth', 'heading')}
    tr = run_outage(loops, VehicleState(pos, quat, nu), (applied['stern_plane'], applied['rudder'],
                    applied['propeller']), {'speed': 1.5, 'depth': 10.0, 'heading': 0.0},
                    'depth', last, (back_ns - stamps[k0]) * 1e-9, (stamps[-1] - back_ns) * 1e-9)
    t_rec = (stamps[k0:] - stamps[k0]) * 1e-9
    observed = np.array([o[1][2] for o in odom[k0:]])
    keep = t_rec <= tr.t[-1]
    predicted = np.interp(t_rec[keep], tr.t, tr.position[:, 2])
    series = np.column_stack([t_rec[keep], observed[keep], predicted])
    return series, {'outage_s': (back_ns - stamps[k0]) * 1e-9, 'samples': int(keep.sum()),
            'observed_max': float(observed.max()), 'predicted_max': float(predicted.max()),
            'observed_min': float(observed.min()), 'predicted_end': float(predicted[-1]),
            'observed_end': float(observed[keep][-1]),
            'worst_diff_m': float(np.abs(observed[keep] - predicted).max())}


@per_node   # composed, the kill takes the whole vehicle: the composed test below
def test_default_bringup_dives_to_10_m_and_survives_a_killed_controller(procs):
    procs.start('bringup', [AUV, 'bringup'])
    wait_for(procs, 'bringup', rf'all {processes()} processes ready', timeout=40)
    # every setpoint the replay below uses is one the user gave (a heading loop without one
    # holds the heading it first saw, reported only on /diagnostics)
    for kind, value in (('speed', '1.5'), ('heading', '0')):
        code, log = setpoint(procs, kind, kind, value)
        assert code == 0, log
    code, log = setpoint(procs, 'dive', 'depth', '10', '--wait', '--tol', '0.5',
                         '--timeout', str(DIVE_TIMEOUT))
    assert code == 0, log + procs.log('bringup')[-3000:]
    assert re.search(r'reached: depth (9\.[5-9]|10\.[0-4])\d m', log)
    time.sleep(15.0)  # let the dive's overshoot settle: the kill is what this part measures
    code, log = setpoint(procs, 'settled', 'depth', '10', '--wait', '--tol', '0.3',
                         '--timeout', '30')
    assert code == 0, log
    pid = int(re.findall(r'started depth_controller \(pid (\d+)\)', procs.log('bringup'))[-1])
    record = os.path.join(procs.log_dir, 'outage.json')
    procs.python('probe', PROBE, '/odom', str(WATCH_S), record)
    wait_for(procs, 'probe', r'receiving')  # its window spans the kill, respawn and recovery
    os.kill(pid, signal.SIGKILL)
    wait_for(procs, 'bringup', r'depth_controller died: killed by SIGKILL \(-9\)')
    wait_for(procs, 'bringup', r'respawned depth_controller')
    # the user's setpoint survives the respawn (its one-shot publisher is long gone)
    wait_for(procs, 'bringup', r'(?s)depth_controller died.*\[depth_controller\][^\n]*'
             r'start-up setpoint 10 \(parameter setpoint\)')
    assert procs.procs['probe'].wait(timeout=WATCH_S + 40) == 0, procs.log('probe')
    # the first takeover after the kill (a later gap would log another)
    back = wait_for(procs, 'bringup', r'(?s)depth_controller died.*?\[depth_controller\][^\n]*'
                    r'in control from the state stamped ([0-9.]+) s')
    with open(record) as f:
        _, outage = replay_outage(json.load(f), float(back.group(1)))
    assert 0.5 < outage['outage_s'] < 10.0, outage  # the loop was lost, and came back
    # What happened follows the core for the outage that happened (stamps, not wall time)
    assert outage['worst_diff_m'] < DEPTH_TOL, outage
    assert outage['observed_max'] == pytest.approx(outage['predicted_max'], abs=DEPTH_TOL), outage
    assert 9.0 < outage['observed_min'], outage
    assert not pid_alive(pid)
    assert procs.stop('bringup', sigint_timeout=STOP_S) == 0


def test_two_vehicles_each_follow_their_own_setpoint(procs):
    procs.start('bringup', [AUV, 'bringup', '--vehicles', '2'])
    wait_for(procs, 'bringup', rf'all {processes(2)} processes ready', timeout=60)
    start = [probe(procs, f'p{i}', f'/auv{i}/odom', 1.0) for i in (1, 2)]
    assert abs(start[1]['east'] - start[0]['east'] - 20.0) < 1.0  # distinct initial positions
    for i, speed in ((1, '1.0'), (2, '1.5')):
        code, log = setpoint(procs, f'sp{i}', 'speed', speed, '--ns', f'/auv{i}')
        assert code == 0, log
    waits = {i: procs.start(f'w{i}', [AUV, 'setpoint', 'speed', speed, '--ns', f'/auv{i}',
                                      '--wait', '--tol', '0.15', '--timeout', '60'])
             for i, speed in ((1, '1.0'), (2, '1.5'))}  # both vehicles at once
    for i, p in waits.items():
        assert p.wait(timeout=90) == 0, procs.log(f'w{i}') + procs.log('bringup')[-3000:]
    s1, s2 = (probe(procs, f'q{i}', f'/auv{i}/odom', 1.0) for i in (1, 2))
    assert abs(s1['speed'] - 1.0) < 0.2 and abs(s2['speed'] - 1.5) < 0.2, (s1, s2)
    assert procs.stop('bringup', sigint_timeout=STOP_S) == 0


def test_composed_vehicle_is_the_same_graph_and_is_respawned_as_a_unit(procs):
    """``--compose``: one process, the same node names, topics and parameters; a kill -9 of the
    container is named and the whole vehicle comes back."""
    procs.start('bringup', [AUV, 'bringup', '--compose', '--set', 'depth_controller.u0:=1.4'])
    wait_for(procs, 'bringup', r'all 1 processes ready', timeout=40)
    log = procs.log('bringup')
    for node in ('plant', 'speed_controller', 'depth_controller', 'heading_controller'):
        assert re.search(rf'/{node} ready after', log) or f'{node} ready after' in log, log
    second = procs.start('second', [AUV, 'bringup', '--compose'])
    wait_for(procs, 'second', r'/depth_controller.*/plant.* already running', timeout=60)
    assert second.wait(timeout=30) == 1, procs.log('second')
    # discovery of the container's participant can take seconds on a loaded machine (seen: only
    # the bringup monitor after the default 2 s): give the listing the time a user would
    p = procs.start('nodes', [AUV, 'node', 'list', '--spin-time', '8'])
    assert p.wait(timeout=60) == 0
    names = set(procs.log('nodes').split())
    assert {'/plant', '/speed_controller', '/depth_controller', '/heading_controller'} <= names
    p = procs.start('kp', [AUV, 'param', 'get', '/depth_controller', 'u0'])
    assert p.wait(timeout=60) == 0 and '1.4' in procs.log('kp'), procs.log('kp')
    code, log = setpoint(procs, 'speed', 'speed', '1.5')
    assert code == 0, log
    code, log = setpoint(procs, 'dive', 'depth', '2', '--wait', '--tol', '0.5',
                         '--timeout', str(DIVE_TIMEOUT))
    assert code == 0, log + procs.log('bringup')[-3000:]
    pid = int(re.findall(r'started vehicle \(pid (\d+)\)', procs.log('bringup'))[-1])
    os.kill(pid, signal.SIGKILL)
    wait_for(procs, 'bringup', r'vehicle died: killed by SIGKILL \(-9\)')
    assert 'its nodes share the process and go together' in procs.log('bringup')
    wait_for(procs, 'bringup', r'respawned vehicle')
    wait_for(procs, 'bringup', r'vehicle ready after .* \(4 nodes\)[\s\S]*vehicle ready after')
    assert procs.stop('bringup', sigint_timeout=STOP_S) == 0
