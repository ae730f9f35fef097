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
Composed ADRC: tracking differentiator + extended state observer + state-error feedback.

One step of :meth:`Adrc.update` (reference sections 3.e, 3.f)::

    v1, v2 = TD(ref)                          (or v1 = ref, v2 = 0 without a TD)
    z      = ESO(y, u_applied(k-1))           (the ESO sees the saturated, rate-limited u)
    u0     = law(v1 - z1, v2 - z2)            (n = 2; n = 1: law(v1 - z1) + v2, the TD rate
                                               as feed-forward; n = 3: law(v1-z1, v2-z2, -z3))
    u      = (u0 - z_last) / b0               (Han 2009; "u = (u0 - f_hat)/b0")
    u      = clip(u, u_prev -/+ rate_limit dt)  then  clip(u, u_min, u_max)

**Anti-windup.** ADRC has no integrator in the law; the integral action is the ESO's disturbance
state. Feeding the ESO the *applied* (limited) control keeps ``z_last`` equal to what the plant
actually experienced, so during saturation the disturbance estimate does not wind up and the
loop recovers without the large overshoot of a clamped-less PI (reference section 3.f).

**Bumpless reset.** :meth:`Adrc.reset` with the measured ``y``, its rate and the control currently
applied sets ``TD = (y, ydot)``, ``ESO = (y, ydot, -b0 u)`` so that the very next output equals
``u`` when the reference equals ``y``: switching the controller in causes no jump.

References
----------
.. [1] J. Han, "From PID to active disturbance rejection control", IEEE Trans. Ind. Electron.
   56(3), 900-906, 2009.
.. [2] Z. Gao, "Scaling and bandwidth-parameterization based controller tuning", Proc. ACC 2003.

