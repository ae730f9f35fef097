"""Tests of the reference dynamics (auv_model.dynamics)."""
import dataclasses
import math

from hypothesis import given, settings, strategies as st
import numpy as np
import pytest

from auv_model.dynamics import (ModelTerms, coriolis_added_mass, coriolis_rigid_body,
                                derivatives, mass_matrix)
from auv_model.fast import pack_params, rk4_step_fast
from auv_model.integrators import step_vehicle
from auv_model.kinematics import euler_to_quaternion, quaternion_rotation, quaternion_to_euler
from auv_model.params import Remus100Params

P0 = Remus100Params()


def prestero_app_e(p, x, act):
    """Prestero (2001) App. E right-hand sides, written literally (reference §1.4), x_g = y_g = 0.

    Uses App. B-style combined coefficients; returns ν̇ = M⁻¹ [X Y Z K M N].
    """
    c = p.combined_coefficients()
    m, zg, W, B = p.mass, p.z_g, p.weight, p.buoyancy
    u, v, w, pp, q, r = x[7:13]
    phi, th, _ = quaternion_to_euler(x[3:7])
    ds, dr, n = act
    xprop = p.k_thrust * n * abs(n)
    kprop = p.k_torque * n * abs(n)
    Yur = c['Y_ur']
    Zuq = c['Z_uq']
    X = (-(W - B) * math.sin(th) + p.X_uu * u * abs(u) + (c['X_wq'] - m) * w * q
         + c['X_qq'] * q * q + (c['X_vr'] + m) * v * r + c['X_rr'] * r * r - m * zg * pp * r
         + xprop)
    Y = ((W - B) * math.cos(th) * math.sin(phi) + p.Y_vv * v * abs(v) + p.Y_rr * r * abs(r)
         + c['Y_uv'] * u * v + (c['Y_wp'] + m) * w * pp + (Yur - m) * u * r - m * zg * q * r
         + c['Y_pq'] * pp * q + p.Y_uudr * u * u * dr)
    Z = ((W - B) * math.cos(th) * math.cos(phi) + p.Z_ww * w * abs(w) + p.Z_qq * q * abs(q)
         + c['Z_uw'] * u * w + (Zuq + m) * u * q + (c['Z_vp'] - m) * v * pp
         + m * zg * (pp * pp + q * q) + c['Z_rp'] * r * pp + p.Z_uuds * u * u * ds)
    K = (-(zg * W) * math.cos(th) * math.sin(phi) + p.K_pp * pp * abs(pp)
         - (p.Izz - p.Iyy) * q * r - m * zg * w * pp + m * zg * u * r + kprop)
    M = (-(zg * W) * math.sin(th) + p.M_ww * w * abs(w) + p.M_qq * q * abs(q)
         + (c['M_rp'] - (p.Ixx - p.Izz)) * r * pp + m * zg * v * r - m * zg * w * q
         + c['M_uq'] * u * q + c['M_uw'] * u * w + c['M_vp'] * v * pp + p.M_uuds * u * u * ds)
    N = (p.N_vv * v * abs(v) + p.N_rr * r * abs(r) + c['N_uv'] * u * v
         + (c['N_pq'] - (p.Iyy - p.Ixx)) * pp * q + c['N_wp'] * w * pp + c['N_ur'] * u * r
         + p.N_uudr * u * u * dr)
    return np.linalg.solve(mass_matrix(p), [X, Y, Z, K, M, N])


def random_state(rng, speed=1.5):
    x = np.zeros(13)
    x[0:3] = rng.normal(size=3) * 10
    x[2] = abs(x[2])  # submerged (Prestero's equations have no surface)
    x[3:7] = euler_to_quaternion(*rng.uniform([-1, -1.4, -3], [1, 1.4, 3]))
    x[7:10] = rng.normal(size=3) * [0.5, 0.3, 0.3] + [speed, 0, 0]
    x[10:13] = rng.normal(size=3) * 0.4
    return x


def test_reference_equals_prestero_appendix_e_equations():
    # Same physics, two writings: Fossen matrix form (C_RB, C_A from M_A, D, g) vs Prestero's
    # expanded App. E equations with the combined coefficients. Exact up to rounding.
    rng = np.random.default_rng(0)
    for _ in range(200):
        x = random_state(rng)
        act = rng.uniform([-0.24, -0.24, -160], [0.24, 0.24, 160])
        np.testing.assert_allclose(derivatives(0.0, x, act, P0)[7:13],
                                   prestero_app_e(P0, x, act), rtol=1e-12, atol=1e-12)


