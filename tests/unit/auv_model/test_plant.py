"""Tests of auv_model.plant.Plant and of published-behaviour checks run through it."""
import math

import numpy as np
import pytest

from auv_model.environment import CurrentModel, SensorNoise
from auv_model.kinematics import quaternion_rotation
from auv_model.params import Remus100Params
from auv_model.plant import Plant
from auv_model.state import ActuatorCommand, ActuatorState, VehicleState
from auv_model.subsystems import trim_level

P0 = Remus100Params()
N1500 = 1500 * math.pi / 30


def test_default_plant_api():
    pl = Plant()
    assert pl.t == 0.0 and pl.dt == 0.005
    assert isinstance(pl.truth, VehicleState) and isinstance(pl.actuators, ActuatorState)
    np.testing.assert_array_equal(pl.truth.quaternion, [1, 0, 0, 0])
    for _ in range(200):
        pl.step(ActuatorCommand(propeller=N1500))
    assert pl.t == pytest.approx(1.0)
    assert pl.truth.t == pytest.approx(1.0)
    assert pl.truth.nu[0] > 0.01                # thrust accelerates the vehicle
    assert pl.measure() is pl.truth              # no noise model: measurement = truth
    # first-order shaft (T_n = 1 s): n(1 s) = n_cmd (1 - e^-1)
    assert pl.actuators.propeller == pytest.approx(N1500 * (1 - math.exp(-1.0)), rel=1e-12)


def test_vehicle_state_helpers():
    s = VehicleState.from_euler([1, 2, 3], [0.1, -0.2, 0.3], [1, 0, 0, 0, 0, 0], t=2.0)
    np.testing.assert_allclose(s.euler, [0.1, -0.2, 0.3], atol=1e-14)
    assert s.depth == 3.0 and s.t == 2.0
    with pytest.raises(ValueError, match='quaternion'):
        VehicleState([0, 0, 0], [2, 0, 0, 0], np.zeros(6))
    with pytest.raises(ValueError, match='position'):
        VehicleState([0, 0], [1, 0, 0, 0], np.zeros(6))
    with pytest.raises(ValueError, match='nu'):
        VehicleState([0, 0, 0], [1, 0, 0, 0], [np.nan] * 6)
    with pytest.raises(ValueError):
        s.position[0] = 5.0                       # read-only arrays


def test_saturation_is_reported():
    pl = Plant()
    pl.step(ActuatorCommand(stern_plane=1.0, rudder=0.0, propeller=1e4))
    a = pl.actuators
    assert a.position_saturated == (True, False, True)
    assert a.rate_saturated[0] and a.saturated[0] and not a.saturated[1]
    for _ in range(399):
        pl.step(ActuatorCommand(stern_plane=1.0, rudder=0.0, propeller=1e4))
    assert pl.actuators.stern_plane == pytest.approx(P0.fin_max)
    assert pl.actuators.saturation_counts[0] == 400
    assert pl.actuators.saturation_counts[1] == 0


def test_a_run_continues_from_a_logged_state_and_its_applied_actuators():
    """``reset(initial, actuators)`` resumes a run from one logged step (odom + actuators/state)
    exactly: the shaft is not spun up from rest and the fins are not slewed from neutral."""
    def cmd(k):
        return ActuatorCommand(0.1 * math.sin(k * 0.02), -0.05, N1500)
    init = VehicleState.from_euler([0, 0, 5], [0, 0.05, 0], [1.5, 0, 0, 0, 0, 0])
    pl = Plant(initial=init)
    logged, rest = None, []
    for k in range(400):
        if k == 200:
            a = pl.actuators
            logged = (pl.truth, (a.stern_plane, a.rudder, a.propeller))
        if k >= 200:
            rest.append(pl.truth.as_vector())
        pl.step(cmd(k))
    resumed = Plant()
    resumed.reset(logged[0], actuators=logged[1])
    assert resumed.actuators.propeller == logged[1][2]
    again = []
    for k in range(200, 400):
        again.append(resumed.truth.as_vector())
        resumed.step(cmd(k))
    np.testing.assert_allclose(again, rest, rtol=0, atol=1e-12)
    cold = Plant()
    cold.reset(logged[0])          # actuators neutral: the shaft starts from rest
    cold.step(cmd(200))
    assert cold.actuators.propeller < 0.1 * logged[1][2]
    with pytest.raises(ValueError, match='actuators'):
        Plant().reset(actuators=(0.0, float('nan'), 0.0))


