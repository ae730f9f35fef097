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
Tracking differentiators (TD): linear, Han's time-optimal (fhan) and the improved hybrid TD.

A TD takes a (possibly noisy, possibly discontinuous) reference ``v`` and produces a smooth
``x1 ~ v`` and its rate ``x2 ~ dv/dt``. All three classes share one interface::

    td.reset(x1=y0, x2=0.0)
    x1, x2 = td.update(v, dt)

``dt`` is the float step of the caller [s]; every class accepts a varying ``dt``.

* :class:`LinearTD` -- critically damped second-order filter, both poles at ``-r``
  (reference section 3.b): ``x1' = x2``, ``x2' = -r**2 (x1 - v) - 2 r x2``; discretised *exactly*
  (zero-order hold on ``v``), so it is stable for any ``r dt``.
* :class:`FhanTD` -- Han's discrete time-optimal TD (Han 2009; reference section 3.a) with the
  exact discrete synthesis function :func:`fhan` (2009 form). :func:`fhan_legacy` is the older,
  algebraically equivalent form kept for the equivalence test.
* :class:`ImprovedTD` -- the hybrid linear + nonlinear TD that stands in for Shen et al. (2016),
  whose exact equations are not available (see the class docstring).
* :class:`SignTD` -- Han & Wang's original (1994) bang-bang TD with a ``sign`` switching law;
  not used by the loops, kept as the chattering baseline of ``benchmarks/td_tradeoff.py``.

References
----------
.. [1] J. Han, "From PID to active disturbance rejection control", IEEE Trans. Ind. Electron.
   56(3), 900-906, 2009 (discrete TD and fhan).
.. [2] Y. Shen, K. Shao, W. Ren, Y. Liu, "Diving control of Autonomous Underwater Vehicle based on
   improved active disturbance rejection control approach", Neurocomputing, 2016 (only the first
   pages are available to this project; the TD equations are not).
.. [3] M. L. Workman, "Adaptive proximate time-optimal servomechanisms", PhD thesis, Stanford
   University, 1987; G. F. Franklin, J. D. Powell, M. L. Workman, "Digital Control of Dynamic
   Systems", 3rd ed., Addison-Wesley, 1998 (proximate time-optimal servomechanism, PTOS).
.. [4] H. K. Khalil, "Nonlinear Systems", 3rd ed., Prentice Hall, 2002 (LaSalle's invariance
   principle, Liénard-type systems).
.. [5] J. Han, W. Wang, "Nonlinear tracking-differentiator" (in Chinese), Journal of Systems
   Science and Mathematical Sciences 14(2), 177-183, 1994 (the continuous sign-law TD).