@settings(max_examples=100, deadline=None)
@given(st.lists(st.floats(-3, 3), min_size=6, max_size=6))
def test_coriolis_is_skew_symmetric(nu):
    c = coriolis_rigid_body(P0, nu) + coriolis_added_mass(P0, nu)
    np.testing.assert_allclose(c, -c.T, atol=1e-12)
    assert abs(np.dot(nu, c @ nu)) < 1e-10


def test_mass_matrix_matches_prestero_numbers():
    m = mass_matrix(P0)
    # m - X_udot = 30.479 + 0.93; Iyy - M_qdot = 3.45 + 4.88; m z_g = 0.5974 (reference §1.4)
    np.testing.assert_allclose([m[0, 0], m[4, 4], m[0, 4], m[1, 3], m[2, 4], m[4, 2]],
                               [31.4091, 8.33, 0.59739, -0.59739, 1.93, 1.93], atol=1e-4)


def _energy_run(params, terms, x0, t_end, dt=0.01):
    mm = mass_matrix(params)
    x = x0.copy()
    energies = []
    for k in range(int(round(t_end / dt))):
        nu = x[7:13]
        energies.append(0.5 * nu @ mm @ nu)
        from auv_model.integrators import rk4_step
        x = rk4_step(lambda t, xx, uu: derivatives(t, xx, uu, params, None, terms), 0.0, x,
                     np.zeros(3), dt)
        x[3:7] /= np.linalg.norm(x[3:7])
    return np.array(energies)


def _tumbling():
    """At the origin, level, moving and turning about every axis: ν = (1.5, 0.3, -0.2, 0.8,
    0.4, -0.5) (m/s, rad/s)."""
    x0 = np.zeros(13)
    x0[3] = 1.0
    x0[7:13] = [1.5, 0.3, -0.2, 0.8, 0.4, -0.5]
    return x0


def test_kinetic_energy_conserved_without_damping_restoring_and_input():
    # ½νᵀMν is a first integral of M ν̇ + C(ν)ν = 0 because C is skew-symmetric.
    terms = ModelTerms(coriolis=True, damping=False, lift=False, restoring=False, control=False)
    e = _energy_run(P0, terms, _tumbling(), 6.0)
    # RK4 at dt = 0.01 s over 6 s: relative drift ~1e-9 measured; assert 1e-7
    np.testing.assert_allclose(e, e[0], rtol=1e-7)


def test_kinetic_energy_never_increases_with_damping():
    terms = ModelTerms(coriolis=True, damping=True, lift=False, restoring=False, control=False)
    e = _energy_run(P0, terms, _tumbling(), 6.0)
    assert np.all(np.diff(e) <= 1e-9 * e[0])
    assert e[-1] < 0.5 * e[0]


def test_buoyant_vehicle_rises_at_drag_limited_rate():
    # Neutral fins, no thrust, at rest: terminal heave w = -sqrt((B - W)/|Z_ww|)
    # = -sqrt(9/131) = -0.2621 m/s. The full model also pitches a little (M_ww w|w| and the
    # Munk moment against z_g W sin θ: a slow limit cycle of ±0.5°) and drifts aft at ~0.035
    # m/s, so the mean rise rate over 40 s is compared within 2 % (measured: -0.2660, +1.5 %).
    x = np.zeros(13)
    x[2] = 50.0
    x[3] = 1.0
    P = pack_params(P0)
    zs = []
    for k in range(int(100 / 0.01)):
        x = rk4_step_fast(x, np.zeros(3), P, np.zeros(3), 0.01)
        zs.append(x[2])
        if k * 0.01 > 20:
            assert abs(quaternion_to_euler(x[3:7])[1]) < math.radians(1.0)
            assert abs(x[7]) < 0.05
    w_expected = -math.sqrt((P0.buoyancy - P0.weight) / -P0.Z_ww)
    rate = (zs[-1] - zs[-4001]) / 40.0
    assert rate == pytest.approx(w_expected, rel=0.02)