"""
from __future__ import annotations

import math
from typing import Optional, Tuple

from .checks import check_dt, finite as _finite
from .eso import _EsoBase
from .jit import kernel
from .laws import law_u0
from .td import TrackingDifferentiator

__all__ = ['Adrc', 'DEBUG_LABELS', 'adrc_control']

#: Labels of :attr:`Adrc.debug` (the layout of ``<loop>_controller/debug``). ``eso_z2`` is the rate
#: estimate and ``eso_z3`` the total-disturbance estimate for both orders.
DEBUG_LABELS = ('td_x1', 'td_x2', 'eso_z1', 'eso_z2', 'eso_z3', 'u0', 'u')


@kernel
def adrc_control(order, law, g1, g2, g3, alpha1, alpha2, delta, v1, v2, z, zo, b0, u_prev,
                 rate_limit, dt, u_min, u_max):
    """
    The ADRC law after the TD and the ESO step (ESO state ``z[zo:]``; Han 2009; Gao 2003);
    returns ``(u0, u)``.

    ``u0 = law(v1 - z1, v2 - z2)`` (n = 2), ``law(v1 - z1) + v2`` (n = 1: the TD rate as
    feed-forward), ``law(v1 - z1, v2 - z2, -z3)`` (n = 3) with the law of
    :func:`auv_adrc_controller.laws.law_u0`; ``u = (u0 - z_(n+1)) / b0``, limited to
    ``u_prev -/+ rate_limit dt`` (``rate_limit <= 0``: none), then to ``[u_min, u_max]``.
    """
    e1 = v1 - z[zo]
    if order == 1:
        u0 = law_u0(law, 1, g1, g2, g3, alpha1, alpha2, delta, e1, 0.0, 0.0) + v2
    elif order == 2:
        u0 = law_u0(law, 2, g1, g2, g3, alpha1, alpha2, delta, e1, v2 - z[zo + 1], 0.0)
    else:
        u0 = law_u0(law, order, g1, g2, g3, alpha1, alpha2, delta, e1, v2 - z[zo + 1],
                    -z[zo + 2])
    u = (u0 - z[zo + order]) / b0
    if rate_limit > 0.0:
        du = rate_limit * dt
        u = min(max(u, u_prev - du), u_prev + du)
    return u0, min(max(u, u_min), u_max)


class Adrc:
    """
    Active disturbance rejection controller of order 1 or 2.

    Parameters
    ----------
    eso : LinearESO, RateAidedESO or NonlinearESO
        Observer; its ``order`` and ``b0`` define the controller's.
    law : LinearLaw or Nlsef
        State-error feedback producing ``u0`` (same order as the ESO).
    td : TrackingDifferentiator, optional
        Reference shaper. ``None`` uses ``v1 = ref``, ``v2 = 0``.
    u_min, u_max : float
        Output limits (``u_min < u_max``).
    rate_limit : float, optional
        Maximum ``|du/dt|`` (> 0) in output unit per second; ``None`` for no limit.

    """

    def __init__(self, eso: _EsoBase, law, td: Optional[TrackingDifferentiator] = None,
                 u_min: float = -math.inf, u_max: float = math.inf,
                 rate_limit: Optional[float] = None) -> None:
        if getattr(law, 'order', eso.order) != eso.order:
            raise ValueError(f'law order {law.order} differs from ESO order {eso.order}')
        u_min, u_max = float(u_min), float(u_max)
        if math.isnan(u_min) or math.isnan(u_max) or not u_min < u_max:
            raise ValueError(f'u_min must be < u_max, got u_min={u_min!r}, u_max={u_max!r}')
        if rate_limit is not None:
            rate_limit = float(rate_limit)
            if not math.isfinite(rate_limit) or rate_limit <= 0.0:
                raise ValueError('rate_limit must be a finite number > 0 or None, got '
                                 f'{rate_limit!r}')
        self.eso = eso
        self.law = law
        self.td = td
        self.order = eso.order
        self.b0 = eso.b0
        self.u_min = u_min
        self.u_max = u_max
        self.rate_limit = rate_limit
        self.u = 0.0
        self.u0 = 0.0
        self.v1 = 0.0
        self.v2 = 0.0
        self._law = (law.code, *law.gains)
        self._rate = -1.0 if rate_limit is None else rate_limit

    def reset(self, y: float = 0.0, u: float = 0.0, ydot: float = 0.0) -> None:
        """Bumpless reset to the measured ``y`` (rate ``ydot``) and the applied control ``u``."""
        y, u, ydot = _finite('y', y), _finite('u', u), _finite('ydot', ydot)
        u = min(max(u, self.u_min), self.u_max)
        if self.td is not None:
            self.td.reset(y, ydot)
        self.eso.reset(y, ydot, f=-self.b0 * u)
        self.law.reset()
        self.u = u
        self.u0 = 0.0
        self.v1 = y
        self.v2 = ydot

    def update(self, ref: float, y: float, dt: float, y_rate: Optional[float] = None) -> float:
        """
        One step: reference ``ref``, measurement ``y``, time step ``dt`` [s]; return ``u``.

        ``y_rate`` (the measured ``y'``) is used by an ESO that takes it
        (:class:`~auv_adrc_controller.eso.RateAidedESO`, which requires it) and ignored otherwise.
        """
        dt = check_dt(dt)
        if self.td is not None:
            v1, v2 = self.td.update(ref, dt)
        else:
            v1, v2 = float(ref), 0.0
        if self.eso.uses_rate:
            z = self.eso.update(y, self.u, dt, y_rate)
        else:
            z = self.eso.update(y, self.u, dt)
        u0, u = adrc_control(self.order, *self._law, v1, v2, z, 0, self.b0, self.u, self._rate,
                             dt, self.u_min, self.u_max)
        self.v1, self.v2, self.u0, self.u = v1, v2, u0, u
        return u

    @property
    def saturated(self) -> bool:
        """True when the last output sits on an output limit."""
        return self.u <= self.u_min or self.u >= self.u_max

    @property
    def debug(self) -> Tuple[Tuple[str, ...], Tuple[float, ...]]:
        """``(labels, values)``: TD x1, x2, ESO z1, rate estimate, disturbance estimate, u0, u."""
        z = self.eso.z
        vals = (self.v1, self.v2, float(z[0]), self.eso.rate(self.u), float(z[-1]),
                self.u0, self.u)
        return DEBUG_LABELS, vals
