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
Fixed-step integrators with the python-control-style signature ``f(t, x, u) -> ẋ``.

Pure functions: they return new arrays and never modify ``x`` or ``u``. The input ``u`` is held
constant over the step (zero-order hold). Quaternion normalisation is *not* done here (these are
generic); :func:`step_vehicle` wraps RK4 for the 13-state vehicle and renormalises q.

References
----------
.. [1] E. Hairer, S. P. Nørsett, G. Wanner, *Solving Ordinary Differential Equations I*, 2nd ed.,
   Springer, 1993, Sec. II.1 (classical 4th-order Runge-Kutta).

"""
from __future__ import annotations

import math

from auv_model.state import QUAT

import numpy as np

__all__ = ['euler_step', 'rk4_step', 'step_vehicle']


def _check_dt(dt):
    dt = float(dt)
    if not (math.isfinite(dt) and dt > 0.0):
        raise ValueError(f'dt must be finite and > 0, got {dt!r}')
    return dt


def euler_step(f, t, x, u, dt):
    """Forward Euler: x + dt f(t, x, u) (first order)."""
    dt = _check_dt(dt)
    x = np.asarray(x, dtype=float)
    return x + dt * np.asarray(f(t, x, u), dtype=float)


def rk4_step(f, t, x, u, dt):
    """Classical 4th-order Runge-Kutta step (global error O(dt⁴))."""
    dt = _check_dt(dt)
    x = np.asarray(x, dtype=float)
    k1 = np.asarray(f(t, x, u), dtype=float)
    k2 = np.asarray(f(t + 0.5 * dt, x + 0.5 * dt * k1, u), dtype=float)
    k3 = np.asarray(f(t + 0.5 * dt, x + 0.5 * dt * k2, u), dtype=float)
    k4 = np.asarray(f(t + dt, x + dt * k3, u), dtype=float)
    return x + (dt / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)


def step_vehicle(t, x, act, params, current_ned=None, dt=0.005):
    """Reference vehicle step: RK4 of :func:`auv_model.dynamics.derivatives`, then q ← q/|q|."""
    from auv_model.dynamics import derivatives

    def f(tt, xx, uu):
        return derivatives(tt, xx, uu, params, current_ned)

    out = rk4_step(f, t, x, act, dt)
    out[QUAT] /= np.linalg.norm(out[QUAT])
    return out