def test_reset_reproduces_noisy_run_with_current():
    cur = CurrentModel(mean=[0.2, 0.1, 0.0], sigma=0.05, time_constant=5.0)
    noise = SensorNoise(depth_std=0.02, attitude_std=0.005, rate_std=0.002, velocity_std=0.01,
                        bias_std_depth=0.05)
    init = VehicleState.from_euler([0, 0, 5], [0, 0, 0], [1.5, 0, 0, 0, 0, 0])

    def run(pl):
        out = []
        for k in range(300):
            pl.step(ActuatorCommand(0.02 * math.sin(k * 0.01), -0.01, N1500))
            out.append(np.concatenate([pl.truth.as_vector(), pl.measure().as_vector()]))
        return np.array(out)
    pl = Plant(current=cur, noise=noise, seed=42, initial=init)
    a = run(pl)
    pl.reset()
    b = run(pl)
    np.testing.assert_array_equal(a, b)
    c = run(Plant(current=cur, noise=noise, seed=43, initial=init))
    assert not np.allclose(a, c)
    # measurement differs from truth; truth unaffected by how often measure() is called
    assert not np.allclose(a[:, 2], a[:, 15])
    pl2 = Plant(current=cur, noise=noise, seed=42, initial=init)
    for k in range(300):
        pl2.step(ActuatorCommand(0.02 * math.sin(k * 0.01), -0.01, N1500))
    np.testing.assert_array_equal(pl2.truth.as_vector(), a[-1, :13])


@pytest.mark.parametrize('kw, match', [
    ({'dt': 0.0}, 'dt'), ({'dt': float('nan')}, 'dt'), ({'dt': 1.0}, 'dt'),
    ({'seed': -1}, 'seed'), ({'seed': 1.5}, 'seed'), ({'current': 'strong'}, 'current'),
    ({'noise': 3}, 'noise'), ({'params': {}}, 'params'), ({'initial': np.zeros(13)}, 'initial'),
])
def test_plant_refuses_bad_construction(kw, match):
    with pytest.raises(ValueError, match=match):
        Plant(**kw)


def test_bad_commands_raise():
    pl = Plant()
    with pytest.raises(ValueError, match='ActuatorCommand'):
        pl.step((0.0, 0.0, 0.0))
    for bad in (float('nan'), float('inf'), 'x', None):
        with pytest.raises(ValueError, match='stern_plane'):
            ActuatorCommand(stern_plane=bad)


# ---- published behaviour ---------------------------------------------------------------------

def _turn(params, rudder_deg, t_end=30.0, dt=0.01, level=None):
    """Hold pitch with a test-harness PD on the stern plane (Prestero signs: +δs nose down),
    rudder step at t = 0 from straight level trim at 1500 rpm. Returns (t, ψ̇, state log)."""
    tp = level or trim_level(params, shaft_speed=N1500)
    init = VehicleState.from_euler([0, 0, 10], [tp.phi, tp.theta, 0.0],
                                   [tp.u, tp.v, tp.w, 0, 0, 0])
    pl = Plant(params, dt=dt, initial=init)
    rates, log = [], []
    for k in range(int(round(t_end / dt))):
        phi, th, _ = pl.truth.euler
        q, r = pl.truth.nu[4], pl.truth.nu[5]
        ds = tp.stern_plane + 3.0 * (th - tp.theta) + 1.5 * q
        pl.step(ActuatorCommand(ds, math.radians(rudder_deg), N1500))
        phi, th, _ = pl.truth.euler
        q, r = pl.truth.nu[4], pl.truth.nu[5]
        rates.append((q * math.sin(phi) + r * math.cos(phi)) / math.cos(th))
        log.append(pl.truth.as_vector())
    return np.array(rates), np.array(log)


def test_turning_rate_vs_published():
    # Prestero (2001) Ch. 8: δr = 4° gives ≈ 10°/s yaw rate (sea data and his simulation).
    # Our model, neutrally buoyant variant (W = B, so the pitch hold does not saturate the stern
    # plane; see test below), 1500 rpm: steady ψ̇ = -9.2°/s, i.e. 8 % below the published 10°/s;
    # the sign is Prestero's (+δr yaws to port). With the default W ≠ B and unlimited fins the
    # steady rate is -8.6°/s (-14 %).
    p = P0.replace(buoyancy=P0.weight)
    rates, _ = _turn(p, 4.0)
    steady = math.degrees(np.mean(rates[-1000:]))
    assert steady < 0
    assert abs(steady) == pytest.approx(10.0, rel=0.15)
    assert abs(steady) == pytest.approx(9.2, abs=0.15)


