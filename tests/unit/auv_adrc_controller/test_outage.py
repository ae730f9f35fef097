"""A depth controller lost and respawned at 10 m (:func:`auv_adrc_controller.engine.run_outage`).

The acceptance of ``auv bringup``'s respawn ("the depth error stays under 1 m while a killed
controller is respawned") is a property of the vehicle and of the outage's length: the REMUS
heave-pitch mode is open-loop unstable at cruise speed, so with the fin at neutral the error grows
with the outage. Measured here on the headless core; the ROS test
(``test_bringup_real.py``) replays the outage that actually happened through the same function.
"""
import numpy as np
import pytest

from auv_adrc_controller.engine import run_loops, run_outage
from auv_adrc_controller.runtime import build_loop
from auv_model.state import VehicleState
from auv_msgs_py.loops import LOOP_JOINT, LOOPS

SETPOINTS = {'speed': 1.5, 'depth': 10.0, 'heading': 0.0}


def loops():
    return {kind: build_loop(kind, {}) for kind in LOOPS}


@pytest.fixture(scope='module')
def cruise():
    """The default vehicle settled at 10 m and 1.5 m/s: state, applied actuators, depth command."""
    tr = run_loops(loops(), VehicleState.from_euler((0, 0, 0), (0, 0, 0), (1.5, 0, 0, 0, 0, 0)),
                   90.0, SETPOINTS)
    assert abs(tr.position[-1, 2] - 10.0) < 0.01
    applied = dict(zip((LOOP_JOINT[k] for k in LOOPS), tr.actuator[-1]))
    state = VehicleState.from_euler(tr.position[-1], tr.euler[-1], tr.nu[-1])
    return (state, (applied['stern_plane'], applied['rudder'], applied['propeller']),
            float(tr.command[-1, LOOPS.index('depth')]))


def outage(cruise, seconds, after=15.0):
    state, applied, last = cruise
    return run_outage(loops(), state, applied, SETPOINTS, 'depth', last, seconds, after)


def test_the_plant_holds_the_last_fin_for_cmd_timeout_then_neutral(cruise):
    tr = outage(cruise, 2.0, after=1.0)
    fin = tr.actuator[:, LOOPS.index('depth')]
    held = tr.t < 0.5 - 1e-9
    # the dead controller's last fin (the servo still closing the last ~10 urad toward it: the
    # loop is settled at 10 m, its command still creeping)
    assert fin[held] == pytest.approx(cruise[2], abs=1e-4)
    assert np.abs(fin[(tr.t > 1.5) & (tr.t < 2.0 - 1e-9)]).max() < 1e-5  # servo at neutral
    assert np.all(np.isnan(tr.setpoint[tr.t < 2.0 - 1e-9, LOOPS.index('depth')]))
    assert tr.setpoint[-1, LOOPS.index('depth')] == 10.0        # the fresh controller's


def test_a_short_outage_is_harmless_and_the_fresh_controller_returns_to_the_setpoint(cruise):
    tr = outage(cruise, 0.4)   # shorter than cmd_timeout: the fin never left its trim
    assert np.abs(tr.position[:, 2] - 10.0).max() < 0.01
    tr = outage(cruise, 3.0)
    assert abs(tr.position[-1, 2] - 10.0) < 0.05                 # 15 s after the respawn


@pytest.mark.parametrize('seconds', [1.0, 2.0, 3.0, 3.5])
def test_the_depth_error_stays_under_1_m_for_outages_up_to_3_5_s(cruise, seconds):
    assert outage(cruise, seconds).position[:, 2].max() < 11.0


def test_the_depth_error_grows_with_the_outage(cruise):
    """Why the ROS test compares with the replay and not with a fixed band: 5 s (a respawn on a
    busy machine, seen in CI) takes the vehicle about 1.5 m deep."""
    peaks = [outage(cruise, s).position[:, 2].max() - 10.0 for s in (1.0, 2.0, 3.0, 4.0, 5.0)]
    assert np.all(np.diff(peaks) > 0.05), peaks
    assert peaks[-1] > 1.2, peaks
