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
Extended state observers (ESO): linear (bandwidth-parameterised, exact ZOH), Han's NLESO and
the rate-aided linear ESO that also uses a measured rate (:class:`RateAidedESO`).

The plant is written as ``y^(n) = f(.) + b0 u`` (n = 1 or 2), where the total disturbance ``f``
lumps unmodelled dynamics, the error of ``b0`` and external disturbances (reference section 3.d).
The ESO has ``n + 1`` states: ``z1 ~ y``, (``z2 ~ y'`` for n = 2) and ``z_last ~ f``.

Both observers are updated with ``update(y, u, dt)`` where ``u`` is the control that was *applied*
(after saturation and rate limiting) over the interval that just ended. Feeding the applied value
keeps the disturbance estimate honest when the actuator saturates, which is what gives ADRC its
natural anti-windup (reference section 3.f).

References
----------
.. [1] Z. Gao, "Scaling and bandwidth-parameterization based controller tuning", Proc. ACC 2003
   (observer poles at ``-omega_o``: ``beta = 3 wo, 3 wo**2, wo**3`` for n = 2; ``2 wo, wo**2`` for
   n = 1).
.. [2] R. Miklosovic, A. Radke, Z. Gao, "Discrete implementation and generalization of the extended
   state observer", Proc. ACC 2006; G. Herbst, "A simulative study on active disturbance rejection
   control (ADRC) as a control tool for practitioners", Electronics 2(3), 246-279, 2013
   (discrete "current observer" with exact pole mapping ``z_ESO = exp(-omega_o T)``).
.. [3] J. Han, "From PID to active disturbance rejection control", IEEE Trans. Ind. Electron.
   56(3), 900-906, 2009 (nonlinear ESO with fal).
.. [4] "Reduced order extended state observer without output derivative in ADRC", Latin
   American Applied Research 45, 2015, doi:10.52292/j.laar.2015.404 (the reduced-order ESO: when
   the output's derivative is available the ESO need not estimate it, and one order less of
   observer means less phase lag and less noise gain).
.. [5] W. T. Higgins, "A comparison of complementary and Kalman filtering", IEEE Trans. Aerosp.
   Electron. Syst. AES-11(3), 321-325, 1975 (angle from an angle sensor and a rate gyro).

"""
from __future__ import annotations

import math
from typing import Tuple

import numpy as np

from .checks import check_dt as _check_dt, positive as _check_positive
from .jit import kernel
from .laws import fal

__all__ = ['LinearESO', 'NonlinearESO', 'RateAidedESO', 'make_eso', 'eso_reset',
           'linear_eso_step', 'nonlinear_eso_step', 'rate_aided_eso_step', 'M_N', 'ESO_KINDS']

#: ESO variants by name (the ``eso`` loop parameter).
ESO_KINDS = ('linear', 'nonlinear', 'rate_aided')


def _check_b0(b0: float) -> float:
    b0 = float(b0)
    if not math.isfinite(b0) or b0 == 0.0:
        raise ValueError(f'b0 must be finite and non-zero (its sign may be negative), got {b0!r}')
    return b0


def _check_order(order: int, allowed=(1, 2)) -> int:
    if order not in allowed:
        raise ValueError(f'order must be one of {allowed} (plant order n; the ESO has n + 1 '
                         f'states), got {order!r}')
    return int(order)


# ---- step functions (one definition; numba-compiled, called by the classes below and by the
# compiled closed loop). The state ``z[zo:zo + n + 1]`` is updated in place; offsets let the
# compiled loop pass its packed vectors without making views.
#: Layout of a linear ESO's matrix vector (:meth:`LinearESO.packed`): Phi row-major with row
#: stride 4, then Gam, then L, then the gain of the measured rate (:class:`RateAidedESO`; zero
#: for the angle-only ESO).
M_PHI, M_GAM, M_L, M_LR = 0, 16, 20, 24
M_N = 28


@kernel
def eso_reset(z, zo, order, y, ydot, f):
    """Start at the measurement: ``z1 = y``, ``z2 = ydot`` (n >= 2), ``z_(n+1) = f``, else 0."""
    for i in range(order + 1):
        z[zo + i] = 0.0
    z[zo] = y
    if order >= 2:
        z[zo + 1] = ydot
    z[zo + order] = f


@kernel
def linear_eso_step(z, zo, M, mo, m, u, y):
    """
    Current-observer step of :class:`LinearESO` (Miklosovic et al. 2006; Herbst 2013):
    ``z(k) = Phi z(k-1) + Gam u(k-1) + L y(k)`` with ``Phi = A_d - L C A_d``,
    ``Gam = B_d - L C B_d``; ``m = n + 1`` states, matrices in ``M[mo:]`` (layout ``M_*``).
    """
    z0 = z[zo]
    z1 = z[zo + 1]
    z2 = z[zo + 2] if m > 2 else 0.0
    z3 = z[zo + 3] if m > 3 else 0.0
    for r in range(m):
        row = mo + M_PHI + 4 * r
        acc = M[row] * z0 + M[row + 1] * z1
        if m > 2:
            acc += M[row + 2] * z2
        if m > 3:
            acc += M[row + 3] * z3
        z[zo + r] = acc + M[mo + M_GAM + r] * u + M[mo + M_L + r] * y


@kernel
def rate_aided_eso_step(z, zo, M, mo, u, y, y_rate):
    """
    Current-observer step of :class:`RateAidedESO` (n = 2, 3 states) with the measured angle
    ``y(k)`` and rate ``y_rate(k)``: ``z(k) = Phi z(k-1) + Gam u(k-1) + L_y y(k) + L_r y_rate(k)``
    (the :func:`linear_eso_step` of the matrices in ``M[mo:]`` plus the rate gain ``M_LR``).
    """
    linear_eso_step(z, zo, M, mo, 3, u, y)
    for r in range(3):
        z[zo + r] += M[mo + M_LR + r] * y_rate


@kernel
def nonlinear_eso_step(z, zo, order, b0, beta1, beta2, beta3, alpha1, alpha2, delta, max_h, y,
                       u, h):
    """
    Han's NESO of :class:`NonlinearESO` over ``h`` (Han 2009; reference section 3.d), forward
    Euler sub-steps ``<= max_h``, ``y`` and ``u`` held; with ``e = z1 - y``, n = 2::

        z1' = z2 - beta1 e
        z2' = z3 - beta2 fal(e, alpha1, delta) + b0 u
        z3' = -beta3 fal(e, alpha2, delta)

    n = 1: ``z1' = z2 - beta1 e + b0 u``, ``z2' = -beta2 fal(e, alpha1, delta)``.
    """
    n = max(1, int(math.ceil(h / max_h)))
    hs = h / n
    bu = b0 * u
    z1 = z[zo]
    z2 = z[zo + 1]
    if order == 2:
        z3 = z[zo + 2]
        for _ in range(n):
            e = z1 - y
            z1, z2, z3 = (z1 + hs * (z2 - beta1 * e),
                          z2 + hs * (z3 - beta2 * fal(e, alpha1, delta) + bu),
                          z3 - hs * beta3 * fal(e, alpha2, delta))
        z[zo + 2] = z3
    else:
        for _ in range(n):
            e = z1 - y
            z1, z2 = (z1 + hs * (z2 - beta1 * e + bu),
                      z2 - hs * beta2 * fal(e, alpha1, delta))
    z[zo] = z1
    z[zo + 1] = z2


class _EsoBase:
    """State handling shared by both observers."""

    order: int
    b0: float
    #: True when :meth:`update` takes the measured rate ``y_rate`` (:class:`RateAidedESO`).
    uses_rate = False

    def __init__(self) -> None:
        self.z = np.zeros(self.order + 1)

    @property
    def disturbance(self) -> float:
        """Total-disturbance estimate ``z_last`` (= f)."""
        return float(self.z[-1])

    def reset(self, y: float = 0.0, ydot: float = 0.0, f: float = 0.0) -> None:
        """
        Start at the measurement: ``z1 = y``, ``z2 = ydot`` (n = 2), ``z_last = f``.

        Starting ``z1`` at the first measurement avoids the peaking kick (reference section 3.g);
        a non-zero ``f`` is used for bumpless transfer (see :meth:`Adrc.reset`).
        """
        self.z = np.zeros(self.order + 1)
        eso_reset(self.z, 0, self.order, float(y), float(ydot), float(f))

    def rate(self, u: float) -> float:
        """Estimate of ``y'``: ``z2`` for n = 2, ``z2 + b0 u`` (= f + b0 u) for n = 1."""
        if self.order >= 2:
            return float(self.z[1])
        return float(self.z[1] + self.b0 * u)


class LinearESO(_EsoBase):
    """
    Linear ESO, bandwidth parameterised (Gao 2003), exact ZOH "current observer" form.

    For plant order n the continuous model is the chain of n + 1 integrators
    ``A = shift(n + 1)``, ``B = b0 e_n``, ``C = e_1``. With sample time ``T`` the discretisation is
    the exact ZOH (Miklosovic et al. 2006; Herbst 2013; reference section 3.d)::

        n = 2: A_d = [[1, T, T**2/2], [0, 1, T], [0, 0, 1]],  B_d = [b0 T**2/2, b0 T, 0]
               L = [1 - z**3, 3/(2T) (1 - z)**2 (1 + z), (1 - z)**3 / T**2]
        n = 1: A_d = [[1, T], [0, 1]],  B_d = [b0 T, 0],  L = [1 - z**2, (1 - z)**2 / T]
        n = 3: A_d[i, j] = T**(j-i)/(j-i)!, B_d = b0 [T**3/6, T**2/2, T, 0], L by Ackermann
        z = exp(-omega_o T)
        x(k) = (A_d - L C A_d) x(k-1) + (B_d - L C B_d) u(k-1) + L y(k)

    All observer poles sit exactly at ``z = exp(-omega_o T)``, the image of the continuous poles
    ``-omega_o``, so the observer is stable for any ``omega_o T`` (unlike Euler, which needs
    ``omega_o T <~ 0.2``). The estimate is "current": it already uses ``y(k)``. Matrices are
    cached per ``T``; a varying ``dt`` recomputes them.

    Parameters
    ----------
    order : int
        Plant order n (1, 2, or 3 for the single-loop depth design).
    omega_o : float
        Observer bandwidth [rad/s] (> 0).
    b0 : float
        Input gain estimate (finite, non-zero; negative allowed).

    """

    def __init__(self, order: int, omega_o: float, b0: float) -> None:
        self.order = _check_order(order, (1, 2, 3))
        self.omega_o = _check_positive('omega_o', omega_o)
        self.b0 = _check_b0(b0)
        super().__init__()
        self._T = None
        self._M = None

    def matrices(self, T: float) -> Tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Return ``(A_d, B_d, L, Phi = A_d - L C A_d)`` for sample time ``T``."""
        T = _check_dt(T)
        z = math.exp(-self.omega_o * T)
        b0 = self.b0
        if self.order == 2:
            Ad = np.array([[1.0, T, T * T / 2.0], [0.0, 1.0, T], [0.0, 0.0, 1.0]])
            Bd = np.array([b0 * T * T / 2.0, b0 * T, 0.0])
            L = np.array([1.0 - z ** 3,
                          3.0 / (2.0 * T) * (1.0 - z) ** 2 * (1.0 + z),
                          (1.0 - z) ** 3 / (T * T)])
        elif self.order == 1:
            Ad = np.array([[1.0, T], [0.0, 1.0]])
            Bd = np.array([b0 * T, 0.0])
            L = np.array([1.0 - z * z, (1.0 - z) ** 2 / T])
        else:
            # n = 3 (4 states): exact ZOH of the integrator chain; L by Ackermann's formula for the
            # pair (A_d, C A_d) so that all poles of (I - L C) A_d sit at z
            m = 4
            Ad = np.zeros((m, m))
            for i in range(m):
                for j in range(i, m):
                    Ad[i, j] = T ** (j - i) / math.factorial(j - i)
            Bd = np.array([b0 * T ** (3 - i) / math.factorial(3 - i) for i in range(3)] + [0.0])
            Cp = Ad[0]
            obs = np.vstack([Cp @ np.linalg.matrix_power(Ad, i) for i in range(m)])
            coeffs = np.poly(np.full(m, z))
            pA = sum(c * np.linalg.matrix_power(Ad, m - i) for i, c in enumerate(coeffs))
            L = pA @ np.linalg.solve(obs, np.eye(m)[:, -1])
        Phi = Ad - np.outer(L, Ad[0])
        return Ad, Bd, L, Phi

    def packed(self, T: float) -> np.ndarray:
        """The matrices of :func:`linear_eso_step` for sample time ``T`` (layout ``M_*``)."""
        Ad, Bd, L, Phi = self.matrices(T)
        m = self.order + 1
        M = np.zeros(M_N)
        for r in range(m):
            M[M_PHI + 4 * r:M_PHI + 4 * r + m] = Phi[r]
        M[M_GAM:M_GAM + m] = Bd - L * Bd[0]
        M[M_L:M_L + m] = L
        return M

    def update(self, y: float, u: float, dt: float) -> np.ndarray:
        """One observer step: measurement ``y(k)``, applied control ``u(k-1)``; return ``z``."""
        T = float(dt)
        if T != self._T:
            self._M = self.packed(T)
            self._T = T
        linear_eso_step(self.z, 0, self._M, 0, self.order + 1, float(u), float(y))
        return self.z


class NonlinearESO(_EsoBase):
    """
    Han's nonlinear ESO with ``fal`` (Han 2009; reference section 3.d), forward Euler; the
    equations are those of its step function :func:`nonlinear_eso_step`.

    **Gains.** By default the gains are derived from a bandwidth ``omega_o`` so that inside the
    linear zone ``|e| <= delta`` the NESO is exactly the bandwidth-parameterised linear ESO:
    ``beta_i = c_i omega_o**i delta**(1 - alpha)`` with ``c = (3, 3, 1)`` (n = 2) or ``(2, 1)``
    (n = 1). Outside the zone ``fal`` (alpha < 1) lowers the gain for large errors, which limits
    peaking. Explicit ``betas`` (e.g. Han's step-size rule ``1/h, 1/(3 h**2), 2/(8**2 h**3)``) may
    be given instead.

    **Discretisation.** Forward Euler, as Han writes the NESO, sub-stepped so that
    ``omega_o h_sub <= 0.1``; the measurement ``y`` and the applied ``u`` are held over ``dt``.

    Parameters
    ----------
    order : int
        Plant order n (1 or 2).
    omega_o : float
        Small-signal observer bandwidth [rad/s] (> 0).
    b0 : float
        Input gain estimate (finite, non-zero).
    alpha1, alpha2 : float
        fal exponents for the second and third correction (defaults 0.5 and 0.25, Han 2009).
    delta : float
        fal linear-zone half-width, unit of ``y`` (> 0).
    betas : tuple of float, optional
        Explicit gains (length n + 1), overriding the bandwidth rule.

    """

    def __init__(self, order: int, omega_o: float, b0: float, alpha1: float = 0.5,
                 alpha2: float = 0.25, delta: float = 0.01, betas=None) -> None:
        self.order = _check_order(order)
        self.omega_o = _check_positive('omega_o', omega_o)
        self.b0 = _check_b0(b0)
        self.alpha1 = _check_positive('alpha1', alpha1)
        self.alpha2 = _check_positive('alpha2', alpha2)
        self.delta = _check_positive('delta', delta)
        super().__init__()
        wo, d = self.omega_o, self.delta
        if betas is None:
            if self.order == 2:
                betas = (3.0 * wo, 3.0 * wo ** 2 * d ** (1.0 - self.alpha1),
                         wo ** 3 * d ** (1.0 - self.alpha2))
            else:
                betas = (2.0 * wo, wo ** 2 * d ** (1.0 - self.alpha1))
        if len(betas) != self.order + 1:
            raise ValueError(f'betas must have {self.order + 1} entries, got {len(betas)}')
        self.betas = tuple(_check_positive(f'betas[{i}]', b) for i, b in enumerate(betas))
        self._max_h = 0.1 / self.omega_o

    def update(self, y: float, u: float, dt: float) -> np.ndarray:
        """Integrate over ``dt`` with measurement ``y`` and applied control ``u``; return ``z``."""
        b = self.betas + (0.0,)
        nonlinear_eso_step(self.z, 0, self.order, self.b0, b[0], b[1], b[2], self.alpha1,
                           self.alpha2, self.delta, self._max_h, float(y), float(u),
                           _check_dt(dt))
        return self.z


class RateAidedESO(LinearESO):
    """
    Rate-aided linear ESO of a second-order plant ``y'' = f + b0 u``: it uses the measured
    rate ``y_rate`` (the gyro's q for pitch, r for yaw) beside the measured angle ``y``.

    **Idea** (the reduced-order ESO, ref. [4]): when ``y'`` is measured, the observer need not
    estimate it from ``y`` by differentiation. The total disturbance is estimated by the
    first-order ESO of the *rate* plant ``(y')' = f + b0 u`` from ``y_rate`` (Gao 2003,
    bandwidth parameterised, n = 1), and the angle by a complementary filter (ref. [5]) that
    integrates the rate estimate and is corrected by ``y``. The measured rate replaces the
    estimated one in the error injection of the rate and disturbance states; the angle sensor
    corrects only the angle state. The combination and its discretisation below are derived
    here (not copied from a paper).

    Continuous form (``e_y = y - z1``, ``e_r = y_rate - z2``, all poles at ``-omega_o``)::

        z1' = z2 + omega_o e_y
        z2' = z3 + b0 u + 2 omega_o e_r
        z3' = omega_o**2 e_r

    **Discretisation** (as :class:`LinearESO`, Miklosovic et al. 2006): the exact ZOH
    ``A_d, B_d`` of the n = 2 integrator chain, two outputs ``C = [[1, 0, 0], [0, 1, 0]]`` and the
    current-observer gain ``L = [[1 - z, 0], [0, 1 - z**2], [0, (1 - z)**2 / T]]`` (the rate
    columns are :class:`LinearESO`'s n = 1 gain), ``z = exp(-omega_o T)``::

        x(k) = (A_d - L C A_d) x(k-1) + (B_d - L C B_d) u(k-1) + L [y(k), y_rate(k)]

    The error matrix ``(I - L C) A_d`` is block upper-triangular: its eigenvalues are
    ``1 - l_y = z`` (angle) and the two of the n = 1 ESO, both at ``z``, so all three poles sit
    exactly at ``exp(-omega_o T)`` (tested).

    **Why** (noise): the angle-only ESO reconstructs ``f`` from the angle through a third-order
    high-gain filter (noise gain ~ ``omega_o**3`` on ``z3``); here ``f`` comes from the rate
    through a second-order one (~ ``omega_o**2``), and the rate used by the law is the filtered
    gyro rate, not a differentiated angle. Body rate and Euler-angle rate differ by the
    kinematics (``theta' = q cos(phi) - r sin(phi)``, ``psi' = (q sin(phi) + r cos(phi)) /
    cos(theta)``, Fossen 2021, Eq. 2.29); at the small roll and pitch of these loops the
    difference is a slowly varying term the disturbance state absorbs.

    ``update(y, u, dt, y_rate)``: ``y_rate`` is required. Order 2 only (the loops with a rate
    sensor: the inner pitch loop and heading).
    """

    uses_rate = True

    def __init__(self, order: int, omega_o: float, b0: float) -> None:
        if order != 2:
            raise ValueError(f'the rate-aided ESO is for second-order plants (angle and measured '
                             f'rate), got order {order!r}')
        super().__init__(order, omega_o, b0)

    def matrices(self, T: float) -> Tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Return ``(A_d, B_d, L (3, 2), Phi = A_d - L C A_d)`` for sample time ``T``."""
        Ad, Bd, _, _ = super().matrices(T)
        z = math.exp(-self.omega_o * T)
        L = np.array([[1.0 - z, 0.0], [0.0, 1.0 - z * z], [0.0, (1.0 - z) ** 2 / T]])
        C = np.array([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
        return Ad, Bd, L, Ad - L @ C @ Ad

    def packed(self, T: float) -> np.ndarray:
        """The matrices of :func:`rate_aided_eso_step` for sample time ``T`` (layout ``M_*``)."""
        Ad, Bd, L, Phi = self.matrices(T)
        C = np.array([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
        M = np.zeros(M_N)
        for r in range(3):
            M[M_PHI + 4 * r:M_PHI + 4 * r + 3] = Phi[r]
        M[M_GAM:M_GAM + 3] = Bd - L @ (C @ Bd)
        M[M_L:M_L + 3] = L[:, 0]
        M[M_LR:M_LR + 3] = L[:, 1]
        return M

    def update(self, y: float, u: float, dt: float, y_rate: float = None) -> np.ndarray:
        """One step: angle ``y(k)``, rate ``y_rate(k)``, applied control ``u(k-1)``; return z."""
        if y_rate is None:
            raise ValueError('the rate-aided ESO needs the measured rate y_rate')
        T = float(dt)
        if T != self._T:
            self._M = self.packed(T)
            self._T = T
        rate_aided_eso_step(self.z, 0, self._M, 0, float(u), float(y), float(y_rate))
        return self.z


def make_eso(kind: str, order: int, omega_o: float, b0: float, **kw) -> _EsoBase:
    """
    Build an ESO by name (:data:`ESO_KINDS`): ``'linear'``, ``'nonlinear'`` or
    ``'rate_aided'`` (order 2).
    """
    if kind in ('linear', 'rate_aided'):
        if kw:
            raise ValueError(f'{kind} ESO takes no extra parameters, got {sorted(kw)}')
        return (LinearESO if kind == 'linear' else RateAidedESO)(order, omega_o, b0)
    if kind == 'nonlinear':
        return NonlinearESO(order, omega_o, b0, **kw)
    raise ValueError(f'eso kind must be one of {ESO_KINDS}, got {kind!r}')
