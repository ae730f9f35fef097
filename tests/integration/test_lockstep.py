"""A noise-free lockstep ROS run reproduces ``auv sim`` on the same scenario (depth to 1e-9)."""
import os
import sys
import time

from nav_msgs.msg import Odometry
import numpy as np
import pytest

from auv_bringup_scripts import sim
from auv_msgs_py import convert, topics
from tests.support.probe import Probe

pytestmark = pytest.mark.ros
BIN = os.path.dirname(sys.executable)
DURATION = 10.0
SETPOINTS = {'depth': 10.0, 'speed': 1.5, 'heading': 1.0}


CONTROLLERS = (('speed_controller', 'speed'), ('depth_controller', 'depth'),
               ('heading_controller', 'heading'))
PLANT_ARGS = ['--ros-args', '-p', 'lockstep:=true', '-p', 'use_sim_time:=true',
              '-p', 'initial_speed:=1.5']


@pytest.mark.parametrize('composed', [False, True], ids=['process-per-node', 'composed'])
def test_lockstep_ros_run_equals_auv_sim(procs, ros_domain, composed):
    probe = Probe(ros_domain)
    try:
        probe.subscribe(topics.ODOM_GROUND_TRUTH, Odometry)
        # The controllers start with their setpoints (the start-up parameter `setpoint`), so
        # they hold them before the plant publishes state 0. Latched setpoints from the probe
        # raced the composed plant, which waits for its controllers on the graph, not for the
        # probe's discovery: once (busy-core CI) they arrived 1.1 s after state 0.
        ctl_args = {kind: ['--ros-args', '-p', 'use_sim_time:=true',
                           '-p', f'setpoint:={SETPOINTS[kind]!r}'] for _, kind in CONTROLLERS}
        if composed:
            argv = [sys.executable, '-P', '-m', 'auv_bringup_scripts.nodes.vehicle_container']
            for c, kind in CONTROLLERS:
                argv += ['--node', f'auv_adrc_controller/{c}', *ctl_args[kind]]
            procs.start('container', argv + ['--node', 'auv_model/plant', *PLANT_ARGS])
            log = lambda _c: procs.log('container')  # noqa: E731
        else:
            for c, kind in CONTROLLERS:
                procs.start(c, [os.path.join(BIN, c), *ctl_args[kind]])
            log = procs.log
        for c, kind in CONTROLLERS:
            assert probe.wait_for(lambda c=c, kind=kind: f'new {kind} setpoint' in log(c),
                                  30), log(c)
        if composed:
            # one process, its log in order: every setpoint before state 0
            text = procs.log('container')
            first = text.find('lockstep: publishing state 0')
            assert first < 0 or all(-1 < text.find(f'new {k} setpoint') < first
                                    for _, k in CONTROLLERS), text
        else:
            procs.start('plant', [os.path.join(BIN, 'plant'), *PLANT_ARGS])
        plant_log = (lambda: procs.log('container')) if composed else (lambda: procs.log('plant'))
        t_end_ns = int(DURATION * 1e9)
        assert probe.wait_for(
            lambda: any(convert.stamp_to_ns(m.header.stamp) >= t_end_ns
                        for _, m in probe.received(topics.ODOM_GROUND_TRUTH)[-5:]), 120), \
            plant_log()
        ros = {convert.stamp_to_ns(m.header.stamp): m.pose.pose.position.z
               for _, m in probe.received(topics.ODOM_GROUND_TRUTH)}
    finally:
        probe.close()
    assert 'lockstep: no answer' not in plant_log()
    scn = sim.scenario_from_dict({
        'duration': DURATION, 'initial': {'speed': 1.5},
        'setpoints': [{'t': 0.0, 'depth': SETPOINTS['depth'], 'speed': SETPOINTS['speed'],
                       'heading': SETPOINTS['heading']}]})
    res = sim.run(scn)
    sim_depth = {int(round(t * 1e9)): z for t, z in zip(res.t, res.position[:, 2])}
    common = sorted(set(ros) & set(sim_depth))
    # The plant waits for its controllers, not for this probe: what the probe missed before its
    # reader matched (the lockstep runs far faster than real time) or dropped while lagging is
    # no part of the claim. What it did receive must equal auv sim, and be enough to mean it.
    assert len(common) >= 0.3 * len(sim_depth), (len(common), len(sim_depth))
    err = np.array([ros[k] - sim_depth[k] for k in common])
    assert np.max(np.abs(err)) <= 1e-9, f'max depth difference {np.max(np.abs(err)):.3g} m'
    assert abs(sim_depth[common[-1]] - sim_depth[common[0]]) > 0.1  # the vehicle did move
