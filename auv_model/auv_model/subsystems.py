# Copyright 2026 auv-adrc contributors
#
# Licensed under the Apache License, Version 2.0 (the "License");
# you may not use this file except in compliance with the License.
# You may obtain a copy of the License at
#
#     http://www.apache.org/licenses/LICENSE-2.0
#
# Unless required by applicable law or agreed to in writing, software
# distributed under the License is distributed on an "AS IS" BASIS,
# WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express or implied.
# See the License for the specific language governing permissions and
# limitations under the License.
"""
Decoupled speed / diving / steering models and the ADRC input gains b0 (Prestero 2001, Ch. 9).

The full model is linearised about straight, level flight at surge speed u0 (attitude zero,
ν0 = [u0, 0, 0, 0, 0, 0], fins neutral, shaft speed n0 that balances axial drag,
n0 = u0 √(|X_uu|/k_T)). The linearisation is computed **from the coefficients**, term by term
(the Coriolis terms are bilinear, so their Jacobian C(ν0) + [C(e_j) ν0]_j is exact; quadratic
drag contributes only 2 X_uu u0; lift u0·L; fins u0²·coefficient; propeller 2 k_T n0), then
multiplied by the full mass-matrix inverse. The tests check it against a central-difference
Jacobian of the nonlinear reference model and against the nonlinear small-input response.

Subsystems (the restriction of the 12-state Euler-angle linear model to their states):

* speed: x = [u], input shaft speed n [rad/s];
* diving: x = [w, q, θ, z], input δs [rad];
* steering: x = [v, r, ψ], input δr [rad].

ADRC gains (reference §3.h): ``b0_speed_thrust`` = ∂u̇/∂X_prop = (M⁻¹)₁₁ [m/s² per N];
``b0_speed_shaft`` = ∂u̇/∂n = 2 k_T n0 (M⁻¹)₁₁; ``b0_pitch`` = ∂q̇/∂δs with the full mass matrix
(the "coupled" value, −1.598 at 1.5 m/s, reference table) and ``b0_pitch_simple`` =
M_uuds u0²/(Iyy − M_q̇); ``b0_yaw`` / ``b0_yaw_simple`` likewise with N_uudr, Izz − N_ṙ;
``b0_depth3`` = −u0·b0_pitch (third-order depth loop, z⃛ ≈ −U q̇). Note that the coupled
b0_yaw includes the sway-roll coupling −m z_g of M and is −1.5943 at 1.5 m/s, 0.1 % below the
reference table's −1.596 (which used the sway-yaw block only).
"""
from __future__ import annotations

from dataclasses import dataclass
import math

from auv_model.dynamics import (added_mass_matrix, coriolis_added_mass, coriolis_rigid_body,
                                derivatives, mass_matrix)
from auv_model.kinematics import cross, euler_rate_matrix, euler_to_quaternion
from auv_msgs_py import frames

import numpy as np

__all__ = ['LinearSubsystem', 'Decoupled', 'decouple', 'linearize', 'trim', 'trim_level',
           'TrimPoint', 'shaft_speed_for', 'numerical_jacobian', 'EULER_STATES', 'INPUTS']

#: State order of the 12-state Euler-angle linear model.
EULER_STATES = ('x', 'y', 'z', 'phi', 'theta', 'psi', 'u', 'v', 'w', 'p', 'q', 'r')
#: Input order.
INPUTS = frames.ALL_JOINTS
_U0_MAX = 5.0


@dataclass(frozen=True)
class LinearSubsystem:
    """
    ẋ = A x + B u for one decoupled channel.

    Attributes
    ----------
    A : ndarray (n, n)
    B : ndarray (n, 1)
    states : tuple of str
        Names in :data:`EULER_STATES` order of appearance in ``A``.
    input : str
        One of :data:`INPUTS`.

    """

    A: np.ndarray
    B: np.ndarray
    states: tuple
    input: str  # noqa: A003 - public field (``Decoupled.diving.input``), documented above


@dataclass(frozen=True)
class Decoupled:
    """Result of :func:`decouple`: the three channels and the ADRC input gains at ``u0``."""

    speed: LinearSubsystem
    diving: LinearSubsystem
    steering: LinearSubsystem
    b0_speed_thrust: float      # [m/s^2 per N]
    b0_speed_shaft: float       # [m/s^2 per rad/s], linearised at n0
    b0_pitch: float             # [rad/s^2 per rad], full mass matrix ("coupled")
    b0_depth3: float            # [m/s^3 per rad] = -u0 * b0_pitch
    b0_yaw: float               # [rad/s^2 per rad], full mass matrix ("coupled")
    u0: float                   # operating surge speed [m/s]
    shaft_speed0: float = 0.0   # trim shaft speed n0 at u0 [rad/s]
    b0_pitch_simple: float = 0.0  # M_uuds u0^2 / (Iyy - M_qdot)
    b0_yaw_simple: float = 0.0    # N_uudr u0^2 / (Izz - N_rdot)