def test_prestero_buoyancy_cannot_hold_pitch_in_a_4deg_turn():
    # Why the defaults use the DSTO buoyancy/heave-drag pair: with Prestero's B = 308 N and
    # Z_ww = -131 and ±13.6° fins, level trim at 1500 rpm already needs δs = -12.4°, the turn's
    # speed loss pushes the stern plane into saturation and the pitch hold is lost (> 10° nose
    # down). The default vehicle keeps its pitch in the same turn.
    from auv_model.kinematics import quaternion_to_euler
    _, log = _turn(P0.replace(buoyancy=308.0, Z_ww=-131.0), 4.0)
    assert math.degrees(quaternion_to_euler(log[-1, 3:7])[1]) < -10.0
    _, log = _turn(P0, 4.0)
    assert abs(math.degrees(quaternion_to_euler(log[-1, 3:7])[1])) < 5.0


def test_mirror_image_turns():
    # Without propeller torque the model is symmetric under y → -y: +δr and -δr give mirror
    # images (y, φ, ψ, v, p, r flip sign; x, z, θ, u, w, q unchanged).
    p = P0.replace(k_torque=0.0, buoyancy=P0.weight)
    tp = trim_level(p, shaft_speed=N1500)
    _, plus = _turn(p, 4.0, t_end=20.0, level=tp)
    _, minus = _turn(p, -4.0, t_end=20.0, level=tp)
    mirror = np.array([1, -1, 1, 1, -1, 1, -1, 1, -1, 1, -1, 1, -1])
    np.testing.assert_allclose(minus, plus * mirror, atol=1e-9)
    # with the published propeller torque the two turns differ, but by less than 1 %
    pt = P0.replace(buoyancy=P0.weight)
    rp, _ = _turn(pt, 4.0, t_end=20.0)
    rm, _ = _turn(pt, -4.0, t_end=20.0)
    assert np.mean(rp[-500:]) < 0 < np.mean(rm[-500:])
    assert abs(np.mean(rp[-500:])) == pytest.approx(abs(np.mean(rm[-500:])), rel=0.01)


def test_full_model_passes_through_vertical():
    # Nose straight up and still pitching up: the body x-axis passes the vertical (its north
    # component changes sign) with finite, unit-norm quaternions -- no Euler singularity.
    init = VehicleState.from_euler([0, 0, 20], [0.0, math.radians(89.5), 0.0],
                                   [0.5, 0, 0, 0, 0.6, 0])
    pl = Plant(P0, dt=0.005, initial=init)
    north = []
    for _ in range(400):
        pl.step(ActuatorCommand())
        q = pl.truth.quaternion
        assert np.all(np.isfinite(pl.truth.as_vector()))
        assert abs(np.linalg.norm(q) - 1) < 1e-12
        north.append(quaternion_rotation(q)[0, 0])
        pl.truth.euler   # Euler output stays computable at θ ≈ 90°
    assert north[0] > 0 and min(north) < 0


def test_vehicle_without_thrust_drifts_with_the_current():
    # Neutrally buoyant, no thrust. (a) Moving with the water is an equilibrium: it stays.
    # (b) From rest, drag couples the hull to the water; with quadratic drag the relative speed
    # decays hyperbolically (≈ (m - X_udot)/(|X_uu| t)), not exponentially, so after 300 s it is
    # only below 0.1 m/s (from 0.36 m/s).
    p = P0.replace(buoyancy=P0.weight)
    vc = np.array([0.3, 0.2, 0.0])
    cur = CurrentModel(mean=vc)
    pl = Plant(p, dt=0.05, current=cur,
               initial=VehicleState([0, 0, 5], [1, 0, 0, 0], [0.3, 0.2, 0, 0, 0, 0]))
    for _ in range(200):
        pl.step(ActuatorCommand())
    np.testing.assert_allclose(pl.truth.position, [3.0, 2.0, 5.0], atol=1e-9)
    pl = Plant(p, dt=0.05, current=cur)
    rel = []
    neutral = ActuatorCommand()
    for k in range(int(300 / 0.05)):
        pl.step(neutral)
        if k % 20 == 19:
            v_ned = quaternion_rotation(pl.truth.quaternion) @ pl.truth.nu[:3]
            rel.append(np.linalg.norm(v_ned - vc))
    assert rel[-1] < 0.1 and rel[-1] < rel[len(rel) // 2] < rel[len(rel) // 10]
    np.testing.assert_allclose(pl.current_velocity, vc)
