"""Rate-aided ESO: exact poles, convergence on a known plant with the measured rate, its use by
the loops, and less sensor noise reaching the fins than the angle-only ESO at equal gains."""
import math

import numpy as np
import pytest

from auv_adrc_controller.eso import LinearESO, make_eso, RateAidedESO
from auv_adrc_controller.loops import make_loop
from tests.support.plants import stabilised_double_integrator


@pytest.mark.parametrize('wo,T', [(2.0, 0.01), (20.0, 0.01), (300.0, 0.01)])
def test_poles_exact(wo, T):
    _, _, L, phi = RateAidedESO(2, wo, -1.5).matrices(T)
    assert L.shape == (3, 2)
    np.testing.assert_allclose(np.poly(phi), np.poly(np.full(3, math.exp(-wo * T))), atol=1e-9)


def run_plant(eso, b=-2.0, dt=0.01, n=2000, rate_bias=0.0):
    """y'' = f(t) + b u with f = 0.4 + 0.3 sin(0.5 t); the ESO sees y and y' (+ ``rate_bias``).
    Rows ``(t, y, y', f, *estimates)``."""
    eso.reset(0.0, 0.0, 0.0)
    f = lambda t: 0.4 + 0.3 * math.sin(0.5 * t)   # noqa: E731
    return np.array([(t, y, rate, f(t), *eso.update(y, u, dt, rate + rate_bias))
                     for t, y, rate, u in stabilised_double_integrator(
                         f, b, dt, n, x0=(0.2, 0.0), amplitude=0.2)])


class _AngleOnly(LinearESO):
    def update(self, y, u, dt, y_rate):
        return super().update(y, u, dt)


def test_converges_on_a_known_plant():
    r = run_plant(RateAidedESO(2, 10.0, -2.0))
    late = r[:, 0] > 3.0
    t, y, yd, f, z1, z2, z3 = r[late].T
    assert np.max(np.abs(z1 - y)) < 1e-3
    assert np.max(np.abs(z2 - yd)) < 2e-3
    # the disturbance (0.3 amplitude sine) with the lag of a 2nd-order observer: measured 0.029,
    # the angle-only ESO's 3rd-order observer at the same omega_o lags more (0.044)
    err = np.max(np.abs(z3 - f))
    a = run_plant(_AngleOnly(2, 10.0, -2.0))[late]
    assert err < 0.035 and err < 0.8 * np.max(np.abs(a[:, 6] - a[:, 3]))
    # it really uses the measured rate: a biased gyro moves the rate estimate by the bias
    b = run_plant(RateAidedESO(2, 10.0, -2.0), rate_bias=0.05)[late]
    assert np.mean(b[:, 5] - b[:, 2]) == pytest.approx(0.05, abs=0.01)


def test_needs_the_rate_and_order_two():
    eso = make_eso('rate_aided', 2, 5.0, 1.0)
    with pytest.raises(ValueError, match='y_rate'):
        eso.update(0.0, 0.0, 0.01)
    with pytest.raises(ValueError, match='second-order'):
        RateAidedESO(1, 5.0, 1.0)


def test_loops_use_it_where_a_rate_is_measured():
    depth = make_loop('depth', eso='rate_aided')
    heading = make_loop('heading', eso='rate_aided')
    speed = make_loop('speed', eso='rate_aided')
    assert isinstance(depth.inner.eso, RateAidedESO) and isinstance(heading.core.eso, RateAidedESO)
    # first-order loops have no measured rate of their output's derivative: linear ESO
    assert type(depth.outer.eso) is LinearESO and type(speed.core.eso) is LinearESO


def _fin_travel(scn_dict, kind, ov, noisy):
    from auv_adrc_controller import metrics as M
    from auv_bringup_scripts import sim
    d = dict(scn_dict)
    if not noisy:
        d['noise'] = {}
    res = sim.run(sim.scenario_from_dict(d), overrides={kind: ov}, backend='compiled')
    assert res.stable
    m = res.metrics()[kind]
    return m['iae'], M.total_variation(res.actuator[sim.JOINT[kind]])


DIST = {'current': {'north': 0.2, 'east': 0.2},
        'noise': {'depth': 0.02, 'attitude': 0.002, 'rate': 0.002, 'velocity': 0.01},
        'mismatch': 1.3, 'seed': 7, 'period': 0.01, 'dt': 0.005}
CASES = {
    'heading': ({**DIST, 'duration': 40.0, 'initial': {'depth': 5.0, 'speed': 1.5},
                 'setpoints': [{'t': 0.0, 'speed': 1.5, 'depth': 5.0, 'heading_deg': 45.0}]},
                dict(omega_c=1.0, omega_o=5.0)),
    'depth': ({**DIST, 'duration': 60.0, 'initial': {'depth': 0.0, 'speed': 1.5},
               'setpoints': [{'t': 0.0, 'speed': 1.5, 'depth': 10.0, 'heading_deg': 0.0}]},
              dict(omega_c_pitch=1.3, omega_o_pitch=6.5)),
}


@pytest.mark.parametrize('kind', sorted(CASES))
def test_less_noise_reaches_the_fin_than_with_the_angle_only_eso(kind):
    """Same scenario (0.28 m/s current, +30 % mismatch, sensor noise), same bandwidths: the fin
    travel that the sensor noise adds (noisy run minus the same run without noise) is under 40 %
    of the angle-only ESO's, at no more than 15 % more IAE (measured: heading 0.13x, depth
    0.18x; IAE +7 %, +5 %)."""
    scn, gains = CASES[kind]
    out = {}
    for eso in ('linear', 'rate_aided'):
        ov = dict(gains, controller='adrc', eso=eso)
        iae_n, tv_n = _fin_travel(scn, kind, ov, True)
        _, tv_c = _fin_travel(scn, kind, ov, False)
        out[eso] = (iae_n, tv_n - tv_c)
    assert out['linear'][1] > 0.1                     # the noise does reach the angle-only loop
    assert out['rate_aided'][1] < 0.4 * out['linear'][1], out
    assert out['rate_aided'][0] < 1.15 * out['linear'][0], out
