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
State-error feedback laws of ADRC: linear PD (bandwidth) and Han's NLSEF with ``fal``.

The ADRC control law is ``u = (u0 - z_last) / b0`` (see :mod:`auv_adrc_controller.adrc`); this
module computes the virtual control ``u0`` from the errors between the tracking-differentiator
outputs (v1, v2) and the ESO estimates (z1, z2):

* linear state-error feedback (Gao 2003), second order
  ``u0 = kp (v1 - z1) + kd (v2 - z2)`` with ``kp = wc**2`` and ``kd = 2 wc`` (closed-loop double
  pole at ``-wc``); first order ``u0 = kp (v1 - z1)`` with ``kp = wc`` (pole at ``-wc``);
* Han's nonlinear state-error feedback (Han 2009, NLSEF)
  ``u0 = beta1 fal(e1, alpha1, delta) + beta2 fal(e2, alpha2, delta)`` with
  ``0 < alpha1 < 1 < alpha2``.

``fal`` lives here and nowhere else; the nonlinear ESO imports it from this module.

References
----------
.. [1] J. Han, "From PID to active disturbance rejection control", IEEE Trans. Ind. Electron.
   56(3), 900-906, 2009 (the functions fal and the NLSEF combinations).
.. [2] Z. Gao, "Scaling and bandwidth-parameterization based controller tuning", Proc. ACC 2003.
.. [3] Project reference ``auv_adrc_reference.md`` sections 3.d (fal) and 3.e (laws).

