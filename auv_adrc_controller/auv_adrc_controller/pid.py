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
PID baselines: a generic anti-windup PID, the cascaded REMUS depth autopilot, heading, speed.

Generic law (:class:`Pid`), with ``e = ref - y`` (wrapped by :func:`ssa` for angles) and the
action sign ``s = +1`` or ``-1`` (``s = sign(b0)`` of the loop, so that the gains stay positive)::

    I  <- I + dt (ki e)                       (integrator state kept in output units)
    u* = s (kp e + I - kd y_dot)              (derivative on the measurement: no derivative kick)
    u  = clip(clip(u*, u_prev -/+ rate dt), u_min, u_max)

``y_dot`` is the given rate (e.g. pitch rate q) or a first-order filtered difference of ``y``
(time constant ``tau_d``). Anti-windup: ``'clamping'`` (conditional integration: the integrator
freezes while the output is limited and the error would push it further) or ``'backcalc'``
(back-calculation, ``I' = ki e + kb (u - u*) s``, Astrom & Hagglund 2006).

The depth autopilot (:class:`DepthCascadePid`) is the successive-loop-closure design of Fossen
(2021, Sec. 16.x; reference section 4.1) and Prestero (2001, Ch. 9): an outer PI maps the depth
error to a pitch command, an inner PID maps the pitch error to the stern plane. **Sign**: with
Prestero's coefficients a positive stern plane pitches the nose *down* (``M_uuds < 0``), so the
inner loop acts with ``s = sign(b0_pitch) = -1``:
``delta_s = +Kp (theta - theta_d) + Kd q + Ki int(...)`` (Fossen's own fin model has the opposite
sign).

References
----------
.. [1] T. I. Fossen, "Handbook of Marine Craft Hydrodynamics and Motion Control", 2nd ed., Wiley,
   2021 (successive loop closure for depth; PID pole placement for heading, Ch. 15-16).
.. [2] T. Prestero, "Verification of a six-degree of freedom simulation model for the REMUS
   autonomous underwater vehicle", MS thesis, MIT/WHOI, 2001 (Ch. 9 depth autopilot).
.. [3] K. J. Astrom, T. Hagglund, "Advanced PID Control", ISA, 2006 (anti-windup).

"""
from __future__ import annotations

import math
from typing import Optional, Tuple

from auv_model.params import Remus100Params
from auv_msgs_py.frames import wrap_angle

import numpy as np

from .checks import check_dt, nonneg as _nonneg, positive as _pos
from .jit import kernel

__all__ = ['ssa', 'Pid', 'DepthCascadePid', 'heading_pid_gains', 'speed_pi_gains', 'pid_reset',
           'pid_step', 'ssa_kernel', 'ref_filter_step', 'P_NP', 'Q_NS']


#: Smallest signed angle, wrapped to ``[-pi, pi)`` (Fossen 2021): the contract's one definition.
ssa = wrap_angle


@kernel
def ssa_kernel(a):
    """:func:`ssa` for the step functions: ``(a + pi) mod 2 pi - pi`` (the contract's formula)."""
    return (a + math.pi) % (2.0 * math.pi) - math.pi


# Layout of a PID's parameter vector ``p`` and state vector ``s`` (:func:`pid_step`).
(P_KP, P_KI, P_KD, P_UMIN, P_UMAX, P_RATE, P_SIGN, P_AW, P_KB, P_TAUD, P_WRAP) = range(11)
P_NP = 11
Q_I, Q_U, Q_YP, Q_HAS, Q_YD, Q_E = range(6)
Q_NS = 6


@kernel
def pid_reset(p, po, s, so, y, has_y, u):
    """
    Bumpless reset of the PID with parameters ``p[po:]`` and state ``s[so:]`` (layouts
    ``P_*``, ``Q_*``): ``u`` clipped to the limits, integrator ``I = sign u`` (so ``ref = y``
    gives ``u`` next), previous measurement ``y`` (``has_y``), filtered rate and error 0.
    """
    u = min(max(u, p[po + P_UMIN]), p[po + P_UMAX])
    s[so + Q_I] = p[po + P_SIGN] * u
    s[so + Q_U] = u
    s[so + Q_YP] = y
    s[so + Q_HAS] = 1.0 if has_y else 0.0
    s[so + Q_YD] = 0.0
    s[so + Q_E] = 0.0


@kernel
def pid_step(p, po, s, so, ref, y, dt, has_rate, y_rate):
    """
    One step of the PID law of the module docstring on parameters ``p[po:]`` and state
    ``s[so:]``; returns the limited output ``u``.

    ``e = ref - y`` (wrapped if ``P_WRAP``), ``y_dot = y_rate`` (``has_rate``) or the filtered
    difference ``y_dot += dt / (tau_d + dt) ((y - y_prev) / dt - y_dot)``;
    ``u* = s (kp e + I + dt ki e - kd y_dot)``, rate then output limits; anti-windup by clamping
    (``P_AW = 0``: the integrator holds while limited and the error pushes further) or
    back-calculation (``I' = ki e + kb s (u - u*)``, Astrom & Hagglund 2006).
    """
    wrap = p[po + P_WRAP] != 0.0
    e = ref - y
    if wrap:
        e = ssa_kernel(e)
    if has_rate:
        ydot = y_rate
    elif s[so + Q_HAS] == 0.0:
        ydot = 0.0
    else:
        dy = y - s[so + Q_YP]
        if wrap:
            dy = ssa_kernel(dy)
        raw = dy / dt
        a = dt / (p[po + P_TAUD] + dt)
        ydot = s[so + Q_YD] + a * (raw - s[so + Q_YD])
    s[so + Q_YP] = y
    s[so + Q_HAS] = 1.0
    s[so + Q_YD] = ydot
    sg = p[po + P_SIGN]
    pd = p[po + P_KP] * e - p[po + P_KD] * ydot
    integral = s[so + Q_I] + dt * p[po + P_KI] * e
    u_star = sg * (pd + integral)
    u = u_star
    rate = p[po + P_RATE]
    if rate > 0.0:
        du = rate * dt
        u = min(max(u, s[so + Q_U] - du), s[so + Q_U] + du)
    u = min(max(u, p[po + P_UMIN]), p[po + P_UMAX])
    if p[po + P_AW] == 0.0:
        if u != u_star and (u_star - u) * sg * e > 0.0:
            integral = s[so + Q_I]
    else:
        integral = s[so + Q_I] + dt * (p[po + P_KI] * e + p[po + P_KB] * sg * (u - u_star))
    s[so + Q_I] = integral
    s[so + Q_E] = e
    s[so + Q_U] = u
    return u


@kernel
def ref_filter_step(z_d, z_ref, dt, w_dz):
    """
    First-order reference filter of :class:`DepthCascadePid` (Fossen 2021; reference 4.1):
    ``z_d(k+1) = exp(-h w_dz) z_d(k) + (1 - exp(-h w_dz)) z_ref``.
    """
    a = math.exp(-dt * w_dz)
    return a * z_d + (1.0 - a) * z_ref


class Pid:
    """
    PID with derivative on measurement, anti-windup, output and rate limits.

    Parameters
    ----------
    kp : float
        Proportional gain (> 0).
    ki, kd : float
        Integral and derivative gains (>= 0).
    u_min, u_max : float
        Output limits (``u_min < u_max``).
    rate_limit : float, optional
        Maximum ``|du/dt|`` (> 0), output unit per s; ``None`` for none.
    sign : int
        Action direction, +1 or -1 (use ``sign(b0)`` of the plant).
    anti_windup : str
        ``'clamping'`` or ``'backcalc'``.
    kb : float
        Back-calculation gain [1/s] (> 0), used with ``'backcalc'``.
    tau_d : float
        Time constant [s] (>= 0) of the filtered difference used when no rate is given.
    wrap : bool
        Wrap the error with :func:`ssa` (angles).

    """

    def __init__(self, kp: float, ki: float = 0.0, kd: float = 0.0,
                 u_min: float = -math.inf, u_max: float = math.inf,
                 rate_limit: Optional[float] = None, sign: int = 1,
                 anti_windup: str = 'clamping', kb: float = 1.0, tau_d: float = 0.0,
                 wrap: bool = False) -> None:
        self.kp = _pos('kp', kp)
        self.ki = _nonneg('ki', ki)
        self.kd = _nonneg('kd', kd)
        u_min, u_max = float(u_min), float(u_max)
        if math.isnan(u_min) or math.isnan(u_max) or not u_min < u_max:
            raise ValueError(f'u_min must be < u_max, got u_min={u_min!r}, u_max={u_max!r}')
        self.u_min, self.u_max = u_min, u_max
        self.rate_limit = None if rate_limit is None else _pos('rate_limit', rate_limit)
        if sign not in (1, -1):
            raise ValueError(f'sign must be +1 or -1, got {sign!r}')
        self.sign = int(sign)
        if anti_windup not in ('clamping', 'backcalc'):
            raise ValueError(f"anti_windup must be 'clamping' or 'backcalc', got {anti_windup!r}")
        self.anti_windup = anti_windup
        self.kb = _pos('kb', kb)
        self.tau_d = _nonneg('tau_d', tau_d)
        self.wrap = bool(wrap)
        self.params = np.array([self.kp, self.ki, self.kd, u_min, u_max,
                                -1.0 if self.rate_limit is None else self.rate_limit, self.sign,
                                0.0 if anti_windup == 'clamping' else 1.0, self.kb, self.tau_d,
                                1.0 if self.wrap else 0.0])
        self.state = np.zeros(Q_NS)
        self.reset()

    # the state lives in ``self.state`` (layout ``Q_*`` of :func:`pid_step`)
    integral = property(lambda self: float(self.state[Q_I]), doc='integrator (output units)')
    u = property(lambda self: float(self.state[Q_U]), doc='last output')
    e = property(lambda self: float(self.state[Q_E]), doc='last error')
    _ydot = property(lambda self: float(self.state[Q_YD]), doc='filtered measurement rate')

    def reset(self, y: Optional[float] = None, u: float = 0.0) -> None:
        """Bumpless reset: with ``ref = y`` the next output is ``u`` (the integrator holds it)."""
        pid_reset(self.params, 0, self.state, 0, 0.0 if y is None else float(y), y is not None,
                  float(u))

    def update(self, ref: float, y: float, dt: float, y_rate: Optional[float] = None) -> float:
        """One step; return the limited output ``u``."""
        dt = check_dt(dt)
        return pid_step(self.params, 0, self.state, 0, float(ref), float(y), dt,
                        y_rate is not None, 0.0 if y_rate is None else float(y_rate))

    @property
    def debug(self) -> Tuple[Tuple[str, ...], Tuple[float, ...]]:
        """``(labels, values)``: error, integrator (output units), filtered rate, output."""
        return ('e', 'integral', 'y_rate', 'u'), (self.e, self.integral, self._ydot, self.u)


class DepthCascadePid:
    """
    Classical REMUS depth autopilot: outer PI depth -> pitch, inner PID pitch -> stern plane.

    Reference filter (Fossen 2021; reference section 4.1):
    ``z_d(k+1) = exp(-h w_dz) z_d(k) + (1 - exp(-h w_dz)) z_ref``, started at the current depth.
    Outer PI: ``theta_d = Kpz [(z - z_d) + (1/Tz) int(z - z_d)]`` limited to ``+/- theta_max``
    (deeper target -> ``theta_d < 0``, nose down). Inner PID:
    ``delta_s = s_p [Kp_theta ssa(theta_d - theta) - Kd_theta q + Ki_theta int ssa(...)]`` with
    ``s_p = sign(b0_pitch)`` (-1 for Prestero's sign convention), limited to ``+/- delta_max``.

    Parameters
    ----------
    kpz, tz : float
        Outer proportional gain [rad/m] and integral time [s] (> 0).
    kp_theta, kd_theta, ki_theta : float
        Inner gains (kp > 0; kd, ki >= 0), [rad/rad], [rad s/rad], [rad/(rad s)].
    theta_max : float
        Pitch-command limit [rad].
    delta_max : float
        Stern-plane limit [rad] (default: the vehicle's ``fin_max``).
    w_dz : float
        Reference-filter bandwidth [rad/s] (> 0).
    pitch_sign : int
        ``sign(b0_pitch)``: -1 for Prestero's model (positive stern plane pitches down).
    rate_limit : float, optional
        Stern-plane rate limit [rad/s].

    """

    def __init__(self, kpz: float = 0.1, tz: float = 100.0, kp_theta: float = 5.0,
                 kd_theta: float = 2.0, ki_theta: float = 0.3,
                 theta_max: float = math.radians(25.0),
                 delta_max: float = Remus100Params.fin_max, w_dz: float = 0.2,
                 pitch_sign: int = -1,
                 rate_limit: Optional[float] = None) -> None:
        self.w_dz = _pos('w_dz', w_dz)
        _pos('tz', tz)
        theta_max = _pos('theta_max', theta_max)
        delta_max = _pos('delta_max', delta_max)
        # theta_d = Kpz (z - z_d) + ... = -Kpz (z_d - z): action sign -1 w.r.t. e = z_d - z
        self.outer = Pid(kpz, kpz / tz, 0.0, -theta_max, theta_max, sign=-1)
        self.inner = Pid(kp_theta, ki_theta, kd_theta, -delta_max, delta_max,
                         rate_limit=rate_limit, sign=pitch_sign, wrap=True)
        self.z_d = 0.0
        self.theta_d = 0.0

    def reset(self, z: float = 0.0, theta: float = 0.0, delta: float = 0.0) -> None:
        """Bumpless reset at depth ``z``, pitch ``theta`` with stern plane ``delta`` applied."""
        self.z_d = float(z)
        self.outer.reset(z, theta)
        self.inner.reset(theta, delta)
        self.theta_d = float(theta)

    def update(self, z_ref: float, z: float, theta: float, q: float, dt: float,
               level: bool = False) -> float:
        """
        One step; return the stern-plane command [rad]. ``level``: hold ``theta_d = 0`` with
        the outer PI frozen (no windup; the reference filter goes on), the surface rule of
        :class:`auv_adrc_controller.loops.DepthLoop`.
        """
        self.z_d = ref_filter_step(self.z_d, float(z_ref), float(dt), self.w_dz)
        self.theta_d = 0.0 if level else self.outer.update(self.z_d, z, dt, y_rate=0.0)
        return self.inner.update(self.theta_d, theta, dt, y_rate=q)

    @property
    def debug(self) -> Tuple[Tuple[str, ...], Tuple[float, ...]]:
        """``(labels, values)``: filtered depth reference, pitch command, outer integral, fin."""
        return (('z_d', 'theta_d', 'outer_integral', 'inner_integral', 'u'),
                (self.z_d, self.theta_d, self.outer.integral, self.inner.integral, self.inner.u))


def heading_pid_gains(m: float, d: float, omega_n: float,
                      zeta: float = 1.0) -> Tuple[float, float, float]:
    """
    PID by pole placement on the Nomoto model ``m r' + d r = delta'`` (Fossen 2021; ref. 4.2).

    ``Kp = m wn**2``, ``Kd = 2 zeta wn m - d``, ``Ki = (wn / 10) Kp``. ``m = 1/|b0_yaw|`` and
    ``d = m / T`` with Nomoto's first-order time constant ``T`` of the steering model
    (:func:`auv_adrc_controller.loops.default_design`); ``d < 0`` for a course-unstable vehicle
    (``T < 0``, Fossen 2021, Ch. 7), which raises ``Kd``. ``Kd`` is floored at 0.
    """
    m, omega_n, zeta = _pos('m', m), _pos('omega_n', omega_n), _pos('zeta', zeta)
    d = float(d)
    if not math.isfinite(d):
        raise ValueError(f'd must be a finite number, got {d!r}')
    kp = m * omega_n ** 2
    kd = max(2.0 * zeta * omega_n * m - d, 0.0)
    ki = omega_n / 10.0 * kp
    return kp, ki, kd


def speed_pi_gains(a: float, b: float, omega: float, zeta: float = 1.0) -> Tuple[float, float]:
    """
    PI by pole placement on ``u' = a u + b n`` (a <= 0 damping, b > 0 input gain).

    Closed loop ``s**2 + (b kp - a) s + b ki`` placed at ``s**2 + 2 zeta w s + w**2``:
    ``kp = (2 zeta w + a)/b`` (floored at 0.1 w/b), ``ki = w**2 / b``.
    """
    b, omega, zeta = _pos('b', abs(b)), _pos('omega', omega), _pos('zeta', zeta)
    kp = max((2.0 * zeta * omega + float(a)) / b, 0.1 * omega / b)
    ki = omega ** 2 / b
    return kp, ki
