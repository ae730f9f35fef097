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
The pure plant object driven by the ROS plant node, the headless simulator and benchmarks.

One :meth:`Plant.step` = actuator servos (with reported saturation) → one RK4 step of the 6-DOF
model with the new actuator values held (compiled path, :mod:`auv_model.fast`) → quaternion
normalisation → Gauss-Markov current update. Sensor noise is applied only in :meth:`measure`;
:attr:`truth` is noise-free. Randomness: two independent streams spawned from ``seed`` (current,
sensors; :func:`auv_model.environment.random_streams`), recreated on :meth:`reset`, so a run is
reproducible and calling :meth:`measure` more or less often does not change the current; the
compiled closed loop draws the same numbers (:func:`auv_model.environment.draw_run`).

The current and the noise model can be swapped between two steps (:meth:`Plant.set_disturbance`,
the plant node's run-time parameters, a mission's ``plant:`` step) without touching the state or
the streams, so the same seed with the same change before the same step gives the same run.
"""
from __future__ import annotations

import math

from auv_model.actuators import ActuatorTracker
from auv_model.environment import CurrentModel, random_streams, SensorNoise
from auv_model.fast import pack_params, plant_step_fast
from auv_model.params import Remus100Params
from auv_model.state import ActuatorCommand, ActuatorState, VehicleState

import numpy as np

__all__ = ['Plant']


class Plant:
    """
    REMUS 100 plant with actuators, current and sensors.

    Parameters
    ----------
    params : Remus100Params, optional
        Vehicle parameters (published defaults if None).
    dt : float
        Integration step [s] (default 0.005 = 200 Hz), 0 < dt <= 0.1.
    current : CurrentModel, optional
        Ocean current; None = still water.
    noise : SensorNoise, optional
        Sensor noise for :meth:`measure`; None = measurement equals truth.
    seed : int
        Seed of the random streams.
    initial : VehicleState, optional
        Initial state; default at rest at the origin, level, heading north.

    """

    def __init__(self, params=None, dt=0.005, current=None, noise=None, seed=0, initial=None):
        self.params = Remus100Params() if params is None else params
        if not isinstance(self.params, Remus100Params):
            raise ValueError('params must be a Remus100Params')
        dt = float(dt)
        if not (math.isfinite(dt) and 0.0 < dt <= 0.1):
            raise ValueError(f'dt must be in (0, 0.1] s, got {dt!r}')
        self.dt = dt
        if current is not None and not isinstance(current, CurrentModel):
            raise ValueError('current must be a CurrentModel or None')
        if noise is not None and not isinstance(noise, SensorNoise):
            raise ValueError('noise must be a SensorNoise or None')
        if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
            raise ValueError(f'seed must be a non-negative int, got {seed!r}')
        self.current = current
        self.noise = noise
        self.seed = int(seed)
        self._P = pack_params(self.params)
        self._initial = initial
        self._tracker = ActuatorTracker()
        self.reset(initial)

    # ------------------------------------------------------------------------------------
    def reset(self, initial=None, actuators=None):
        """
        Restart at ``initial`` (or the constructor's), streams reseeded.

        The actuators restart neutral, or at ``actuators`` ``(stern_plane [rad], rudder [rad],
        propeller [rad/s])``: the applied values of a logged step (``actuators/state``), so a run
        can continue from a recorded moment (a shaft at cruise speed does not spin up from rest).
        """
        act = np.zeros(3) if actuators is None else np.array(actuators, dtype=float)
        if act.shape != (3,) or not np.all(np.isfinite(act)):
            raise ValueError(f'actuators must be 3 finite values (stern_plane, rudder, '
                             f'propeller), got {actuators!r}')
        if initial is None:
            initial = self._initial
        if initial is None:
            initial = VehicleState(np.zeros(3), [1.0, 0.0, 0.0, 0.0], np.zeros(6), 0.0)
        if not isinstance(initial, VehicleState):
            raise ValueError('initial must be a VehicleState or None')
        self._x = initial.as_vector()
        self._t = initial.t
        self._act = act
        self._tracker.reset()
        self._act_state = ActuatorState(*(float(a) for a in act))
        self._rng_current, self._rng_noise = random_streams(self.seed)
        self._b = (self.current.initial(self._rng_current) if self.current is not None
                   else np.zeros(3))
        self._bias = (self.noise.draw_bias(self._rng_noise) if self.noise is not None
                      else None)
        self._truth_cache = None

    def set_disturbance(self, current=None, noise=None):
        """
        Swap the current and the sensor-noise model between two steps; returns ``self``.

        ``current``: a :class:`CurrentModel` (None = still water); ``noise``: a
        :class:`SensorNoise` (None = exact measurements). Both replace the models of the
        constructor from the next :meth:`step` / :meth:`measure` on; the vehicle state, the time,
        the actuators and the two random streams are left as they are (no reseed, no rewind).

        Continuity, so a change does not disturb the integration beyond the change itself:

        * the Gauss-Markov state b keeps its value per axis normalised by sigma (b scaled by
          sigma_new / sigma_old), so a constant-only change (mean, tau) keeps b exactly and a
          sigma change keeps the stationary law; when the Gauss-Markov part switches on from off,
          b_0 is drawn from the stationary law from the current stream (3 normals,
          :meth:`CurrentModel.initial`); switched off, b = 0;
        * the per-run sensor bias is kept when the new model's bias parameters (``bias_*``,
          ``bias_std_*``) equal the old ones; otherwise (or when noise switches on) it is drawn
          anew from the sensor stream (:meth:`SensorNoise.draw_bias`).

        Everything drawn comes from the plant's own streams in a fixed order, so a run is still
        a function of (seed, commands, changes and the step each change lands on).
        """
        if current is not None and not isinstance(current, CurrentModel):
            raise ValueError('current must be a CurrentModel or None')
        if noise is not None and not isinstance(noise, SensorNoise):
            raise ValueError('noise must be a SensorNoise or None')
        old_current, old_noise = self.current, self.noise
        if current is None or not current.stochastic:
            b = np.zeros(3)
        elif old_current is None or not old_current.stochastic:
            b = current.initial(self._rng_current)
        else:
            old_sigma = old_current.sigma
            ratio = np.divide(current.sigma, old_sigma, out=np.zeros(3), where=old_sigma > 0)
            b = np.asarray(self._b, dtype=float) * ratio
        if noise is None:
            bias = None
        elif old_noise is not None and _same_bias_law(old_noise, noise):
            bias = self._bias
        else:
            bias = noise.draw_bias(self._rng_noise)
        self.current, self.noise, self._b, self._bias = current, noise, b, bias
        return self

    def step(self, cmd):
        """Advance by :attr:`dt` under the command ``cmd`` (an :class:`ActuatorCommand`)."""
        if not isinstance(cmd, ActuatorCommand):
            raise ValueError(f'cmd must be an ActuatorCommand, got {type(cmd).__name__}')
        c = np.array([cmd.stern_plane, cmd.rudder, cmd.propeller])
        x, act, flags = plant_step_fast(self._x, self._act, c, self._P, self.current_velocity,
                                        self.dt)
        if not np.all(np.isfinite(x)):
            raise FloatingPointError(f'plant state became non-finite at t = {self._t:.3f} s')
        self._x = x
        self._act = act
        self._act_state = self._tracker.record(act, flags[:3], flags[3:])
        self._t += self.dt
        if self.current is not None:
            self._b = self.current.advance(self._b, self.dt, self._rng_current)
        self._truth_cache = None

    # ------------------------------------------------------------------------------------
    @property
    def t(self):
        """Simulation time [s]."""
        return self._t

    @property
    def current_velocity(self):
        """Ocean current in NED [m/s] used for the next step."""
        if self.current is None:
            return np.zeros(3)
        return self.current.velocity(self._b)

    @property
    def truth(self):
        """Noise-free :class:`VehicleState`."""
        if self._truth_cache is None:
            x = self._x
            self._truth_cache = VehicleState(x[0:3], x[3:7], x[7:13], self._t)
        return self._truth_cache

    @property
    def state_vector(self):
        """Copy of the 13-element truth state vector."""
        return self._x.copy()

    def measure(self):
        """Noisy :class:`VehicleState` (equals :attr:`truth` when ``noise`` is None)."""
        if self.noise is None:
            return self.truth
        return self.noise.measure(self.truth, self._rng_noise, self._bias)

    @property
    def actuators(self):
        """:class:`ActuatorState` after the last step (angles rad, shaft rad/s, flags)."""
        return self._act_state


def _same_bias_law(a, b):
    """True when two :class:`SensorNoise` models draw their per-run bias from the same law."""
    names = ('bias_depth', 'bias_attitude', 'bias_velocity', 'bias_rate', 'bias_std_depth',
             'bias_std_attitude', 'bias_std_velocity', 'bias_std_rate')
    return all(np.array_equal(getattr(a, n), getattr(b, n)) for n in names)