def _check_u0(u0):
    try:
        u0 = float(u0)
    except (TypeError, ValueError):
        raise ValueError(f'u0 must be a number, got {u0!r}') from None
    if not (math.isfinite(u0) and 0.0 < u0 <= _U0_MAX):
        raise ValueError(f'u0 must be in (0, {_U0_MAX}] m/s, got {u0!r}')
    return u0


def trim(params, shaft_speed, unit='rad/s'):
    """
    Steady straight-line surge speed [m/s] at a constant shaft speed.

    Balance of axial drag and thrust, X_uu u|u| + k_T n|n| = 0 (Prestero §4.6; reference
    §1.7), so u = sign(n) |n| √(k_T/|X_uu|). At 1500 rpm this gives 1.5436 m/s (Prestero: 1.51 m/s
    in Ch. 4, 1.54 m/s in Table 8.1). The small pitch and heave the net buoyancy (B − W, 3.3 N
    with the defaults) causes in the full model are neglected: the full level trim
    (:func:`trim_level`) gives 1.532 m/s at 1500 rpm, 0.7 % less.

    Parameters
    ----------
    params : Remus100Params
        The vehicle (``X_uu``, ``k_thrust``).
    shaft_speed : float
        Shaft speed in ``unit``.
    unit : {'rad/s', 'rpm'}
        Unit of ``shaft_speed``.

    """
    if unit not in ('rad/s', 'rpm'):
        raise ValueError(f"unit must be 'rad/s' or 'rpm', got {unit!r}")
    n = float(shaft_speed)
    if not math.isfinite(n):
        raise ValueError(f'shaft_speed must be finite, got {shaft_speed!r}')
    if unit == 'rpm':
        n *= 2.0 * math.pi / 60.0
    if params.X_uu >= 0.0:
        raise ValueError('X_uu: must be < 0 for a finite trim speed')
    return math.copysign(abs(n) * math.sqrt(params.k_thrust / -params.X_uu), n)


def shaft_speed_for(params, u0):
    """Shaft speed n0 [rad/s] balancing axial drag at ``u0`` (inverse of :func:`trim`)."""
    if params.X_uu >= 0.0:
        raise ValueError('X_uu: must be < 0 for a finite trim speed')
    return math.copysign(abs(u0) * math.sqrt(-params.X_uu / params.k_thrust), u0)


def _force_jacobians(p, u0, n0):
    """∂F/∂ν (6×6), ∂F/∂(φ,θ,ψ) (6×3), ∂F/∂(δs,δr,n) (6×3) at the operating point."""
    nu0 = np.array([u0, 0.0, 0.0, 0.0, 0.0, 0.0])
    j_nu = np.zeros((6, 6))
    for j in range(6):
        e = np.zeros(6)
        e[j] = 1.0
        # C(ν)ν is bilinear: d/dν_j = C(ν0) e_j + C(e_j) ν0 (exact), C = C_RB + C_A.
        for cfun in (coriolis_rigid_body, coriolis_added_mass):
            j_nu[:, j] -= cfun(p, nu0) @ e + cfun(p, e) @ nu0
    j_nu[0, 0] += 2.0 * p.X_uu * abs(u0)            # axial drag (Prestero §4.2)
    lift = np.zeros((6, 6))                          # body + fin lift (Prestero §4.4-4.5)
    lift[1, 1] = p.Y_uvl + p.Y_uvf
    lift[1, 5] = p.Y_urf
    lift[2, 2] = p.Z_uwl + p.Z_uwf
    lift[2, 4] = p.Z_uqf
    lift[4, 2] = p.M_uwl + p.M_uwf
    lift[4, 4] = p.M_uqf
    lift[5, 1] = p.N_uvl + p.N_uvf
    lift[5, 5] = p.N_urf
    j_nu += u0 * lift
    # Restoring forces −g at zero attitude: k = third row of J1 = (−sθ, cθ sφ, cθ cφ);
    # ∂k/∂φ = (0, 1, 0), ∂k/∂θ = (−1, 0, 0), ∂k/∂ψ = 0 (Prestero §4.1).
    j_eta = np.zeros((6, 3))
    w_, b_ = p.weight, p.buoyancy
    for col, dk in ((0, np.array([0.0, 1.0, 0.0])), (1, np.array([-1.0, 0.0, 0.0]))):
        j_eta[:3, col] = (w_ - b_) * dk
        j_eta[3:, col] = w_ * cross(p.r_g, dk) - b_ * cross(p.r_b, dk)
    uu = u0 * u0
    j_act = np.zeros((6, 3))
    j_act[2, 0] = p.Z_uuds * uu
    j_act[4, 0] = p.M_uuds * uu
    j_act[1, 1] = p.Y_uudr * uu
    j_act[5, 1] = p.N_uudr * uu
    j_act[0, 2] = 2.0 * p.k_thrust * abs(n0)
    j_act[3, 2] = 2.0 * p.k_torque * abs(n0)
    return j_nu, j_eta, j_act


