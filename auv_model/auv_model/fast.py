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
Compiled hot path (numba ``@njit(cache=True)``), same equations as :mod:`auv_model.dynamics`.

The reference module is written for reading, with matrices; this one expands every product into
scalars, precomputes M⁻¹ once per parameter set, and allocates nothing inside the derivative.
The tests assert that :func:`derivatives_fast` and :func:`rk4_step_fast` agree with the
reference to 1e-10 on random states, inputs and currents.

Parameters are passed as a flat ``float64`` array made by :func:`pack_params` (layout ``P_*``
below), so that :mod:`auv_model.batch` can give every vehicle its own parameter row.

Actuator update (first-order servo with position and rate limits, Prestero 2001 fin limits,
HoloOcean rate / time constant; reference §1.8) is in :func:`actuator_update_fast`; one plant step
(:func:`plant_step_fast`) is: actuators first, then one RK4 step with the new actuator values
held constant, then quaternion normalisation.
"""
from __future__ import annotations

import math

from auv_model.dynamics import mass_matrix

import numba
import numpy as np

__all__ = [
    'pack_params', 'N_PARAMS', 'derivatives_fast', 'rk4_step_fast', 'actuator_update_fast',
    'plant_step_fast', 'gauss_markov_fast',
]

# ---- packed-parameter layout ------------------------------------------------------------
P_M, P_XG, P_YG, P_ZG, P_XB, P_YB, P_ZB, P_IXX, P_IYY, P_IZZ, P_W, P_B = range(12)
(P_XUD, P_YVD, P_YRD, P_ZWD, P_ZQD, P_KPD, P_MWD, P_MQD, P_NVD, P_NRD) = range(12, 22)
(P_XUU, P_YVV, P_YRR, P_ZWW, P_ZQQ, P_KPP, P_MWW, P_MQQ, P_NVV, P_NRR) = range(22, 32)
(P_YUV, P_YUR, P_ZUW, P_ZUQ, P_MUW, P_MUQ, P_NUV, P_NUR) = range(32, 40)
P_YUUDR, P_ZUUDS, P_MUUDS, P_NUUDR, P_KT, P_KQ = range(40, 46)
P_FINMAX, P_FINRATE, P_FINT, P_NMAX, P_NT = range(46, 51)
P_MINV = 51                     # 36 entries, row-major M⁻¹
P_MINV_SPARSE = P_MINV + 36     # 1.0 when M⁻¹ has no (u, w, q) x (v, p, r) coupling (y_g = 0)
# derived constants, precomputed once per parameter set
P_MXG, P_MYG, P_MZG = P_MINV_SPARSE + 1, P_MINV_SPARSE + 2, P_MINV_SPARSE + 3   # m r_g
P_GBX, P_GBY, P_GBZ = P_MINV_SPARSE + 4, P_MINV_SPARSE + 5, P_MINV_SPARSE + 6   # r_g W − r_b B
P_A26, P_A35 = P_MINV_SPARSE + 7, P_MINV_SPARSE + 8     # symmetrised off-diagonal M_A entries
P_DIAM = P_MINV_SPARSE + 9     # hull diameter, for the surface model (dynamics.submerged_fraction)
N_PARAMS = P_MINV_SPARSE + 10

#: LLVM fast-math flags: re-association, contraction (FMA), reciprocal and signed-zero
#: relaxations only -- *not* 'nnan'/'ninf', so NaN and inf still propagate and are detected.
_FASTMATH = {'contract', 'arcp', 'nsz', 'reassoc'}


def pack_params(p):
    """Flat float64 array of ``p`` (a :class:`~auv_model.params.Remus100Params`), layout P_*."""
    out = np.empty(N_PARAMS)
    out[:P_MINV] = [
        p.mass, p.x_g, p.y_g, p.z_g, p.x_b, p.y_b, p.z_b, p.Ixx, p.Iyy, p.Izz, p.weight,
        p.buoyancy,
        p.X_udot, p.Y_vdot, p.Y_rdot, p.Z_wdot, p.Z_qdot, p.K_pdot, p.M_wdot, p.M_qdot,
        p.N_vdot, p.N_rdot,
        p.X_uu, p.Y_vv, p.Y_rr, p.Z_ww, p.Z_qq, p.K_pp, p.M_ww, p.M_qq, p.N_vv, p.N_rr,
        p.Y_uvl + p.Y_uvf, p.Y_urf, p.Z_uwl + p.Z_uwf, p.Z_uqf, p.M_uwl + p.M_uwf, p.M_uqf,
        p.N_uvl + p.N_uvf, p.N_urf,
        p.Y_uudr, p.Z_uuds, p.M_uuds, p.N_uudr, p.k_thrust, p.k_torque,
        p.fin_max, p.fin_rate_max, p.fin_time_constant, p.shaft_speed_max,
        p.shaft_time_constant,
    ]
    minv = np.linalg.inv(mass_matrix(p))
    out[P_MINV:P_MINV + 36] = minv.reshape(-1)
    lon, lat = [0, 2, 4], [1, 3, 5]
    # longitudinal/lateral blocks decouple exactly for a port-starboard symmetric body (y_g = 0)
    out[P_MINV_SPARSE] = float(not np.any(minv[np.ix_(lon, lat)]) and
                               not np.any(minv[np.ix_(lat, lon)]))
    m = p.mass
    out[P_MXG], out[P_MYG], out[P_MZG] = m * p.x_g, m * p.y_g, m * p.z_g
    out[P_GBX] = p.x_g * p.weight - p.x_b * p.buoyancy
    out[P_GBY] = p.y_g * p.weight - p.y_b * p.buoyancy
    out[P_GBZ] = p.z_g * p.weight - p.z_b * p.buoyancy
    out[P_A26] = -0.5 * (p.Y_rdot + p.N_vdot)
    out[P_A35] = -0.5 * (p.Z_qdot + p.M_wdot)
    out[P_DIAM] = p.diameter
    return out


@numba.njit(cache=True, fastmath=_FASTMATH, nogil=True)
def _deriv_into(x, ds, dr, n, P, vcx, vcy, vcz, out):
    """Write ẋ into ``out`` (13,). Same terms and order of grouping as dynamics.derivatives."""
    # --- attitude: normalised quaternion and R(q) (Fossen 2021, Ch. 2) ---
    inv = 1.0 / math.sqrt(x[3] * x[3] + x[4] * x[4] + x[5] * x[5] + x[6] * x[6])
    eta = x[3] * inv
    e1 = x[4] * inv
    e2 = x[5] * inv
    e3 = x[6] * inv
    r11 = 1.0 - 2.0 * (e2 * e2 + e3 * e3)
    r12 = 2.0 * (e1 * e2 - e3 * eta)
    r13 = 2.0 * (e1 * e3 + e2 * eta)
    r21 = 2.0 * (e1 * e2 + e3 * eta)
    r22 = 1.0 - 2.0 * (e1 * e1 + e3 * e3)
    r23 = 2.0 * (e2 * e3 - e1 * eta)
    r31 = 2.0 * (e1 * e3 - e2 * eta)
    r32 = 2.0 * (e2 * e3 + e1 * eta)
    r33 = 1.0 - 2.0 * (e1 * e1 + e2 * e2)
    u = x[7]
    v = x[8]
    w = x[9]
    p = x[10]
    q = x[11]
    r = x[12]
    # --- relative velocity: ν_r = ν − [Rᵀ v_c; 0] ---
    has_current = vcx != 0.0 or vcy != 0.0 or vcz != 0.0
    if has_current:
        cbx = r11 * vcx + r21 * vcy + r31 * vcz
        cby = r12 * vcx + r22 * vcy + r32 * vcz
        cbz = r13 * vcx + r23 * vcy + r33 * vcz
    else:
        cbx = 0.0
        cby = 0.0
        cbz = 0.0
    ur = u - cbx
    vr = v - cby
    wr = w - cbz
    m = P[P_M]
    mxg = P[P_MXG]
    myg = P[P_MYG]
    mzg = P[P_MZG]
    # --- τ: propeller and fins (Prestero §4.5, §4.6) ---
    uu = ur * ur
    nn = n * abs(n)
    f0 = P[P_KT] * nn
    f1 = P[P_YUUDR] * uu * dr
    f2 = P[P_ZUUDS] * uu * ds
    f3 = P[P_KQ] * nn
    f4 = P[P_MUUDS] * uu * ds
    f5 = P[P_NUUDR] * uu * dr
    # --- −C_RB(ν_r)ν_r = [−m ω×v + ω×(m r_g×ω) ; −m r_g×(ω×v) + (Iω)×ω] ---
    wxv0 = q * wr - r * vr
    wxv1 = r * ur - p * wr
    wxv2 = p * vr - q * ur
    gxw0 = myg * r - mzg * q
    gxw1 = mzg * p - mxg * r
    gxw2 = mxg * q - myg * p
    f0 += -m * wxv0 + (q * gxw2 - r * gxw1)
    f1 += -m * wxv1 + (r * gxw0 - p * gxw2)
    f2 += -m * wxv2 + (p * gxw1 - q * gxw0)
    f3 += -(myg * wxv2 - mzg * wxv1)
    f4 += -(mzg * wxv0 - mxg * wxv2)
    f5 += -(mxg * wxv1 - myg * wxv0)
    ip = P[P_IXX] * p
    iq = P[P_IYY] * q
    ir = P[P_IZZ] * r
    f3 += iq * r - ir * q
    f4 += ir * p - ip * r
    f5 += ip * q - iq * p
    # --- −C_A(ν_r)ν_r = [a1×ω ; a1×v + a2×ω], A symmetrised M_A (Fossen 2021, Ch. 6) ---
    a26 = P[P_A26]
    a35 = P[P_A35]
    a10 = -P[P_XUD] * ur
    a11 = -P[P_YVD] * vr + a26 * r
    a12 = -P[P_ZWD] * wr + a35 * q
    a20 = -P[P_KPD] * p
    a21 = a35 * wr - P[P_MQD] * q
    a22 = a26 * vr - P[P_NRD] * r
    f0 += a11 * r - a12 * q
    f1 += a12 * p - a10 * r
    f2 += a10 * q - a11 * p
    f3 += (a11 * wr - a12 * vr) + (a21 * r - a22 * q)
    f4 += (a12 * ur - a10 * wr) + (a22 * p - a20 * r)
    f5 += (a10 * vr - a11 * ur) + (a20 * q - a21 * p)
    # --- quadratic drag (Prestero §4.2) ---
    f0 += P[P_XUU] * ur * abs(ur)
    f1 += P[P_YVV] * vr * abs(vr) + P[P_YRR] * r * abs(r)
    f2 += P[P_ZWW] * wr * abs(wr) + P[P_ZQQ] * q * abs(q)
    f3 += P[P_KPP] * p * abs(p)
    f4 += P[P_MWW] * wr * abs(wr) + P[P_MQQ] * q * abs(q)
    f5 += P[P_NVV] * vr * abs(vr) + P[P_NRR] * r * abs(r)
    # --- body and fin lift (Prestero §4.4, §4.5) ---
    f1 += P[P_YUV] * ur * vr + P[P_YUR] * ur * r
    f2 += P[P_ZUW] * ur * wr + P[P_ZUQ] * ur * q
    f4 += P[P_MUW] * ur * wr + P[P_MUQ] * ur * q
    f5 += P[P_NUV] * ur * vr + P[P_NUR] * ur * r
    # --- −g(η) = [f_G + f_B ; r_g×f_G + r_b×f_B] (Fossen 2021, Ch. 4) ---
    frac = min(max(1.0 + x[2] / P[P_DIAM], 0.0), 1.0)   # dynamics.submerged_fraction
    if frac == 1.0:
        wb = P[P_W] - P[P_B]
        gbx = P[P_GBX]
        gby = P[P_GBY]
        gbz = P[P_GBZ]
    else:
        bf = P[P_B] * frac
        wb = P[P_W] - bf
        gbx = P[P_XG] * P[P_W] - P[P_XB] * bf
        gby = P[P_YG] * P[P_W] - P[P_YB] * bf
        gbz = P[P_ZG] * P[P_W] - P[P_ZB] * bf
    f0 += wb * r31
    f1 += wb * r32
    f2 += wb * r33
    f3 += gby * r33 - gbz * r32
    f4 += gbz * r31 - gbx * r33
    f5 += gbx * r32 - gby * r31
    # --- ν̇_r = M⁻¹ F ; ν̇ = ν̇_r − ω × v_c,body ---
    k = P_MINV
    if P[P_MINV_SPARSE] != 0.0:   # block structure: (u, w, q) and (v, p, r) rows only
        out[7] = P[k] * f0 + P[k + 2] * f2 + P[k + 4] * f4
        out[9] = P[k + 12] * f0 + P[k + 14] * f2 + P[k + 16] * f4
        out[11] = P[k + 24] * f0 + P[k + 26] * f2 + P[k + 28] * f4
        out[8] = P[k + 7] * f1 + P[k + 9] * f3 + P[k + 11] * f5
        out[10] = P[k + 19] * f1 + P[k + 21] * f3 + P[k + 23] * f5
        out[12] = P[k + 31] * f1 + P[k + 33] * f3 + P[k + 35] * f5
    else:
        for i in range(6):
            k = P_MINV + 6 * i
            out[7 + i] = (P[k] * f0 + P[k + 1] * f1 + P[k + 2] * f2 + P[k + 3] * f3
                          + P[k + 4] * f4 + P[k + 5] * f5)
    if has_current:
        out[7] -= q * cbz - r * cby
        out[8] -= r * cbx - p * cbz
        out[9] -= p * cby - q * cbx
    # --- kinematics: ṗ = R ν1, q̇ = T(q) ω ---
    out[0] = r11 * u + r12 * v + r13 * w
    out[1] = r21 * u + r22 * v + r23 * w
    out[2] = r31 * u + r32 * v + r33 * w
    out[3] = 0.5 * (-e1 * p - e2 * q - e3 * r)
    out[4] = 0.5 * (eta * p - e3 * q + e2 * r)
    out[5] = 0.5 * (e3 * p + eta * q - e1 * r)
    out[6] = 0.5 * (-e2 * p + e1 * q + eta * r)


@numba.njit(cache=True, nogil=True)
def derivatives_fast(x, act, P, vc):
    """ẋ (new array) of state ``x`` (13,), actuators ``act`` (3,), ``P``, current ``vc`` (3,)."""
    out = np.empty(13)
    _deriv_into(x, act[0], act[1], act[2], P, vc[0], vc[1], vc[2], out)
    return out


@numba.njit(cache=True, fastmath=_FASTMATH, nogil=True)
def _rk4_into(x, ds, dr, n, P, vcx, vcy, vcz, dt, out, k1, k2, k3, k4, tmp):
    """Classical RK4 step into ``out`` followed by quaternion normalisation."""
    _deriv_into(x, ds, dr, n, P, vcx, vcy, vcz, k1)
    h2 = 0.5 * dt
    for i in range(13):
        tmp[i] = x[i] + h2 * k1[i]
    _deriv_into(tmp, ds, dr, n, P, vcx, vcy, vcz, k2)
    for i in range(13):
        tmp[i] = x[i] + h2 * k2[i]
    _deriv_into(tmp, ds, dr, n, P, vcx, vcy, vcz, k3)
    for i in range(13):
        tmp[i] = x[i] + dt * k3[i]
    _deriv_into(tmp, ds, dr, n, P, vcx, vcy, vcz, k4)
    h6 = dt / 6.0
    for i in range(13):
        out[i] = x[i] + h6 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
    inv = 1.0 / math.sqrt(out[3] * out[3] + out[4] * out[4] + out[5] * out[5]
                          + out[6] * out[6])
    for i in range(3, 7):
        out[i] *= inv


@numba.njit(cache=True, nogil=True)
def rk4_step_fast(x, act, P, vc, dt):
    """One RK4 step of length ``dt`` with ``act`` held constant; returns a new normalised state."""
    out = np.empty(13)
    w = np.empty((5, 13))       # RK4 work rows (one allocation)
    _rk4_into(x, act[0], act[1], act[2], P, vc[0], vc[1], vc[2], dt, out, w[0], w[1], w[2],
              w[3], w[4])
    return out


@numba.njit(cache=True, nogil=True)
def _servo(a, c, amax, rate, alpha, dt):
    """
    First-order servo with position clip and rate limit: (new value, pos_sat, rate_sat).

    ``alpha`` = 1 − exp(−dt/T) (exact discretisation of the first-order lag); ``rate`` <= 0
    disables the rate limit.
    """
    pos_sat = c > amax or c < -amax
    cs = min(max(c, -amax), amax)
    d = (cs - a) * alpha
    rate_sat = False
    if rate > 0.0:
        lim = rate * dt
        if d > lim:
            d = lim
            rate_sat = True
        elif d < -lim:
            d = -lim
            rate_sat = True
    return a + d, pos_sat, rate_sat


@numba.njit(cache=True, nogil=True)
def _alphas(P, dt):
    """(1 − e^{−dt/T_δ}, 1 − e^{−dt/T_n}) for the packed parameters ``P``."""
    return 1.0 - math.exp(-dt / P[P_FINT]), 1.0 - math.exp(-dt / P[P_NT])


@numba.njit(cache=True, nogil=True)
def _actuators_into(act, cmd, P, dt, alpha_fin, alpha_shaft, out, flags):
    out[0], flags[0], flags[3] = _servo(act[0], cmd[0], P[P_FINMAX], P[P_FINRATE], alpha_fin,
                                        dt)
    out[1], flags[1], flags[4] = _servo(act[1], cmd[1], P[P_FINMAX], P[P_FINRATE], alpha_fin,
                                        dt)
    out[2], flags[2], flags[5] = _servo(act[2], cmd[2], P[P_NMAX], -1.0, alpha_shaft, dt)


@numba.njit(cache=True, nogil=True)
def actuator_update_fast(act, cmd, P, dt):
    """Advance the actuators by ``dt``; returns (new act (3,), flags (6,) [pos×3, rate×3])."""
    out = np.empty(3)
    flags = np.zeros(6, dtype=np.bool_)
    af, an = _alphas(P, dt)
    _actuators_into(act, cmd, P, dt, af, an, out, flags)
    return out, flags


@numba.njit(cache=True, nogil=True)
def plant_step_fast(x, act, cmd, P, vc, dt):
    """Actuators then RK4: returns (x_new, act_new, flags)."""
    a_new, flags = actuator_update_fast(act, cmd, P, dt)
    return rk4_step_fast(x, a_new, P, vc, dt), a_new, flags


@numba.njit(cache=True, nogil=True)
def gauss_markov_fast(b, a, w):
    """
    Gauss-Markov states b_{k+1} = a b_k + w_k for k = 0 .. n-1 from ``b`` (3,): array (n, 3).

    ``w`` (n, 3) are the scaled innovations σ √(1 − a²) N(0, 1)
    (:meth:`auv_model.environment.CurrentModel.path`, which both simulators use).
    """
    n = w.shape[0]
    out = np.empty((n, 3))
    b0 = b[0]
    b1 = b[1]
    b2 = b[2]
    for k in range(n):
        b0 = a * b0 + w[k, 0]
        b1 = a * b1 + w[k, 1]
        b2 = a * b2 + w[k, 2]
        out[k, 0] = b0
        out[k, 1] = b1
        out[k, 2] = b2
    return out