"""
from __future__ import annotations

import math

from .checks import positive as _check_positive
from .jit import kernel

__all__ = ['fal', 'LinearLaw', 'Nlsef', 'law_u0', 'LAW_LINEAR', 'LAW_NLSEF']

#: Law codes of :func:`law_u0`.
LAW_LINEAR, LAW_NLSEF = 0, 1


@kernel
def fal(e: float, alpha: float, delta: float) -> float:
    """
    Han's power function with a linear zone.

    ``fal(e, a, d) = e / d**(1 - a)`` for ``|e| <= d`` and ``|e|**a * sign(e)`` otherwise
    (Han 2009; reference section 3.d). It is continuous at ``|e| = d``; the linear zone removes the
    infinite gain of ``|e|**a`` at the origin for ``a < 1``.

    Parameters
    ----------
    e : float
        Error.
    alpha : float
        Exponent (> 0). ``alpha < 1`` gives high gain for small errors, ``alpha > 1`` low gain.
    delta : float
        Half-width of the linear zone (> 0), same unit as ``e``.

    Returns
    -------
    float

    """
    ae = abs(e)
    if ae <= delta:
        return e / delta ** (1.0 - alpha)
    return math.copysign(ae ** alpha, e)


@kernel
def law_u0(code, order, g1, g2, g3, alpha1, alpha2, delta, e1, e2, e3):
    """
    Virtual control ``u0`` of the law ``code`` for the errors ``e1 = v1 - z1``,
    ``e2 = v2 - z2``, ``e3 = -z3``.

    ``LAW_LINEAR`` (Gao 2003), gains ``g1 = kp, g2 = kd, g3 = ka``: ``u0 = kp e1`` (n = 1),
    ``kp e1 + kd e2 + ka e3`` (n = 2, 3). ``LAW_NLSEF`` (Han 2009), ``g1 = beta1, g2 = beta2``:
    ``u0 = beta1 fal(e1, alpha1, delta) [+ beta2 fal(e2, alpha2, delta) for n = 2]``.
    """
    if code == LAW_NLSEF:
        u0 = g1 * fal(e1, alpha1, delta)
        if order == 2:
            u0 += g2 * fal(e2, alpha2, delta)
        return u0
    if order == 1:
        return g1 * e1
    return g1 * e1 + g2 * e2 + g3 * e3


class LinearLaw:
    """
    Linear state-error feedback parameterised by the controller bandwidth ``omega_c``.

    Parameters
    ----------
    omega_c : float
        Closed-loop bandwidth [rad/s] (> 0).
    order : int
        Plant order n (1 or 2). n = 2: ``kp = wc**2``, ``kd = 2 wc``; n = 1: ``kp = wc``.

    """

    def __init__(self, omega_c: float, order: int = 2) -> None:
        self.omega_c = _check_positive('omega_c', omega_c)
        if order not in (1, 2, 3):
            raise ValueError(f'order must be 1, 2 or 3, got {order!r}')
        self.order = int(order)
        w = self.omega_c
        self.ka = 0.0
        if self.order == 3:          # (s + wc)^3: k = wc^3, 3 wc^2, 3 wc
            self.kp, self.kd, self.ka = w ** 3, 3.0 * w * w, 3.0 * w
        elif self.order == 2:
            self.kp = w ** 2
            self.kd = 2.0 * w
        else:
            self.kp = w
            self.kd = 0.0

    def reset(self) -> None:
        """Stateless; present for a uniform interface."""

    def __call__(self, e1: float, e2: float = 0.0, e3: float = 0.0) -> float:
        """Return ``u0`` for the errors ``e1 = v1 - z1``, ``e2 = v2 - z2`` (, ``e3 = -z3``)."""
        return law_u0(LAW_LINEAR, self.order, *self.gains, float(e1), float(e2), float(e3))

    @property
    def gains(self):
        """``(g1, g2, g3, alpha1, alpha2, delta)`` of :func:`law_u0` with ``LAW_LINEAR``."""
        return self.kp, self.kd, self.ka, 0.0, 0.0, 1.0

    code = LAW_LINEAR


class Nlsef:
    """
    Han's nonlinear state-error feedback with ``fal``.

    ``u0 = beta1 fal(e1, alpha1, delta) + beta2 fal(e2, alpha2, delta)`` (second order) or
    ``u0 = beta1 fal(e1, alpha1, delta)`` (first order).

    Parameters
    ----------
    beta1, beta2 : float
        Gains (> 0). ``beta2`` is ignored for ``order = 1``.
    alpha1, alpha2 : float
        Exponents, typically ``0 < alpha1 < 1 < alpha2`` (Han 2009).
    delta : float
        Linear-zone half-width (> 0).
    order : int
        1 or 2.

    Notes
    -----
    :meth:`from_bandwidth` chooses ``beta_i`` so that inside the linear zone the law equals the
    linear law of bandwidth ``omega_c`` (``beta1 / delta**(1 - alpha1) = kp`` etc.), which makes
    the two families comparable at equal small-signal bandwidth.

    """

    def __init__(self, beta1: float, beta2: float = 1.0, alpha1: float = 0.75,
                 alpha2: float = 1.5, delta: float = 0.1, order: int = 2) -> None:
        self.beta1 = _check_positive('beta1', beta1)
        self.beta2 = _check_positive('beta2', beta2)
        self.alpha1 = _check_positive('alpha1', alpha1)
        self.alpha2 = _check_positive('alpha2', alpha2)
        self.delta = _check_positive('delta', delta)
        if order not in (1, 2):
            raise ValueError(f'order must be 1 or 2, got {order!r}')
        self.order = int(order)

    @classmethod
    def from_bandwidth(cls, omega_c: float, order: int = 2, alpha1: float = 0.75,
                       alpha2: float = 1.5, delta: float = 0.1) -> 'Nlsef':
        """NLSEF whose small-signal (|e| <= delta) gains equal the linear law's."""
        lin = LinearLaw(omega_c, order)
        delta = _check_positive('delta', delta)
        beta1 = lin.kp * delta ** (1.0 - alpha1)
        beta2 = (lin.kd if order == 2 else 1.0) * delta ** (1.0 - alpha2)
        return cls(beta1, beta2, alpha1, alpha2, delta, order)

    def reset(self) -> None:
        """Stateless; present for a uniform interface."""

    def __call__(self, e1: float, e2: float = 0.0) -> float:
        """Return ``u0`` for the errors ``e1 = v1 - z1`` and ``e2 = v2 - z2``."""
        return law_u0(LAW_NLSEF, self.order, *self.gains, float(e1), float(e2), 0.0)

    @property
    def gains(self):
        """``(g1, g2, g3, alpha1, alpha2, delta)`` of :func:`law_u0` with ``LAW_NLSEF``."""
        return self.beta1, self.beta2, 0.0, self.alpha1, self.alpha2, self.delta

    code = LAW_NLSEF
