"""Extended state observers: exact pole placement, disturbance recovery, validation."""
import math

import numpy as np
import pytest

from auv_adrc_controller.eso import LinearESO, NonlinearESO, make_eso
from tests.support.plants import stabilised_double_integrator


@pytest.mark.parametrize('order', [1, 2])
@pytest.mark.parametrize('wo,T', [(5.0, 0.01), (50.0, 0.01), (400.0, 0.01)])
def test_linear_eso_poles_exact(order, wo, T):
    # all poles of (A_d - L C A_d) at exp(-wo T), for any wo T (even 4)
    _, _, _, phi = LinearESO(order, wo, 1.0).matrices(T)
    z = math.exp(-wo * T)
    coeffs = np.poly(phi)
    np.testing.assert_allclose(coeffs, np.poly(np.full(order + 1, z)), atol=1e-9)


def simulate_double_integrator(eso, dist, b=2.0, dt=0.01, n=3000):
    """The ESO on y'' = d(t) + b u (:func:`stabilised_double_integrator`): times, estimates."""
    eso.reset(0.0)
    ts, out = [], []
    for t, y, _, u in stabilised_double_integrator(dist, b, dt, n):
        out.append(eso.update(y, u, dt).copy())
        ts.append(t)
    return np.array(ts), np.array(out)


@pytest.mark.parametrize('kind', ['linear', 'nonlinear'])
def test_eso_recovers_constant_disturbance(kind):
    eso = make_eso(kind, 2, 20.0, 2.0) if kind == 'linear' else NonlinearESO(2, 20.0, 2.0)
    t, z = simulate_double_integrator(eso, lambda t: 0.7)
    assert z[-1, 2] == pytest.approx(0.7, abs=0.01)


def test_linear_eso_recovers_sinusoidal_disturbance():
    # f = 0.5 sin(1.0 t); a third-order observer at wo = 30 tracks it with small lag
    eso = LinearESO(2, 30.0, 2.0)
    d = lambda t: 0.5 * math.sin(1.0 * t)   # noqa: E731
    t, z = simulate_double_integrator(eso, d)
    k = t > 5
    err = z[k, 2] - 0.5 * np.sin(t[k])
    assert np.max(np.abs(err)) < 0.05      # < 10 % of the amplitude


def test_nonlinear_eso_recovers_sinusoidal_disturbance():
    eso = NonlinearESO(2, 30.0, 2.0, delta=0.01)
    t, z = simulate_double_integrator(eso, lambda t: 0.5 * math.sin(t))
    k = t > 5
    assert np.max(np.abs(z[k, 2] - 0.5 * np.sin(t[k]))) < 0.1


@pytest.mark.parametrize('kind', ['linear', 'nonlinear'])
def test_first_order_eso(kind):
    # y' = d + b u, d = -0.4 constant
    eso = make_eso(kind, 1, 10.0, 0.5)
    y, dt = 1.0, 0.01
    eso.reset(y)
    for k in range(2000):
        u = math.cos(0.3 * k * dt)
        y += dt * (-0.4 + 0.5 * u)
        eso.update(y, u, dt)
    assert eso.disturbance == pytest.approx(-0.4, abs=0.01)
    assert eso.z[0] == pytest.approx(y, abs=1e-3)


def test_reset_starts_at_measurement():
    eso = LinearESO(2, 10.0, -1.6)
    eso.reset(2.5, 0.1, f=0.3)
    np.testing.assert_allclose(eso.z, [2.5, 0.1, 0.3])


@pytest.mark.parametrize('bad', [0.0, -2.0, math.nan, math.inf])
def test_refuse_bad_gains(bad):
    with pytest.raises(ValueError, match='omega_o'):
        LinearESO(2, bad, 1.0)
    with pytest.raises(ValueError, match='omega_o'):
        NonlinearESO(2, bad, 1.0)
    with pytest.raises(ValueError, match='delta'):
        NonlinearESO(2, 1.0, 1.0, delta=bad)


@pytest.mark.parametrize('bad', [0.0, math.nan, math.inf])
def test_refuse_bad_b0(bad):
    with pytest.raises(ValueError, match='b0'):
        LinearESO(1, 5.0, bad)


def test_refuse_bad_order():
    with pytest.raises(ValueError, match='order'):
        LinearESO(4, 5.0, 1.0)
