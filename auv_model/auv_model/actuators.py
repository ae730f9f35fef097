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
Actuator dynamics: fin servos and propeller, with limits whose activity is *reported*.

Each fin (stern plane δs, rudder δr) is a first-order servo (time constant T_δ) with a position
limit ±δ_max and a rate limit |δ̇| ≤ δ̇_max; the propeller shaft speed is first order (T_n) with
|n| ≤ n_max. Over a step dt the first-order part is discretised exactly,
Δ = (c − a)(1 − e^{−dt/T}), then clipped to ±δ̇_max dt. Defaults (see
:class:`~auv_model.params.Remus100Params`): δ_max = 13.6° (Prestero 2001, Table 2.2),
δ̇_max = 0.5 rad/s and T_δ = 0.1 s (HoloOcean's Fossen port), n_max = 1525 rpm (Fossen MSS),
T_n = 1 s (PythonVehicleSimulator). Prestero's own simulator had instantaneous fins.

The compiled twin is :func:`auv_model.fast.actuator_update_fast` (tested equal).
"""
from __future__ import annotations

import math

from auv_model.state import ActuatorState

import numpy as np

__all__ = ['actuator_update', 'ActuatorTracker']


def _servo(a, c, amax, rate, tau, dt):
    pos_sat = abs(c) > amax
    cs = min(max(c, -amax), amax)
    d = (cs - a) * (1.0 - math.exp(-dt / tau))
    rate_sat = False
    if rate is not None:
        lim = rate * dt
        if abs(d) > lim:
            rate_sat = True
            d = math.copysign(lim, d)
    return a + d, pos_sat, rate_sat


def actuator_update(act, cmd, params, dt):
    """
    Advance actual actuator values ``act`` = [δs, δr, n] toward ``cmd`` over ``dt``.

    Parameters
    ----------
    act, cmd : array_like, shape (3,)
        Actual and commanded [δs, δr, n] [rad, rad, rad/s].
    params : Remus100Params
        Fin position and rate limits and time constant, shaft-speed limit and time constant.
    dt : float
        Step [s], > 0.

    Returns
    -------
    new_act : ndarray, shape (3,)
    position_saturated, rate_saturated : tuple of bool, length 3

    """
    act = np.asarray(act, dtype=float)
    cmd = np.asarray(cmd, dtype=float)
    if act.shape != (3,) or cmd.shape != (3,):
        raise ValueError('actuator_update: act and cmd must have shape (3,)')
    if not (np.all(np.isfinite(act)) and np.all(np.isfinite(cmd))):
        raise ValueError('actuator_update: act and cmd must be finite')
    if not (math.isfinite(dt) and dt > 0):
        raise ValueError(f'actuator_update: dt must be > 0, got {dt!r}')
    p = params
    s, ps0, rs0 = _servo(act[0], cmd[0], p.fin_max, p.fin_rate_max, p.fin_time_constant, dt)
    r, ps1, rs1 = _servo(act[1], cmd[1], p.fin_max, p.fin_rate_max, p.fin_time_constant, dt)
    n, ps2, rs2 = _servo(act[2], cmd[2], p.shaft_speed_max, None, p.shaft_time_constant, dt)
    return np.array([s, r, n]), (ps0, ps1, ps2), (rs0, rs1, rs2)


class ActuatorTracker:
    """Keeps the saturation counters and builds :class:`~auv_model.state.ActuatorState`."""

    def __init__(self):
        self.reset()

    def reset(self):
        """Zero the counters."""
        self._counts = [0, 0, 0]

    def record(self, act, pos_sat, rate_sat):
        """Account one step and return the resulting :class:`ActuatorState`."""
        sat = tuple(bool(a or b) for a, b in zip(pos_sat, rate_sat))
        for i, s in enumerate(sat):
            self._counts[i] += int(s)
        return ActuatorState(float(act[0]), float(act[1]), float(act[2]), sat,
                             tuple(bool(v) for v in pos_sat), tuple(bool(v) for v in rate_sat),
                             tuple(self._counts))