def test_neutral_vehicle_at_rest_stays_at_rest():
    p = P0.replace(buoyancy=P0.weight)
    x = np.zeros(13)
    x[3] = 1.0
    np.testing.assert_allclose(derivatives(0.0, x, np.zeros(3), p), 0.0, atol=1e-15)


def test_vehicle_moving_with_the_current_feels_no_force():
    p = P0.replace(buoyancy=P0.weight)
    vc = np.array([0.3, -0.4, 0.1])
    x = np.zeros(13)
    x[3:7] = euler_to_quaternion(0.0, 0.0, 1.0)   # level: no righting moment (r_g != r_b)
    x[7:10] = quaternion_rotation(x[3:7]).T @ vc
    d = derivatives(0.0, x, np.zeros(3), p, vc)
    np.testing.assert_allclose(d[0:3], vc, atol=1e-15)
    np.testing.assert_allclose(d[7:13], 0.0, atol=1e-14)


def test_constant_current_only_shifts_relative_motion():
    # With a constant irrotational current the relative velocity obeys the still-water equations
    # (Fossen 2021, Ch. 10): ν(t) - [Rᵀv_c; 0] with current == ν(t) without, from matching
    # initial relative velocity (g(η) depends on attitude only, so W != B is fine).
    vc = np.array([0.5, 0.2, -0.05])
    x0 = random_state(np.random.default_rng(3))
    x0[0:3] = 0.0
    act = np.array([0.05, -0.03, 150.0])
    xa = x0.copy()
    xb = x0.copy()
    xb[7:10] += quaternion_rotation(x0[3:7]).T @ vc
    for k in range(200):
        xa = step_vehicle(0.0, xa, act, P0, None, 0.01)
        xb = step_vehicle(0.0, xb, act, P0, vc, 0.01)
    t = 200 * 0.01
    np.testing.assert_allclose(xb[3:7], xa[3:7], atol=1e-10)
    np.testing.assert_allclose(xb[7:10] - quaternion_rotation(xb[3:7]).T @ vc, xa[7:10],
                               atol=1e-10)
    np.testing.assert_allclose(xb[0:3] - vc * t, xa[0:3], atol=1e-9)


def test_fin_signs_follow_prestero():
    x = np.zeros(13)
    x[3] = 1.0
    x[7] = 1.5
    p = P0.replace(buoyancy=P0.weight)
    base = derivatives(0.0, x, [0, 0, 0], p)
    ds = derivatives(0.0, x, [0.1, 0, 0], p) - base
    dr = derivatives(0.0, x, [0, 0.1, 0], p) - base
    assert ds[11] < 0   # +δs: nose down (q̇ < 0)
    assert dr[12] < 0   # +δr: yaw to port (ṙ < 0)
    thrust = derivatives(0.0, x, [0, 0, 157.08], p) - base
    assert thrust[7] > 0 and thrust[10] < 0   # forward thrust, negative roll torque


def test_inputs_not_mutated():
    x = random_state(np.random.default_rng(1))
    u = np.array([0.1, -0.1, 100.0])
    vc = np.array([0.1, 0.2, 0.0])
    copies = x.copy(), u.copy(), vc.copy()
    derivatives(0.0, x, u, P0, vc)
    step_vehicle(0.0, x, u, P0, vc, 0.01)
    for a, b in zip((x, u, vc), copies):
        np.testing.assert_array_equal(a, b)


@pytest.mark.parametrize('x, u, vc, match', [
    (np.zeros(12), np.zeros(3), None, 'x must have shape'),
    (None, np.zeros(2), None, 'u must have shape'),
    (None, np.zeros(3), np.zeros(2), 'current_ned'),
    (None, np.array([np.nan, 0, 0]), None, 'finite'),
    ('zeroq', np.zeros(3), None, 'quaternion norm'),
])
def test_derivatives_refuses_bad_inputs(x, u, vc, match):
    if x is None:
        x = np.zeros(13)
        x[3] = 1.0
    elif isinstance(x, str):
        x = np.zeros(13)
    with pytest.raises(ValueError, match=match):
        derivatives(0.0, x, u, P0, vc)


def test_model_terms_is_frozen():
    with pytest.raises(dataclasses.FrozenInstanceError):
        ModelTerms().damping = False
