"""Loop designs on the full nonlinear plant: depth step, heading wrap, factory validation."""
import dataclasses
import math

import numpy as np
import pytest

from auv_adrc_controller.engine import run_loops
from auv_adrc_controller.loops import _simulate, default_design, make_loop, step_metrics, \
    SURFACE_MODE
from auv_model.params import Remus100Params
from auv_model.state import VehicleState
from auv_model.subsystems import decouple

# Documented band of the depth step (10 m at 1.5 m/s): overshoot <= 2 %, settles into +/-0.1 m
# within 70 s, final error < 0.05 m.
NEUTRAL = dataclasses.replace(Remus100Params(), buoyancy=299.0)


@pytest.fixture(scope='module')
def cascade_rows():
    return _simulate(make_loop('depth', params=NEUTRAL), 80.0, params=NEUTRAL)


def test_b0_comes_from_decoupled_model():
    d = decouple(Remus100Params(), 1.5)
    loop = make_loop('depth')
    assert loop.inner.b0 == d.b0_pitch < 0
    assert loop.outer.b0 == -1.5
    assert make_loop('heading').core.b0 == d.b0_yaw
    assert make_loop('speed').core.b0 == d.b0_speed_shaft
    assert make_loop('depth', structure='single').core.b0 == d.b0_depth3


def test_depth_step_cascade_settles_within_band(cascade_rows):
    m = step_metrics(cascade_rows)
    assert m['overshoot_pct'] <= 2.0
    assert m['settling_s'] <= 70.0
    assert abs(m['final_error']) < 0.05
    assert m['theta_min'] >= -math.radians(12.0)     # pitch command limit 10 deg respected


def test_cascade_beats_single_third_order_loop(cascade_rows):
    single = step_metrics(_simulate(make_loop('depth', params=NEUTRAL, structure='single',
                                              omega_c=0.2, omega_o=1.0), 80.0, params=NEUTRAL))
    casc = step_metrics(cascade_rows)
    assert single['overshoot_pct'] > 10 * max(casc['overshoot_pct'], 1.0)
    assert single['iae'] > casc['iae']


def test_depth_pid_cascade_settles():
    m = step_metrics(_simulate(make_loop('depth', controller='pid', params=NEUTRAL), 80.0,
                               params=NEUTRAL))
    assert m['overshoot_pct'] <= 2.0 and abs(m['final_error']) < 0.05


def test_depth_step_nominal_model():
    # The nominal (buoyant, DSTO trim) vehicle: overshoot <= 2 %, settled within 70 s.
    m = step_metrics(_simulate(make_loop('depth'), 80.0))
    assert m['overshoot_pct'] <= 2.0 and m['settling_s'] <= 70.0


def run_heading(loop, psi0, psi_ref, t_end=40.0):
    init = VehicleState.from_euler([0, 0, 5.0], [0, 0, psi0], [1.5, 0, 0, 0, 0, 0])
    tr = run_loops({'heading': loop, 'depth': make_loop('depth', params=NEUTRAL)}, init, t_end,
                   {'heading': psi_ref, 'depth': 5.0}, params=NEUTRAL, held={'propeller': 152.6})
    return psi0 + np.unwrap((tr.euler[:, 2] - psi0 + math.pi) % (2 * math.pi) - math.pi)


@pytest.mark.parametrize('controller', ['adrc', 'pid'])
@pytest.mark.parametrize('psi0_deg,ref_deg,turn_deg', [(350, 10, 20), (10, 350, -20),
                                                      (170, -170, 20)])
def test_heading_wrap_turns_short_way(controller, psi0_deg, ref_deg, turn_deg):
    psi0 = math.radians(psi0_deg)
    psi = run_heading(make_loop('heading', controller=controller), psi0, math.radians(ref_deg))
    turned = np.degrees(psi - psi0)
    assert turned[-1] == pytest.approx(turn_deg, abs=1.0)
    # never goes the long way round (no excursion of more than a few degrees the wrong way)
    assert np.min(turned * np.sign(turn_deg)) > -3.0
    # the wrap is what is tested here; untuned default ADRC heading gains overshoot ~30 %
    assert np.max(np.abs(turned)) < 2.0 * abs(turn_deg)


@pytest.mark.parametrize('u0', [1.0, 1.5, 2.0])
def test_design_formulas_respect_the_unstable_modes(u0):
    # the plant is open-loop unstable (docs/model_stability.md): the inner pitch bandwidth is at
    # least twice the fastest unstable heave-pitch growth rate, and the heading PID's Nomoto
    # damping d is negative (course-unstable), d = m / T with T = T1 + T2 - T3 < 0
    d = decouple(Remus100Params(), u0)
    sigma = max(np.linalg.eigvals(d.diving.A[:3, :3]).real)
    assert sigma > 0
    assert default_design('depth', u0)['omega_c_pitch'] >= 2.0 * sigma - 1e-12
    h = default_design('heading', u0)
    assert h['pid_d'] < 0 and h['pid_m'] == pytest.approx(1.0 / abs(d.b0_yaw))