"""
from __future__ import annotations

import math
from typing import Tuple

from .checks import check_dt as _check_dt, positive as _check_positive
from .jit import kernel

__all__ = ['fhan', 'fhan_legacy', 'TrackingDifferentiator', 'LinearTD', 'FhanTD', 'ImprovedTD',
           'SignTD', 'make_td', 'linear_td_step', 'fhan_td_step', 'ptos_accel', 'ptos_td_step',
           'td_step', 'TD_NONE', 'TD_LINEAR', 'TD_FHAN', 'TD_IMPROVED']

#: Codes of :func:`td_step` (``TD_NONE``: no TD, ``v1 = ref``, ``v2 = 0``).
TD_NONE, TD_LINEAR, TD_FHAN, TD_IMPROVED = 0, 1, 2, 3


@kernel
def _sign(x: float) -> float:
    """``sign`` with ``sign(0) = 0`` (as in Han's formulas)."""
    if x > 0.0:
        return 1.0
    if x < 0.0:
        return -1.0
    return 0.0


@kernel
def fhan(x1: float, x2: float, r: float, h0: float) -> float:
    """
    Han's discrete time-optimal synthesis function, 2009 form.

    Returns the acceleration that brings the discrete double integrator
    ``x1(k+1) = x1 + h0 x2``, ``x2(k+1) = x2 + h0 u``, ``|u| <= r`` to the origin fastest
    (Han 2009; reference section 3.a)::

        d  = r h0**2;  a0 = h0 x2;  y = x1 + a0
        a1 = sqrt(d (d + 8|y|));  a2 = a0 + sign(y) (a1 - d) / 2
        s_y = (sign(y + d) - sign(y - d)) / 2
        a  = (a0 + y - a2) s_y + a2
        s_a = (sign(a + d) - sign(a - d)) / 2
        fhan = -r (a / d - sign(a)) s_a - r sign(a)

    Note the last line uses ``s_a`` (one published Python copy uses ``s_y`` there; that is a bug).

    Parameters
    ----------
    x1 : float
        Position error (state minus target).
    x2 : float
        Rate.
    r : float
        Acceleration bound ("speed factor", > 0).
    h0 : float
        Filter factor [s] (> 0), usually a few sample steps.

    Returns
    -------
    float
        Acceleration in ``[-r, r]``.

    """
    d = r * h0 * h0
    a0 = h0 * x2
    y = x1 + a0
    a1 = math.sqrt(d * (d + 8.0 * abs(y)))
    a2 = a0 + _sign(y) * (a1 - d) / 2.0
    s_y = (_sign(y + d) - _sign(y - d)) / 2.0
    a = (a0 + y - a2) * s_y + a2
    s_a = (_sign(a + d) - _sign(a - d)) / 2.0
    return -r * (a / d - _sign(a)) * s_a - r * _sign(a)


def fhan_legacy(x1: float, x2: float, r: float, h0: float) -> float:
    """
    Older (pre-2009) form of :func:`fhan`; algebraically equivalent (reference section 3.a).

    ``d = r h0``, ``d0 = h0 d``, ``y = x1 + h0 x2``, ``a0 = sqrt(d**2 + 8 r |y|)``;
    ``a = x2 + (a0 - d)/2 sign(y)`` if ``|y| > d0`` else ``x2 + y/h0``;
    ``fhan = -r sign(a)`` if ``|a| > d`` else ``-r a/d``.
    """
    d = r * h0
    d0 = h0 * d
    y = x1 + h0 * x2
    a0 = math.sqrt(d * d + 8.0 * r * abs(y))
    if abs(y) > d0:
        a = x2 + (a0 - d) / 2.0 * _sign(y)
    else:
        a = x2 + y / h0
    if abs(a) > d:
        return -r * _sign(a)
    return -r * a / d


# ---- step functions (one definition; numba-compiled, called by the classes below and by the
# compiled closed loop). State in, state out: ``(x1, x2)`` after one step of ``h`` seconds.
@kernel
def linear_td_step(x1, x2, v, r, h):
    """
    One exact (ZOH) step of the linear TD :class:`LinearTD` (reference section 3.b).

    With ``e = x1 - v``:
    ``[e, x2](k+1) = exp(-r h) [[1 + r h, h], [-r**2 h, 1 - r h]] [e, x2](k)``.
    """
    rh = r * h
    ex = math.exp(-rh)
    e = x1 - v
    e_new = ex * ((1.0 + rh) * e + h * x2)
    x2_new = ex * (-r * r * h * e + (1.0 - rh) * x2)
    return v + e_new, x2_new


@kernel
def fhan_td_step(x1, x2, v, r, h0, h):
    """
    One step of Han's discrete TD :class:`FhanTD` (Han 2009; reference section 3.a):
    ``fh = fhan(x1 - v, x2, r, h0)``, ``x1 += h x2``, ``x2 += h fh`` (forward Euler).
    """
    fh = fhan(x1 - v, x2, r, h0)
    return x1 + h * x2, x2 + h * fh


@kernel
def ptos_accel(e, x2, r, k1, k2, y_l, alpha):
    """
    PTOS acceleration of :class:`ImprovedTD` (Workman 1987; Franklin, Powell & Workman 1998)::

        f(e) = (k1 / k2) e                                 if |e| <= y_l
             = sign(e) (sqrt(2 alpha r |e|) - r / k2)      otherwise
        x2'  = -r sat(k2 (f(e) + x2) / r)

    ``sat`` clips to [-1, 1].
    """
    ae = abs(e)
    if ae <= y_l:
        f = k1 / k2 * e
    else:
        f = math.copysign(math.sqrt(2.0 * alpha * r * ae) - r / k2, e)
    s = k2 * (f + x2) / r
    if s > 1.0:
        s = 1.0
    elif s < -1.0:
        s = -1.0
    return -r * s


@kernel
def ptos_td_step(x1, x2, v, r, k1, k2, y_l, alpha, h):
    """
    One caller step of :class:`ImprovedTD`: semi-implicit Euler sub-steps with
    ``k2 h_sub <= 0.2`` (``x2 += h_sub accel(x1 - v, x2)``, then ``x1 += h_sub x2``).
    """
    n = max(1, int(math.ceil(h * k2 / 0.2)))
    hs = h / n
    for _ in range(n):
        x2 = x2 + hs * ptos_accel(x1 - v, x2, r, k1, k2, y_l, alpha)
        x1 = x1 + hs * x2
    return x1, x2


@kernel
def td_step(kind, x1, x2, v, h, r, h0, k1, k2, y_l, alpha):
    """
    The TD of code ``kind`` (``TD_*``): returns ``(x1, x2)``; ``TD_NONE`` gives ``(v, 0)``.

    ``r`` is the TD's ``r`` (``LinearTD``: bandwidth; the others: acceleration bound), ``h0`` the
    fhan filter factor, ``k1, k2, y_l, alpha`` the PTOS constants of :class:`ImprovedTD`.
    """
    if kind == TD_LINEAR:
        return linear_td_step(x1, x2, v, r, h)
    if kind == TD_FHAN:
        return fhan_td_step(x1, x2, v, r, h0, h)
    if kind == TD_IMPROVED:
        return ptos_td_step(x1, x2, v, r, k1, k2, y_l, alpha, h)
    return v, 0.0


class TrackingDifferentiator:
    """
    Common interface and state of the tracking differentiators.

    Attributes
    ----------
    x1 : float
        Tracked signal.
    x2 : float
        Its rate estimate.

    """

    def __init__(self) -> None:
        self.x1 = 0.0
        self.x2 = 0.0

    def reset(self, x1: float = 0.0, x2: float = 0.0) -> None:
        """Set the state (start the TD at the current measurement to avoid a kick)."""
        self.x1 = float(x1)
        self.x2 = float(x2)

    def update(self, v: float, dt: float) -> Tuple[float, float]:  # pragma: no cover
        """Advance one step of ``dt`` seconds with input ``v``; return ``(x1, x2)``."""
        raise NotImplementedError


class LinearTD(TrackingDifferentiator):
    """
    Linear critically damped second-order TD (reference section 3.b).

    ``x1' = x2``, ``x2' = -r**2 (x1 - v) - 2 r x2``; ``X1/V = r**2/(s + r)**2``,
    ``X2/V = r**2 s/(s + r)**2``. Discretised exactly with a zero-order hold on ``v``: with
    ``e = x1 - v`` the error state evolves by ``exp(A dt) = exp(-r dt) [[1 + r dt, dt],
    [-r**2 dt, 1 - r dt]]``, so the filter is stable for any ``r dt``.

    Parameters
    ----------
    r : float
        Bandwidth [rad/s] (> 0); the derivative noise grows with ``r``.

    """

    def __init__(self, r: float) -> None:
        super().__init__()
        self.r = _check_positive('r', r)

    def update(self, v: float, dt: float) -> Tuple[float, float]:
        """Advance one step; return ``(x1, x2)``."""
        self.x1, self.x2 = linear_td_step(self.x1, self.x2, float(v), self.r, _check_dt(dt))
        return self.x1, self.x2


class FhanTD(TrackingDifferentiator):
    """
    Han's discrete time-optimal tracking differentiator (Han 2009; reference section 3.a).

    ``fh = fhan(x1(k) - v(k), x2(k), r, h0)``; ``x1(k+1) = x1(k) + h x2(k)``;
    ``x2(k+1) = x2(k) + h fh`` with ``h = dt`` (forward Euler, as Han writes it).

    Parameters
    ----------
    r : float
        Speed factor: acceleration bound of the transient (> 0), unit of ``v`` per s**2.
    h0 : float
        Filter factor [s] (> 0). Near the origin the TD behaves as a critically damped filter with
        both discrete poles at ``1 - h/h0``; ``h0 >= 2 dt`` is recommended (reference 3.g).

    """

    def __init__(self, r: float, h0: float) -> None:
        super().__init__()
        self.r = _check_positive('r', r)
        self.h0 = _check_positive('h0', h0)

    def update(self, v: float, dt: float) -> Tuple[float, float]:
        """Advance one step; return ``(x1, x2)``."""
        self.x1, self.x2 = fhan_td_step(self.x1, self.x2, float(v), self.r, self.h0,
                                        _check_dt(dt))
        return self.x1, self.x2


class ImprovedTD(TrackingDifferentiator):
    """
    Hybrid linear + nonlinear tracking differentiator (stand-in for Shen et al. 2016).

    **What the paper's TD is, and what was chosen instead.** Shen et al. (2016) describe an
    "improved tracking differentiator" that combines a linear and a nonlinear TD: linear behaviour
    near the origin for noise attenuation, nonlinear behaviour far away for speed, and no
    chattering. Their equations are not available to this project (reference section 3.c).
    Instead this class implements the proximate time-optimal servomechanism (PTOS) law of Workman
    (1987) / Franklin, Powell & Workman (1998) as a TD. PTOS is a published hybrid that matches the
    description exactly: a *linear* critically damped law inside a zone around the origin and a
    time-optimal (square-root switching curve) law outside it, joined with continuous value and
    slope, and with a finite-gain (saturated, not bang-bang) velocity loop, so it does not chatter
    the way Han's discrete bang-bang region does under noise. The tanh-based forms of section
    3.c (INTD, SOND template) were considered; they bound the acceleration but become *slower*, not
    faster, far from the origin, and the Wang et al. fractional-power form has infinite gain at the
    origin (the opposite of noise attenuation).

    **Equations.** With ``e = x1 - v``, ``k1 = omega**2``, ``k2 = sqrt(2 k1 / alpha)`` and the
    linear-zone half-width ``y_l = r / k1``::

        f(e) = (k1 / k2) e                                 if |e| <= y_l
             = sign(e) (sqrt(2 alpha r |e|) - r / k2)      otherwise
        x1' = x2
        x2' = -r sat(k2 (f(e) + x2) / r)                   (sat = clip to [-1, 1])

    ``-f(e)`` is the desired rate: a straight line near the origin and the time-optimal braking
    parabola (using a fraction ``alpha`` of the acceleration bound ``r``) far away; ``y_l`` and
    ``k2`` are the unique values that make ``f`` and ``f'`` continuous at ``|e| = y_l``. Inside the
    linear zone (and unsaturated) the TD is exactly the linear TD ``x2' = -k1 e - k2 x2`` with
    natural frequency ``omega`` and damping ``zeta = 1/sqrt(2 alpha)`` (``alpha = 0.5`` gives
    critical damping, i.e. :class:`LinearTD` with ``r = omega``).

    **Stability (summary).** (i) Linear zone: the linearisation is Hurwitz (poles of
    ``s**2 + k2 s + k1``), so the origin is locally exponentially stable. (ii) Far field: the
    velocity loop ``x2' = -k2 (x2 + f(e))`` (a stable first-order loop while unsaturated) drives
    the state onto the curve ``x2 = -f(e)``; on it ``e' = -f(e)`` with ``e f(e) > 0``, so ``|e|``
    decreases monotonically, and following the parabola needs only the deceleration
    ``alpha r < r``, leaving the margin ``(1 - alpha) r`` to absorb the velocity-loop error, which
    is why PTOS does not overshoot from rest. (iii) Globally, ``V = F(e) + x2**2/2`` with
    ``F(e) = int_0^e f`` is a Liénard-type Lyapunov function for the unsaturated closed loop;
    Workman (1987) proves global asymptotic stability of PTOS for the double integrator with the
    saturation included. Because the right-hand side is Lipschitz (no sign function), there is
    no sliding mode and hence no chattering in continuous time; the discrete implementation
    sub-steps so that ``k2 h_sub <= 0.2``.

    **Discretisation.** Semi-implicit (symplectic) Euler, sub-stepped:
    ``x2 += h fpt(x1 - v, x2)``, then ``x1 += h x2``, with ``v`` held over the caller's ``dt``.

    Parameters
    ----------
    r : float
        Acceleration bound of the transient (> 0), same meaning as :class:`FhanTD`'s ``r``.
    omega : float
        Linear (near-origin) bandwidth [rad/s] (> 0). Comparable to ``1/h0`` of :class:`FhanTD`.
    alpha : float
        Acceleration discount factor in (0, 1); sets the damping ``zeta = 1/sqrt(2 alpha)``.
        Default 0.5 (critically damped).

    """

    def __init__(self, r: float, omega: float, alpha: float = 0.5) -> None:
        super().__init__()
        self.r = _check_positive('r', r)
        self.omega = _check_positive('omega', omega)
        alpha = float(alpha)
        if not math.isfinite(alpha) or not 0.0 < alpha < 1.0:
            raise ValueError(f'alpha must be in (0, 1), got {alpha!r}')
        self.alpha = alpha
        self.k1 = self.omega ** 2
        self.k2 = math.sqrt(2.0 * self.k1 / alpha)
        self.y_l = self.r / self.k1

    def accel(self, e: float, x2: float) -> float:
        """PTOS acceleration for error ``e = x1 - v`` and rate ``x2`` (:func:`ptos_accel`)."""
        return ptos_accel(float(e), float(x2), self.r, self.k1, self.k2, self.y_l, self.alpha)

    def update(self, v: float, dt: float) -> Tuple[float, float]:
        """Advance one step; return ``(x1, x2)``."""
        self.x1, self.x2 = ptos_td_step(self.x1, self.x2, float(v), self.r, self.k1, self.k2,
                                        self.y_l, self.alpha, _check_dt(dt))
        return self.x1, self.x2


class SignTD(TrackingDifferentiator):
    """
    Han & Wang's (1994) time-optimal tracking differentiator with a ``sign`` switching law.

    The continuous-time law [5]: the double integrator is driven at full acceleration towards the
    time-optimal switching curve ``x2 |x2| / (2 r) = -(x1 - v)``::

        x1' = x2
        x2' = -r sign(x1 - v + x2 |x2| / (2 r))

    In continuous time the state reaches ``v`` in minimum time and then slides on the curve; in
    discrete time (here forward Euler at the caller's ``dt``, ``v`` held over the step, as Han
    first used it) the state cannot stay on the curve: near the target the switching function
    keeps changing sign and ``x2`` settles into a limit cycle (a triangle wave of a few
    ``r dt``, changing by ``r dt`` every step), i.e. it chatters. This is what the later discrete
    :func:`fhan` (Han 2009) was designed to remove; the class is kept as that baseline.

    Parameters
    ----------
    r : float
        Acceleration bound ("speed factor", > 0), unit of ``v`` per s**2.

    """

    def __init__(self, r: float) -> None:
        super().__init__()
        self.r = _check_positive('r', r)

    def update(self, v: float, dt: float) -> Tuple[float, float]:
        """Advance one step; return ``(x1, x2)``."""
        h = _check_dt(dt)
        x1, x2 = self.x1, self.x2
        u = -self.r * _sign(x1 - v + x2 * abs(x2) / (2.0 * self.r))
        self.x1 = x1 + h * x2
        self.x2 = x2 + h * u
        return self.x1, self.x2


def make_td(kind: str, **params: float) -> TrackingDifferentiator:
    """Build a TD: ``'linear'`` (r), ``'fhan'`` (r, h0), ``'improved'`` (r, omega, alpha)."""
    if kind == 'linear':
        return LinearTD(**params)
    if kind == 'fhan':
        return FhanTD(**params)
    if kind == 'improved':
        return ImprovedTD(**params)
    raise ValueError(f"td kind must be 'linear', 'fhan' or 'improved', got {kind!r}")