def linearize(params, u0):
    """
    12-state linear model (A 12×12, B 12×3) at straight level flight, from the coefficients.

    States :data:`EULER_STATES`, inputs :data:`INPUTS`. Kinematics at zero attitude:
    ṗ = ν1 + [0, u0 ψ, −u0 θ], Euler rates = ω (Fossen 2021, Ch. 2; Prestero Eq. 3.1-3.5).
    """
    u0 = _check_u0(u0)
    p = params
    n0 = shaft_speed_for(p, u0)
    j_nu, j_eta, j_act = _force_jacobians(p, u0, n0)
    minv = np.linalg.inv(mass_matrix(p))
    a = np.zeros((12, 12))
    b = np.zeros((12, 3))
    a[0:3, 6:9] = np.eye(3)
    a[1, 5] = u0        # ẏ ≈ u0 ψ
    a[2, 4] = -u0       # ż ≈ −u0 θ
    a[3:6, 9:12] = np.eye(3)
    a[6:12, 6:12] = minv @ j_nu
    a[6:12, 3:6] = minv @ j_eta
    b[6:12, :] = minv @ j_act
    return a, b


def _sub(a, b, names, inp):
    idx = [EULER_STATES.index(s) for s in names]
    k = INPUTS.index(inp)
    return LinearSubsystem(a[np.ix_(idx, idx)].copy(), b[idx, k:k + 1].copy(), tuple(names), inp)


def decouple(params, u0):
    """
    Speed, diving and steering linear subsystems and ADRC gains at surge speed ``u0``.

    Parameters
    ----------
    params : Remus100Params
        The vehicle whose 6-DOF model is linearised.
    u0 : float
        Operating surge speed [m/s], 0 < u0 <= 5.

    Returns
    -------
    Decoupled

    Examples
    --------
    >>> from auv_model.params import Remus100Params
    >>> d = decouple(Remus100Params(), 1.5)
    >>> round(d.b0_pitch, 3)
    -1.598

    """
    u0 = _check_u0(u0)
    p = params
    a, b = linearize(p, u0)
    n0 = shaft_speed_for(p, u0)
    minv = np.linalg.inv(mass_matrix(p))
    m_a = added_mass_matrix(p)
    return Decoupled(
        speed=_sub(a, b, ('u',), 'propeller'),
        diving=_sub(a, b, ('w', 'q', 'theta', 'z'), 'stern_plane'),
        steering=_sub(a, b, ('v', 'r', 'psi'), 'rudder'),
        b0_speed_thrust=float(minv[0, 0]),
        b0_speed_shaft=float(b[6, 2]),
        b0_pitch=float(b[10, 0]),
        b0_depth3=float(-u0 * b[10, 0]),
        b0_yaw=float(b[11, 1]),
        u0=u0,
        shaft_speed0=float(n0),
        b0_pitch_simple=float(p.M_uuds * u0 * u0 / (p.Iyy + m_a[4, 4])),
        b0_yaw_simple=float(p.N_uudr * u0 * u0 / (p.Izz + m_a[5, 5])),
    )


def _euler_model(params, xi, act):
    """12-state Euler-angle form of the reference model (for the numerical Jacobian)."""
    phi, theta, psi = xi[3:6]
    x13 = np.concatenate([xi[0:3], euler_to_quaternion(phi, theta, psi), xi[6:12]])
    d = derivatives(0.0, x13, act, params)
    out = np.empty(12)
    out[0:3] = d[0:3]
    out[3:6] = euler_rate_matrix(phi, theta) @ xi[9:12]
    out[6:12] = d[7:13]
    return out