def test_heading_pid_designed_for_the_unstable_yaw_does_not_overshoot_a_small_step():
    # 5 deg step, untuned PID (run_heading's harness): with the Nomoto model of the unstable yaw
    # the overshoot is 1.2 deg and IAE 17 deg s; the stable-plant assumption (d = m |A[r, r]| =
    # +0.308) overshot by 2.9 deg, had IAE 32 deg s and was not settled to 0.1 deg in 40 s
    psi = np.degrees(run_heading(make_loop('heading', controller='pid'), 0.0,
                                 math.radians(5.0)))
    assert psi[-1] == pytest.approx(5.0, abs=0.1)
    assert psi.max() - 5.0 < 2.0
    assert np.sum(np.abs(psi - 5.0)) * 0.01 < 22.0


def test_speed_loop_tracks_step():
    init = VehicleState.from_euler([0, 0, 5.0], [0, 0, 0], [1.2, 0, 0, 0, 0, 0])
    loops = {'speed': make_loop('speed', params=NEUTRAL),
             'depth': make_loop('depth', params=NEUTRAL)}
    tr = run_loops(loops, init, 40.0, {'speed': 1.5, 'depth': 5.0}, params=NEUTRAL)
    assert tr.nu[-1, 0] == pytest.approx(1.5, abs=0.03)


@pytest.mark.parametrize('kind', ['speed', 'depth', 'heading'])
@pytest.mark.parametrize('td', ['linear', 'fhan', 'improved'])
@pytest.mark.parametrize('eso,law', [('linear', 'linear'), ('nonlinear', 'nlsef')])
def test_factory_variants_and_debug(kind, td, eso, law):
    loop = make_loop(kind, td=td, eso=eso, law=law)
    state = VehicleState.from_euler([0, 0, 2.0], [0, 0.01, 0.2], [1.5, 0, 0, 0, 0, 0])
    loop.reset(state)
    u = loop.update(3.0 if kind == 'depth' else 1.0, state, 0.01)
    labels, values = loop.debug
    assert math.isfinite(u) and len(labels) == len(values)
    assert all(math.isfinite(v) for v in values)


def test_factory_validation():
    with pytest.raises(ValueError, match='unknown override'):
        make_loop('depth', omega_cc=1.0)
    with pytest.raises(ValueError, match='finite'):
        make_loop('depth', omega_c=math.nan)
    with pytest.raises(ValueError, match='kind'):
        make_loop('roll')
    with pytest.raises(ValueError, match='td'):
        make_loop('speed', td='kalman')
    with pytest.raises(ValueError, match='omega_o'):
        make_loop('heading', omega_o=0.5)
    with pytest.raises(ValueError, match='omega_c'):
        make_loop('heading', omega_c=-1.0)
    assert set(default_design('depth')) >= {'b0_pitch', 'omega_c', 'structure'}


@pytest.mark.parametrize('controller', ['adrc', 'pid'])
def test_surface_rule_levels_the_pitch_command(controller):
    """Setpoint and vehicle shallower than ``surface_depth``: theta_d = 0 (the outer PI frozen);
    deeper on either count, or with the rule off, the cascade's own pitch command."""
    loop = make_loop('depth', controller=controller)
    below = VehicleState.from_euler([0, 0, 0.3], [0, 0.05, 0], [1.5, 0, 0, 0, 0, 0])
    loop.reset(below, 0.0)

    def theta_d(sp, state):
        loop.update(sp, state, 0.01)
        return loop.core.theta_d if controller == 'pid' else loop.theta_d

    held = loop.core.outer.integral if controller == 'pid' else None
    for _ in range(50):
        assert theta_d(0.0, below) == 0.0                         # at the surface: level
    if controller == 'pid':
        assert loop.core.outer.integral == held                   # frozen, no windup
    assert loop.mode == SURFACE_MODE                              # /diagnostics says so
    assert theta_d(0.4, below) == 0.0                             # 0.4 m is the surface too
    deeper = dataclasses.replace(below, position=np.array([0.0, 0.0, 0.6]))
    first = theta_d(0.0, deeper)                                  # climbing to it: nose up
    assert 0.0 < first <= math.radians(10.0)
    leaving = theta_d(5.0, below)                                 # a dive: the outer's output
    assert leaving != 0.0 and loop.mode is None
    assert leaving == (loop.core.outer.u if controller == 'pid' else loop.outer.u)
    off = make_loop('depth', controller=controller, surface_depth=0.0)
    off.reset(below, 0.0)
    off.update(0.0, below, 0.01)
    assert (off.core.theta_d if controller == 'pid' else off.theta_d) > 0.0
