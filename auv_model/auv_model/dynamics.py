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
Reference 6-DOF dynamics of the REMUS 100, written term by term for reading.

The model is Fossen's vector form with Prestero's coefficients:

    M ν̇_r + C(ν_r) ν_r + D(ν_r) ν_r + g(η) = τ,        M = M_RB + M_A,  C = C_RB + C_A

where ν_r = ν − [R(q)ᵀ v_c ; 0] is the velocity relative to the ocean current v_c (NED). For a
current that is constant over the integration step and irrotational, the rigid-body terms may be
written in ν_r as well (Fossen 2021, Ch. 10, irrotational constant current property), so

    ν̇ = ν̇_r + [−ω × R(q)ᵀ v_c ; 0],   ṗ = R(q) ν_1,   q̇ = T(q) ω.

Expanded, the six right-hand sides are exactly Prestero's App. E equations (reference §1.4) with
x_b = 0; the terms are grouped here by their physical origin so that each can be switched off
(see :class:`ModelTerms`, used by the energy tests). This module is the *reference*; the
compiled hot path is :mod:`auv_model.fast` and is tested against it to 1e-10.

Validation against Prestero's published figures (tests in ``tests/unit/auv_model``):

* steady speed at 1500 rpm: 1.5436 m/s from the drag/thrust balance (published 1.51 / 1.54 m/s);
  the full level trim of the default vehicle (3.3 N positively buoyant, DSTO weight and buoyancy,
  :mod:`auv_model.params`) reaches 1.532 m/s and needs δs = −3.4° of the ±13.6° available
  (Prestero's own B = 308 N needed about −11°);
* roll at 1500 rpm from the propeller torque: −5.29° (neutral buoyancy), published −5.3°;
* turning: δr = +4° gives ψ̇ = −9.2°/s (neutral-buoyancy variant with a pitch hold), published
  ≈ 10°/s (−8 %); with W ≠ B the stern plane saturates during the turn and pitch is lost. The
  straight line is course-unstable, so this is mostly the unstable sway-yaw mode: see
  :mod:`auv_model.stability` and ``docs/model_stability.md`` for the rudder response around the
  trim and the other published figures;
* free ascent (no thrust, fins neutral): 0.266 m/s vs √((B − W)/|Z_ww|) = 0.262 m/s.

References
----------
.. [1] T. Prestero, MS thesis, MIT/WHOI, 2001: §3 (rigid-body dynamics), §4.1 (hydrostatics),
   §4.2 (axial drag, crossflow drag), §4.3 (added mass), §4.4 (body lift and Munk moment),
   §4.5 (fin lift), §4.6 (propulsion), App. B/C (coefficients), App. E (simulator code).
.. [2] T. I. Fossen, *Handbook of Marine Craft Hydrodynamics and Motion Control*, 2nd ed.,
   Wiley, 2021: Ch. 3 (M_RB, C_RB), Ch. 4 (restoring forces g(η)), Ch. 6 (added mass M_A and
   its Coriolis matrix C_A), Ch. 10 (ocean currents, relative velocity).

"""
from __future__ import annotations

from dataclasses import dataclass
import functools

from auv_model.kinematics import cross, quaternion_rate_matrix, quaternion_rotation, smtrx
from auv_model.state import N_ACT, N_STATE, NU, NU1, POS, QUAT

import numpy as np

__all__ = [
    'ModelTerms', 'ALL_TERMS', 'rigid_body_mass_matrix', 'added_mass_matrix', 'mass_matrix',
    'coriolis_rigid_body', 'coriolis_added_mass', 'damping_forces', 'lift_forces',
    'restoring_forces', 'control_forces', 'generalized_forces', 'derivatives',
]


@dataclass(frozen=True)
class ModelTerms:
    """Switches for the force groups of :func:`derivatives` (all on for the real model)."""

    coriolis: bool = True    # C_RB(ν_r)ν_r + C_A(ν_r)ν_r
    damping: bool = True     # quadratic axial and crossflow drag
    lift: bool = True        # body lift and fin lift from body motion (u·v, u·w, u·q, u·r)
    restoring: bool = True   # g(η): weight and buoyancy
    control: bool = True     # fin deflection and propeller thrust/torque


ALL_TERMS = ModelTerms()


def rigid_body_mass_matrix(p):
    """
    M_RB about the origin (CB): [[m I, −m S(r_g)], [m S(r_g), I_o]] (Fossen 2021, Ch. 3).

    Prestero's inertias are about the CB (Table 2.3) with zero products of inertia.
    """
    m = p.mass
    s = smtrx(p.r_g)
    out = np.zeros((6, 6))
    out[:3, :3] = m * np.eye(3)
    out[:3, 3:] = -m * s
    out[3:, :3] = m * s
    out[3:, 3:] = np.diag([p.Ixx, p.Iyy, p.Izz])
    return out


def added_mass_matrix(p):
    """
    M_A = −[∂τ/∂ν̇] with Prestero's added masses (Prestero §4.3, Table C.5).

    Non-zero entries: the diagonal, Y_ṙ / N_v̇ (sway–yaw) and Z_q̇ / M_ẇ (heave–pitch).
    """
    out = -np.diag([p.X_udot, p.Y_vdot, p.Z_wdot, p.K_pdot, p.M_qdot, p.N_rdot])
    out[1, 5] = -p.Y_rdot
    out[5, 1] = -p.N_vdot
    out[2, 4] = -p.Z_qdot
    out[4, 2] = -p.M_wdot
    return out


def mass_matrix(p):
    """M = M_RB + M_A (Prestero App. E mass matrix, reference §1.4)."""
    return rigid_body_mass_matrix(p) + added_mass_matrix(p)


@functools.lru_cache(maxsize=64)
def _mass_matrix_cached(p):
    m = mass_matrix(p)
    m.setflags(write=False)
    return m


def coriolis_rigid_body(p, nu):
    """
    C_RB(ν), linear-velocity-independent form (Fossen 2021, Ch. 3).

    C_RB = [[m S(ν2), −m S(ν2) S(r_g)], [m S(r_g) S(ν2), −S(I_o ν2)]]. With this form the rigid
    body terms can be evaluated with the relative velocity ν_r when the current is irrotational
    and constant (Fossen 2021, Ch. 10). Expanded, C_RB ν gives Prestero's ±m terms (App. E).
    """
    m = p.mass
    w = np.asarray(nu, dtype=float)[3:]
    sw = smtrx(w)
    sg = smtrx(p.r_g)
    out = np.zeros((6, 6))
    out[:3, :3] = m * sw
    out[:3, 3:] = -m * sw @ sg
    out[3:, :3] = m * sg @ sw
    out[3:, 3:] = -smtrx(np.diag([p.Ixx, p.Iyy, p.Izz]) @ w)
    return out


def coriolis_added_mass(p, nu_r):
    """
    C_A(ν_r) from M_A (Fossen 2021, Ch. 6, added-mass Coriolis theorem).

    C_A = [[0, −S(A11 ν1 + A12 ν2)], [−S(A11 ν1 + A12 ν2), −S(A21 ν1 + A22 ν2)]] with the
    symmetrised M_A. It contains the Munk moment (M_uwa, N_uva of Prestero §4.4, C.8) and every
    added-mass cross term of Prestero §4.3 (X_wq … N_ura, C.6/C.8). Skew-symmetric for all ν.
    """
    a = added_mass_matrix(p)
    a = 0.5 * (a + a.T)
    nu_r = np.asarray(nu_r, dtype=float)
    a1 = a[:3, :3] @ nu_r[:3] + a[:3, 3:] @ nu_r[3:]
    a2 = a[3:, :3] @ nu_r[:3] + a[3:, 3:] @ nu_r[3:]
    out = np.zeros((6, 6))
    out[:3, 3:] = -smtrx(a1)
    out[3:, :3] = -smtrx(a1)
    out[3:, 3:] = -smtrx(a2)
    return out


def damping_forces(p, nu_r):
    """
    Quadratic drag as a *force* vector (right-hand side sign), i.e. −D_q(ν_r) ν_r.

    Axial drag X_uu u|u| (Prestero §4.2.1); crossflow drag Y_vv v|v| + Y_rr r|r|,
    Z_ww w|w| + Z_qq q|q|, M_ww w|w| + M_qq q|q|, N_vv v|v| + N_rr r|r| (Prestero §4.2.2); rolling
    drag K_pp p|p| (Prestero §4.2.3). Coefficients from App. B (adjusted).
    """
    u, v, w, pr, q, r = np.asarray(nu_r, dtype=float)
    return np.array([
        p.X_uu * u * abs(u),
        p.Y_vv * v * abs(v) + p.Y_rr * r * abs(r),
        p.Z_ww * w * abs(w) + p.Z_qq * q * abs(q),
        p.K_pp * pr * abs(pr),
        p.M_ww * w * abs(w) + p.M_qq * q * abs(q),
        p.N_vv * v * abs(v) + p.N_rr * r * abs(r),
    ])


def lift_forces(p, nu_r):
    """
    Body lift and fin lift from body motion as a force vector (right-hand side sign).

    Body lift (Prestero §4.4, Table C.4): Y_uvl uv, Z_uwl uw, M_uwl uw, N_uvl uv. Fin lift due to
    the fins' angle of attack from v, w, q, r (Prestero §4.5, Table C.10): Y_uvf uv, Y_urf ur,
    Z_uwf uw, Z_uqf uq, M_uwf uw, M_uqf uq, N_uvf uv, N_urf ur. The Munk moment is in C_A.
    """
    u, v, w, _, q, r = np.asarray(nu_r, dtype=float)
    return np.array([
        0.0,
        (p.Y_uvl + p.Y_uvf) * u * v + p.Y_urf * u * r,
        (p.Z_uwl + p.Z_uwf) * u * w + p.Z_uqf * u * q,
        0.0,
        (p.M_uwl + p.M_uwf) * u * w + p.M_uqf * u * q,
        (p.N_uvl + p.N_uvf) * u * v + p.N_urf * u * r,
    ])


def submerged_fraction(depth, diameter):
    """
    Fraction of the hull under water when its centre of buoyancy is at ``depth`` [m].

    Not in Prestero (his model is always submerged): a simple surface model so that the buoyant
    vehicle floats at the surface instead of flying out of the water when it surfaces (the REMUS
    failsafe). Convention: depth 0 is where the hull is just awash (fully submerged for
    ``depth >= 0``, so every submerged analysis at z = 0 is unaffected); above it the hull, of
    height ``diameter``, emerges linearly and is dry at ``depth = -d``. The buoyancy is scaled by
    this fraction; the hydrodynamic coefficients are not (a surfaced vehicle is not a manoeuvring
    case of this model). With W/B = 0.989 the vehicle floats at depth ≈ -0.002 m, i.e. at 0.
    """
    return min(max(1.0 + depth / diameter, 0.0), 1.0)


def restoring_forces(p, rot, depth=np.inf):
    """
    g(η) (left-hand side sign) from the body→NED rotation ``rot`` (Fossen 2021, Ch. 4).

    f_G = Rᵀ[0, 0, W], f_B = −Rᵀ[0, 0, B], g = −[f_G + f_B ; r_g × f_G + r_b × f_B]. With
    R = J1(φ, θ, ψ) this is Prestero's §4.1 hydrostatics (X_HS = −(W − B) sin θ, …). Near the
    surface B is scaled by :func:`submerged_fraction` of ``depth``.
    """
    k = np.asarray(rot, dtype=float)[2, :]   # third row of R = Rᵀ e3
    f_g = p.weight * k
    f_b = -p.buoyancy * submerged_fraction(depth, p.diameter) * k
    return -np.concatenate([f_g + f_b, cross(p.r_g, f_g) + cross(p.r_b, f_b)])


def control_forces(p, nu_r, act):
    """
    τ from fins and propeller (Prestero §4.5 fin lift, §4.6 propulsion; reference §1.7).

    Fins: Y = Y_uudr u² δr, Z = Z_uuds u² δs, M = M_uuds u² δs, N = N_uudr u² δr with u the
    relative surge speed (Prestero's signs: +δs nose down, +δr yaw to port). Propeller:
    X = k_T n|n|, K = k_Q n|n| with n the shaft speed [rad/s].
    """
    ds, dr, n = np.asarray(act, dtype=float)
    uu = float(nu_r[0]) ** 2
    return np.array([
        p.k_thrust * n * abs(n),
        p.Y_uudr * uu * dr,
        p.Z_uuds * uu * ds,
        p.k_torque * n * abs(n),
        p.M_uuds * uu * ds,
        p.N_uudr * uu * dr,
    ])


def generalized_forces(p, nu_r, rot, act, terms=ALL_TERMS, depth=np.inf):
    """Right-hand side F = τ − C(ν_r)ν_r − D(ν_r)ν_r − g(η) (so that M ν̇_r = F)."""
    f = np.zeros(6)
    if terms.control:
        f += control_forces(p, nu_r, act)
    if terms.coriolis:
        f -= coriolis_rigid_body(p, nu_r) @ nu_r + coriolis_added_mass(p, nu_r) @ nu_r
    if terms.damping:
        f += damping_forces(p, nu_r)
    if terms.lift:
        f += lift_forces(p, nu_r)
    if terms.restoring:
        f -= restoring_forces(p, rot, depth)
    return f


def _check(x, u, current_ned):
    x = np.asarray(x, dtype=float)
    if x.shape != (N_STATE,):
        raise ValueError(f'derivatives: x must have shape ({N_STATE},), got {x.shape}')
    u = np.asarray(u, dtype=float)
    if u.shape != (N_ACT,):
        raise ValueError(f'derivatives: u must have shape ({N_ACT},) [ds, dr, n], got {u.shape}')
    vc = np.zeros(3) if current_ned is None else np.asarray(current_ned, dtype=float)
    if vc.shape != (3,):
        raise ValueError(f'derivatives: current_ned must have shape (3,), got {vc.shape}')
    for name, a in (('x', x), ('u', u), ('current_ned', vc)):
        if not np.all(np.isfinite(a)):
            raise ValueError(f'derivatives: {name} must be finite')
    qn = float(np.linalg.norm(x[QUAT]))
    if not 0.5 < qn < 1.5:
        raise ValueError(f'derivatives: quaternion norm {qn} is far from 1')
    return x, u, vc


def derivatives(t, x, u, params, current_ned=None, terms=ALL_TERMS):
    """
    ẋ of the 13-state model (python-control style ``updfcn(t, x, u, params)``).

    Parameters
    ----------
    t : float
        Time [s] (the model is time-invariant; kept for the integrator signature).
    x : array_like, shape (13,)
        ``[x, y, z, η, ε1, ε2, ε3, u, v, w, p, q, r]`` (see :mod:`auv_model.state`).
    u : array_like, shape (3,)
        Actual actuator values ``[δs, δr, n]`` [rad, rad, rad/s].
    params : Remus100Params
        The vehicle's rigid-body, hydrodynamic and actuator coefficients.
    current_ned : array_like, shape (3,), optional
        Ocean current velocity in NED [m/s], constant over the step; None = no current.
    terms : ModelTerms
        Force groups to include (tests only).

    Returns
    -------
    ndarray, shape (13,)
        A new array; the inputs are not modified. The quaternion derivative is T(q)ω without a
        normalisation term: normalise after each step (see :mod:`auv_model.integrators`).

    """
    x, u, vc = _check(x, u, current_ned)
    q = x[QUAT] / np.linalg.norm(x[QUAT])
    rot = quaternion_rotation(q)
    nu = x[NU]
    v_c_body = rot.T @ vc                                   # current in body axes
    nu_r = nu - np.concatenate([v_c_body, np.zeros(3)])     # Fossen 2021, Ch. 10
    force = generalized_forces(params, nu_r, rot, u, terms, depth=x[2])
    nu_r_dot = np.linalg.solve(_mass_matrix_cached(params), force)
    omega = nu[3:]
    xdot = np.empty(N_STATE)
    xdot[POS] = rot @ nu[:3]                                # ṗ = R(q) ν1 (Fossen Ch. 2)
    xdot[QUAT] = quaternion_rate_matrix(q) @ omega          # q̇ = T(q) ω (Fossen Ch. 2)
    xdot[NU] = nu_r_dot
    xdot[NU1] += -cross(omega, v_c_body)                 # d/dt (Rᵀ v_c) for constant v_c
    # (irrotational current: ω_r = ω, so the angular rows need no correction)
    return xdot