#: Depth of the operating point of the linearisations [m]: any depth where the hull is fully
#: submerged (the model does not depend on depth there; see ``dynamics.submerged_fraction``).
OPERATING_DEPTH = 10.0


def numerical_jacobian(params, u0, eps=1e-6):
    """Central-difference (A, B) of the nonlinear reference model at the same operating point."""
    u0 = _check_u0(u0)
    n0 = shaft_speed_for(params, u0)
    xi0 = np.zeros(12)
    xi0[2] = OPERATING_DEPTH
    xi0[6] = u0
    act0 = np.array([0.0, 0.0, n0])
    a = np.zeros((12, 12))
    b = np.zeros((12, 3))
    for j in range(12):
        d = np.zeros(12)
        d[j] = eps
        a[:, j] = (_euler_model(params, xi0 + d, act0) - _euler_model(params, xi0 - d, act0)) \
            / (2 * eps)
    for j in range(3):
        d = np.zeros(3)
        d[j] = eps * (1.0 if j < 2 else 100.0)
        b[:, j] = (_euler_model(params, xi0, act0 + d) - _euler_model(params, xi0, act0 - d)) \
            / (2 * d[j])
    return a, b


@dataclass(frozen=True)
class TrimPoint:
    """
    Steady straight and level flight of the full nonlinear model (see :func:`trim_level`).

    Attributes
    ----------
    u, v, w : float
        Body velocity [m/s].
    phi, theta : float
        Roll (from the propeller torque) and pitch [rad].
    stern_plane, rudder, propeller : float
        Actuator values [rad, rad, rad/s] that hold it.
    residual : float
        max |ν̇|, |ż| at the solution.
    fins_within_limits : bool
        Whether both fin angles are inside ±fin_max.

    """

    u: float
    v: float
    w: float
    phi: float
    theta: float
    stern_plane: float
    rudder: float
    propeller: float
    residual: float
    fins_within_limits: bool


def trim_level(params, u0=None, shaft_speed=None):
    """
    Full 6-DOF steady, straight, level flight (ν̇ = 0, p = q = r = 0, ż = 0).

    Give exactly one of ``u0`` [m/s] or ``shaft_speed`` [rad/s]; the other unknowns (v, w, φ, θ,
    δs, δr and u or n) are solved with ``scipy.optimize.least_squares`` on the reference model.
    Unlike :func:`trim` this includes the net buoyancy (B − W, 3.3 N with the defaults), the
    induced drag of the trimmed angle of attack and the propeller roll torque. With the defaults
    at 1.54 m/s the solution needs δs ≈ −3.3° (of ±13.6° available), 1507 rpm and sits at
    φ ≈ −5.4°, θ ≈ −1.0° (Prestero's B = 308 N and Z_ww = −131: δs ≈ −10.9°).
    """
    from scipy.optimize import least_squares

    if (u0 is None) == (shaft_speed is None):
        raise ValueError('trim_level: give exactly one of u0 or shaft_speed')
    if u0 is not None:
        u0 = _check_u0(u0)
        guess = np.array([0.0, 0.0, 0.0, 0.0, 0.0, 0.0, shaft_speed_for(params, u0)])
    else:
        shaft_speed = float(shaft_speed)
        if not (math.isfinite(shaft_speed) and shaft_speed > 0):
            raise ValueError(f'shaft_speed must be finite and > 0, got {shaft_speed!r}')
        guess = np.array([0.0, 0.0, 0.0, 0.0, 0.0, 0.0, trim(params, shaft_speed)])

    def resid(z):
        w, v, th, ph, ds, dr, free = z
        u, n = (u0, free) if u0 is not None else (free, shaft_speed)
        x = np.zeros(13)
        x[2] = OPERATING_DEPTH
        x[3:7] = euler_to_quaternion(ph, th, 0.0)
        x[7], x[8], x[9] = u, v, w
        d = derivatives(0.0, x, [ds, dr, n], params)
        return np.concatenate([d[7:13], [d[2]]])

    sol = least_squares(resid, guess, xtol=1e-15, ftol=1e-15, gtol=1e-15)
    w, v, th, ph, ds, dr, free = sol.x
    u, n = (u0, free) if u0 is not None else (free, shaft_speed)
    ok = abs(ds) <= params.fin_max and abs(dr) <= params.fin_max
    return TrimPoint(float(u), float(v), float(w), float(ph), float(th), float(ds), float(dr),
                     float(n), float(np.max(np.abs(sol.fun))), bool(ok))
