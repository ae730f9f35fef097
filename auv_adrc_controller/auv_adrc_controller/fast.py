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
Compiled closed loop (numba): the controllers of :mod:`.loops` plus the plant.

The arithmetic of every block is written once, as numba-compiled step functions on explicit
state next to its readable class (:func:`.td.td_step`, :func:`.eso.linear_eso_step`,
:func:`.eso.rate_aided_eso_step`, :func:`.eso.nonlinear_eso_step`, :func:`.laws.law_u0`,
:func:`.adrc.adrc_control`, :func:`.pid.pid_step`); the classes call them from Python, this
module calls them from its closed loop on packed vectors. This module holds only the packing and
the loop plumbing:

* :func:`compile_loop` reads the numbers out of a *built* readable loop object (TD gains, the ESO's
  exact ZOH matrices from :meth:`LinearESO.matrices` or the nonlinear ESO's gains, exponents and
  sub-step, the law's code and gains, limits, PID parameter vector), so the fast path can never
  use a number the readable loop would not. Every variant of :func:`.loops.make_loop` is compiled
  (all TDs, linear, rate-aided and nonlinear ESO, linear law and NLSEF, depth cascade and single
  third-order loop, PID); anything else raises :class:`NotSupported` with the reason.
* :func:`run_closed_loop` (used by :func:`auv_bringup_scripts.sim.fast.simulate`) runs one
  scenario (current per plant step -- constant or Gauss-Markov --, measurement errors per sample,
  both pre-drawn by :func:`auv_model.environment.draw_run` from the plant's random streams, fixed
  hydrodynamic mismatch) with the step order of ``auv sim`` (:func:`auv_bringup_scripts.sim.run`):
  measure state ``k`` (truth + the sample's errors),
  apply due setpoints, run the three loops (``LoopRuntime`` semantics: reset on the first state,
  hold depth/heading until a setpoint exists, ``dt`` from integer-ns stamps), saturate the
  commands like ``PlantRuntime``, integrate ``period / dt`` plant steps (actuators, then RK4; the
  plant's own compiled kernels :func:`auv_model.fast.actuator_update_fast` and
  :func:`auv_model.fast.rk4_step_fast`). The scenario front end lives in
  :mod:`auv_bringup_scripts.sim.fast` (scenarios are the composition layer's business).

Not covered: command and state timeouts (never reached in lockstep). The tests
(``tests/unit/auv_bringup_scripts/test_fastsim.py``, ``test_sim_backends.py``) check agreement
with the readable classes, blocks and the full closed loop with noise and currents, to 1e-9.
"""
from __future__ import annotations

import math

from auv_model.fast import actuator_update_fast, rk4_step_fast
from auv_msgs_py.loops import LOOPS

import numba
import numpy as np

from .adrc import Adrc, adrc_control
from .eso import (eso_reset, linear_eso_step, LinearESO, M_N as ESO_M_N, nonlinear_eso_step,
                  NonlinearESO, rate_aided_eso_step, RateAidedESO)
from .laws import LinearLaw, Nlsef
from .loops import at_surface, depth_rate, nearest_angle, unwrap_step
from .pid import (DepthCascadePid, P_NP, Pid, pid_reset, pid_step, Q_I,  # noqa: F401 (Q_I: tests)
                  ref_filter_step, ssa_kernel)
from .td import FhanTD, ImprovedTD, LinearTD, TD_FHAN, TD_IMPROVED, TD_LINEAR, TD_NONE, td_step

__all__ = ['NotSupported', 'compile_loop', 'run_closed_loop', 'LOOP_ORDER', 'NPL', 'NSL']

#: Order of the loops in the packed arrays (the registry's, ``auv_msgs_py.loops.LOOPS``).
LOOP_ORDER = LOOPS


class NotSupported(ValueError):
    """The loop variant has no compiled version (use the readable path)."""


# ---- packed layouts ---------------------------------------------------------------------------
# ADRC block parameters: order; TD code (td.TD_*) and constants; b0 and output limits; ESO code
# (ESO_LINEAR, ESO_NONLINEAR, ESO_RATE) with the NESO's betas, exponents, zone, largest sub-step;
# law code (laws.LAW_*) with its gains, exponents and zone (laws.law_u0)
(A_ORDER, A_TDK, A_TDR, A_TDH0, A_TDK1, A_TDK2, A_TDYL, A_TDAL, A_B0, A_UMIN, A_UMAX, A_RATE,
 A_ESOK, A_EB1, A_EB2, A_EB3, A_EAL1, A_EAL2, A_EDEL, A_EMAXH,
 A_LAW, A_G1, A_G2, A_G3, A_LAL1, A_LAL2, A_LDEL) = range(27)
A_MAT0 = 30          # two linear-ESO matrix sets (first step dt0, later steps dt), each
A_MATN = ESO_M_N     # LinearESO.packed: Phi (row stride 4) 16, Gam 4, L 4, rate gain 4
A_NP = A_MAT0 + 2 * A_MATN
# ADRC block state: TD x1 x2, ESO z0..z3, u, v1, v2, u0
S_X1, S_X2, S_Z, S_U, S_V1, S_V2, S_U0 = 0, 1, 2, 6, 7, 8, 9
S_NS = 10
# loop header (depth: L_A the PID reference-filter bandwidth, L_B surface_depth)
L_TYPE, L_A, L_B, L_C = 0, 1, 2, 3
L_BLK1 = 4
L_BLK2 = L_BLK1 + A_NP
NPL = L_BLK2 + A_NP
NSL = 2 + 2 * S_NS
ESO_LINEAR, ESO_NONLINEAR, ESO_RATE = 0, 1, 2
SPEED_ADRC, SPEED_PID, DEPTH_ADRC, DEPTH_PID, HEAD_ADRC, HEAD_PID, DEPTH_ADRC3 = range(7)
_TD_CODE = {None: TD_NONE, LinearTD: TD_LINEAR, FhanTD: TD_FHAN, ImprovedTD: TD_IMPROVED}


# ---- compile: readable object -> packed parameters --------------------------------------------
def _pack_adrc(core, out, off, dt0, dt):
    if not isinstance(core, Adrc):
        raise NotSupported(f'expected an Adrc block, got {type(core).__name__}')
    eso, law = core.eso, core.law
    if isinstance(eso, RateAidedESO):
        out[off + A_ESOK] = ESO_RATE
    elif isinstance(eso, NonlinearESO) and core.order in (1, 2):
        out[off + A_ESOK] = ESO_NONLINEAR
        for i, b in enumerate(eso.betas):
            out[off + A_EB1 + i] = b
        out[off + A_EAL1] = eso.alpha1
        out[off + A_EAL2] = eso.alpha2
        out[off + A_EDEL] = eso.delta
        out[off + A_EMAXH] = eso._max_h
    elif not (isinstance(eso, LinearESO) and core.order in (1, 2, 3)):
        raise NotSupported(f'no compiled {type(eso).__name__} of order {core.order}')
    if not isinstance(law, (LinearLaw, Nlsef)):
        raise NotSupported(f'no compiled {type(law).__name__} law of order {core.order}')
    out[off + A_LAW] = law.code
    out[off + A_G1:off + A_LDEL + 1] = law.gains
    td = core.td
    out[off + A_ORDER] = core.order
    out[off + A_TDK] = _TD_CODE[None if td is None else type(td)]
    if td is not None:
        out[off + A_TDR] = td.r
        if isinstance(td, FhanTD):
            out[off + A_TDH0] = td.h0
        if isinstance(td, ImprovedTD):
            out[off + A_TDK1] = td.k1
            out[off + A_TDK2] = td.k2
            out[off + A_TDYL] = td.y_l
            out[off + A_TDAL] = td.alpha
    out[off + A_B0] = core.b0
    out[off + A_UMIN] = core.u_min
    out[off + A_UMAX] = core.u_max
    out[off + A_RATE] = -1.0 if core.rate_limit is None else core.rate_limit
    if out[off + A_ESOK] == ESO_NONLINEAR:
        return
    for j, T in enumerate((dt0, dt)):
        base = off + A_MAT0 + j * A_MATN
        out[base:base + A_MATN] = core.eso.packed(T)


def _pack_pid(pid, out, off):
    if not isinstance(pid, Pid):
        raise NotSupported(f'expected a Pid block, got {type(pid).__name__}')
    out[off:off + P_NP] = pid.params


def compile_loop(kind, loop, dt0=0.01, dt=None):
    """
    Packed parameter vector (``NPL``,) of a built readable ``loop`` of ``kind``.

    ``dt0`` is the step of the first update (``LoopRuntime.nominal_dt``), ``dt`` that of the
    later ones (stamp differences); the ESO matrices are taken for both.
    """
    from .loops import DepthLoop, HeadingLoop, SpeedLoop
    dt = dt0 if dt is None else dt
    p = np.zeros(NPL)
    if kind == 'speed' and isinstance(loop, SpeedLoop):
        p[L_A] = loop.design['u_trim']
        p[L_B] = loop.design['u_min']
        p[L_C] = loop.design['u_max']
        if loop.controller == 'adrc':
            p[L_TYPE] = SPEED_ADRC
            _pack_adrc(loop.core, p, L_BLK1, dt0, dt)
        else:
            p[L_TYPE] = SPEED_PID
            _pack_pid(loop.core, p, L_BLK1)
    elif kind == 'depth' and isinstance(loop, DepthLoop):
        p[L_B] = loop.design['surface_depth']
        if loop.controller == 'pid':
            c = loop.core
            if not isinstance(c, DepthCascadePid):
                raise NotSupported('depth PID must be the cascade')
            p[L_TYPE] = DEPTH_PID
            p[L_A] = c.w_dz
            _pack_pid(c.outer, p, L_BLK1)
            _pack_pid(c.inner, p, L_BLK2)
        elif loop.structure == 'cascade':
            p[L_TYPE] = DEPTH_ADRC
            _pack_adrc(loop.outer, p, L_BLK1, dt0, dt)
            _pack_adrc(loop.inner, p, L_BLK2, dt0, dt)
        else:
            p[L_TYPE] = DEPTH_ADRC3
            _pack_adrc(loop.core, p, L_BLK1, dt0, dt)
    elif kind == 'heading' and isinstance(loop, HeadingLoop):
        if loop.controller == 'adrc':
            p[L_TYPE] = HEAD_ADRC
            _pack_adrc(loop.core, p, L_BLK1, dt0, dt)
        else:
            p[L_TYPE] = HEAD_PID
            _pack_pid(loop.core, p, L_BLK1)
    else:
        raise NotSupported(f'cannot compile a {type(loop).__name__} as a {kind} loop')
    return p


# ---- blocks: the step functions of td / eso / adrc / pid on the packed vectors ----------------
@numba.njit(cache=True, nogil=True)
def _adrc_reset(p, o, s, so, y, u, ydot):
    """Adrc.reset(y, u, ydot): TD at (y, ydot), ESO at (y, ydot, -b0 u), u clipped."""
    u = min(max(u, p[o + A_UMIN]), p[o + A_UMAX])
    s[so + S_X1] = y
    s[so + S_X2] = ydot
    order = int(p[o + A_ORDER])
    eso_reset(s, so + S_Z, order, y, ydot, -p[o + A_B0] * u)
    s[so + S_U] = u
    s[so + S_U0] = 0.0
    s[so + S_V1] = y
    s[so + S_V2] = ydot


@numba.njit(cache=True, nogil=True)
def _adrc_update(p, o, s, so, ref, y, dt, mat, y_rate):
    """
    Adrc.update(ref, y, dt, y_rate) with the ESO matrix set ``mat`` (0: first step, 1: later);
    ``y_rate`` is used by the rate-aided ESO only.
    """
    v1, v2 = td_step(int(p[o + A_TDK]), s[so + S_X1], s[so + S_X2], ref, dt, p[o + A_TDR],
                     p[o + A_TDH0], p[o + A_TDK1], p[o + A_TDK2], p[o + A_TDYL], p[o + A_TDAL])
    s[so + S_X1] = v1
    s[so + S_X2] = v2
    order = int(p[o + A_ORDER])
    u_prev = s[so + S_U]
    esok = int(p[o + A_ESOK])
    if esok == ESO_RATE:
        rate_aided_eso_step(s, so + S_Z, p, o + A_MAT0 + mat * A_MATN, u_prev, y, y_rate)
    elif esok == ESO_NONLINEAR:
        nonlinear_eso_step(s, so + S_Z, order, p[o + A_B0], p[o + A_EB1], p[o + A_EB2],
                           p[o + A_EB3], p[o + A_EAL1], p[o + A_EAL2], p[o + A_EDEL],
                           p[o + A_EMAXH], y, u_prev, dt)
    else:
        linear_eso_step(s, so + S_Z, p, o + A_MAT0 + mat * A_MATN, order + 1, u_prev, y)
    u0, u = adrc_control(order, int(p[o + A_LAW]), p[o + A_G1], p[o + A_G2], p[o + A_G3],
                         p[o + A_LAL1], p[o + A_LAL2], p[o + A_LDEL], v1, v2, s, so + S_Z,
                         p[o + A_B0], u_prev, p[o + A_RATE], dt, p[o + A_UMIN], p[o + A_UMAX])
    s[so + S_V1] = v1
    s[so + S_V2] = v2
    s[so + S_U0] = u0
    s[so + S_U] = u
    return u


@numba.njit(cache=True, nogil=True)
def _pid_reset(p, o, s, so, y, has_y, u):
    """Pid.reset(y or None, u)."""
    pid_reset(p, o, s, so, y, has_y, u)


@numba.njit(cache=True, nogil=True)
def _pid_update(p, o, s, so, ref, y, dt, has_rate, y_rate):
    """Pid.update(ref, y, dt, y_rate or None)."""
    return pid_step(p, o, s, so, ref, y, dt, has_rate, y_rate)


_ssa = ssa_kernel   # the measured yaw of a noisy sample, wrapped as SensorNoise.measure


# ---- loops --------------------------------------------------------------------------------
@numba.njit(cache=True, nogil=True)
def _loop_reset(p, s, z, th, psi, u, w, q, r, applied):
    """
    ``LoopRuntime`` reset: the loop restarts at the measured state with the actuator value
    actually applied (``applied``: shaft speed for speed; the fin loops reset with it too).
    """
    typ = int(p[L_TYPE])
    if typ == SPEED_ADRC or typ == SPEED_PID:
        n = min(max(applied, p[L_B]), p[L_C])
        if typ == SPEED_ADRC:
            _adrc_reset(p, L_BLK1, s, 2, u, n, 0.0)
        else:
            _pid_reset(p, L_BLK1, s, 2, u, True, n)
    elif typ == DEPTH_ADRC:
        zdot = depth_rate(u, w, th)
        _adrc_reset(p, L_BLK1, s, 2, z, th, zdot)
        # outer ESO input is the measured pitch: f = zdot - b0 theta
        s[2 + S_Z] = z
        s[2 + S_Z + 1] = zdot - p[L_BLK1 + A_B0] * th
        _adrc_reset(p, L_BLK2, s, 2 + S_NS, th, applied, q)
    elif typ == DEPTH_ADRC3:
        _adrc_reset(p, L_BLK1, s, 2, z, applied, depth_rate(u, w, th))
    elif typ == DEPTH_PID:
        s[0] = z
        _pid_reset(p, L_BLK1, s, 2, z, True, th)
        _pid_reset(p, L_BLK2, s, 2 + S_NS, th, True, applied)
        s[1] = th
    elif typ == HEAD_ADRC:
        s[0] = psi
        _adrc_reset(p, L_BLK1, s, 2, psi, applied, r)
    else:
        s[0] = psi
        _pid_reset(p, L_BLK1, s, 2, psi, True, applied)


@numba.njit(cache=True, nogil=True)
def _loop_update(p, s, sp, z, th, psi, u, q, r, dt, mat):
    typ = int(p[L_TYPE])
    if typ == SPEED_ADRC:
        return _adrc_update(p, L_BLK1, s, 2, sp, u, dt, mat, 0.0)
    if typ == SPEED_PID:
        return _pid_update(p, L_BLK1, s, 2, sp, u, dt, False, 0.0)
    if typ == DEPTH_ADRC:
        s[2 + S_U] = th                  # the virtual input actually applied is the pitch
        theta_d = _adrc_update(p, L_BLK1, s, 2, sp, z, dt, mat, 0.0)
        if at_surface(sp, z, p[L_B]):    # level pitch
            theta_d = 0.0
        s[1] = theta_d
        return _adrc_update(p, L_BLK2, s, 2 + S_NS, theta_d, th, dt, mat, q)
    if typ == DEPTH_ADRC3:
        return _adrc_update(p, L_BLK1, s, 2, sp, z, dt, mat, 0.0)
    if typ == DEPTH_PID:
        s[0] = ref_filter_step(s[0], sp, dt, p[L_A])
        if at_surface(sp, z, p[L_B]):    # level pitch, outer PI frozen
            theta_d = 0.0
        else:
            theta_d = _pid_update(p, L_BLK1, s, 2, s[0], z, dt, True, 0.0)
        s[1] = theta_d
        return _pid_update(p, L_BLK2, s, 2 + S_NS, theta_d, th, dt, True, q)
    s[0] = unwrap_step(s[0], psi)        # continuous yaw
    if typ == HEAD_ADRC:
        return _adrc_update(p, L_BLK1, s, 2, nearest_angle(s[2 + S_V1], sp), s[0], dt, mat, r)
    return _pid_update(p, L_BLK1, s, 2, nearest_angle(s[0], sp), s[0], dt, True, r)


@numba.njit(cache=True, nogil=True)
def run_closed_loop(x0, P, VC, dt_plant, substeps, period, period_ns, n, sp_t, sp_loop, sp_val, LP,
                    fin_max, shaft_max, NZ, oX, oC, oA, oS):
    """
    The closed loop of ``auv sim``; returns (samples written, stable).

    ``VC`` (m, 3): NED current of each plant step (m = 1: constant); ``NZ`` (n, 12): measurement
    errors of each sample (columns ``auv_model.environment.MEAS_CHANNELS``; 0 rows: none), as
    :func:`auv_model.environment.draw_run` pre-draws them from the plant's random streams.
    """
    x = x0.copy()
    act = np.zeros(3)
    held = np.zeros(3)
    LS = np.zeros((3, NSL))
    setp = np.full(3, np.nan)
    si = 0
    nsp = sp_t.shape[0]
    dt_later = period_ns * 1e-9
    stable = True
    noisy = NZ.shape[0] > 0
    varying = VC.shape[0] > 1
    vc = VC[0]
    step = 0
    k = 0
    for k in range(n):
        stamp = k * period_ns
        t = stamp * 1e-9
        qn = math.sqrt(x[3] * x[3] + x[4] * x[4] + x[5] * x[5] + x[6] * x[6])
        eta = x[3] / qn
        e1 = x[4] / qn
        e2 = x[5] / qn
        e3 = x[6] / qn
        arg = 2.0 * (e1 * e3 - eta * e2)
        th = -math.asin(min(1.0, max(-1.0, arg)))
        psi = math.atan2(2.0 * (e1 * e2 + eta * e3), 1.0 - 2.0 * (e2 * e2 + e3 * e3))
        z = x[2]
        u = x[7]
        w = x[9]
        q = x[11]
        r = x[12]
        if noisy:                # SensorNoise.measure: truth + errors (yaw back in [-pi, pi))
            z += NZ[k, 2]
            th += NZ[k, 4]
            psi = _ssa(psi + NZ[k, 5])
            u += NZ[k, 6]
            w += NZ[k, 8]
            q += NZ[k, 10]
            r += NZ[k, 11]
        while si < nsp and sp_t[si] <= t + 1e-12:
            setp[int(sp_loop[si])] = sp_val[si]
            si += 1
        if k == 0:
            dt = period
            mat = 0
            for j in range(3):   # loops speed, depth, heading <- actuators n, δs, δr
                applied = act[2] if j == 0 else act[j - 1]
                _loop_reset(LP[j], LS[j], z, th, psi, u, w, q, r, applied)
            if math.isnan(setp[1]):
                setp[1] = z
            if math.isnan(setp[2]):
                setp[2] = psi
        else:
            dt = dt_later
            mat = 1
        sp0 = 0.0 if math.isnan(setp[0]) else setp[0]
        c0 = _loop_update(LP[0], LS[0], sp0, z, th, psi, u, q, r, dt, mat)
        c1 = _loop_update(LP[1], LS[1], setp[1], z, th, psi, u, q, r, dt, mat)
        c2 = _loop_update(LP[2], LS[2], setp[2], z, th, psi, u, q, r, dt, mat)
        for i in range(13):
            oX[k, i] = x[i]
        oC[k, 0] = c0
        oC[k, 1] = c1
        oC[k, 2] = c2
        oA[k, 0] = act[0]
        oA[k, 1] = act[1]
        oA[k, 2] = act[2]
        for j in range(3):
            oS[k, j] = setp[j]
        ok = True
        for i in range(3):
            if not math.isfinite(x[i]):
                ok = False
        if not ok or not abs(x[2]) < 1000.0:
            stable = False
            break
        held[0] = min(max(c1, -fin_max), fin_max)      # stern plane
        held[1] = min(max(c2, -fin_max), fin_max)      # rudder
        held[2] = min(max(c0, -shaft_max), shaft_max)  # propeller
        if k + 1 < n:
            bad = False
            for _ in range(substeps):
                act, _flags = actuator_update_fast(act, held, P, dt_plant)
                if varying:
                    vc = VC[step]
                step += 1
                x = rk4_step_fast(x, act, P, vc, dt_plant)
                for i in range(13):
                    if not math.isfinite(x[i]):
                        bad = True
                if bad:
                    break
            if bad:
                stable = False
                break
    return k + 1, stable
