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
Environment: ocean current (NED) and the sensor-noise model of what the plant publishes.

Randomness always comes from a ``numpy.random.Generator`` passed in by the caller, so runs are
reproducible from a seed and the truth stays separate from the measurement.

* Current: v_c = mean + b, with b a first-order Gauss-Markov process per NED axis,
  ḃ = −b/T_c + w (Fossen 2021, Ch. 10, "first-order Gauss-Markov process" for current speed),
  discretised exactly: b_{k+1} = e^{−dt/T_c} b_k + σ √(1 − e^{−2dt/T_c}) N(0, 1), so σ is the
  stationary standard deviation [m/s] at any dt.
* Sensors: measured = truth + bias + white noise, per channel (position x/y, depth, attitude as
  Euler angles, linear and angular velocity). The bias is fixed per run: ``bias_*`` offsets plus,
  if ``bias_std_*`` > 0, one draw per :meth:`SensorNoise.draw_bias` (at plant reset).

**One draw for both simulators.** The readable plant (:class:`auv_model.plant.Plant`, step by
step) and the compiled closed loop (``auv_adrc_controller.fast``, a whole run at once) take their
random numbers from the same functions: :func:`random_streams` (the two generators of a seed),
:meth:`CurrentModel.path` (``advance`` is its one-step case) and :meth:`SensorNoise.offsets`
(``measure`` applies its one-row case); :func:`draw_run` pre-draws a whole run in the plant's
order. numpy's ``Generator`` fills an array element after element, so ``n`` draws of one row and
one draw of ``n`` rows give the same numbers.
"""
from __future__ import annotations

from dataclasses import dataclass, field
import math

from auv_model.state import VehicleState
from auv_msgs_py.frames import euler_to_quaternion, quaternion_to_euler

import numpy as np

__all__ = ['CurrentModel', 'SensorNoise', 'random_streams', 'draw_run', 'MEAS_CHANNELS']

#: Channels of :meth:`SensorNoise.offsets` (12 columns), in draw order.
MEAS_CHANNELS = ('north', 'east', 'depth', 'phi', 'theta', 'psi', 'u', 'v', 'w', 'p', 'q', 'r')


def random_streams(seed):
    """``(current, sensors)``: the two independent generators spawned from ``seed``."""
    cur_ss, noise_ss = np.random.SeedSequence(int(seed)).spawn(2)
    return np.random.default_rng(cur_ss), np.random.default_rng(noise_ss)


def _vec3(name, v):
    a = np.array(v, dtype=float).reshape(-1) if np.ndim(v) else np.full(3, float(v))
    if a.shape != (3,) or not np.all(np.isfinite(a)):
        raise ValueError(f'{name}: must be a finite scalar or 3-vector, got {v!r}')
    a.setflags(write=False)
    return a


@dataclass(frozen=True)
class CurrentModel:
    """
    Ocean current in NED: constant ``mean`` plus optional Gauss-Markov part.

    Parameters
    ----------
    mean : array_like, shape (3,)
        Constant current [m/s] in NED (north, east, down).
    sigma : float or array_like (3,)
        Stationary std of the Gauss-Markov part per axis [m/s]; 0 disables it.
    time_constant : float
        Correlation time T_c [s], > 0.

    """

    mean: np.ndarray = field(default_factory=lambda: np.zeros(3))
    sigma: np.ndarray = 0.0
    time_constant: float = 60.0

    def __post_init__(self):
        object.__setattr__(self, 'mean', _vec3('mean', self.mean))
        sig = _vec3('sigma', self.sigma)
        if np.any(sig < 0):
            raise ValueError(f'sigma: must be >= 0, got {sig}')
        object.__setattr__(self, 'sigma', sig)
        tc = float(self.time_constant)
        if not (math.isfinite(tc) and tc > 0):
            raise ValueError(f'time_constant: must be > 0, got {self.time_constant!r}')
        object.__setattr__(self, 'time_constant', tc)

    @property
    def stochastic(self):
        """True when the Gauss-Markov part is active."""
        return bool(np.any(self.sigma > 0))

    def initial(self, rng):
        """Initial Gauss-Markov state b_0 drawn from the stationary law (zeros if inactive)."""
        if not self.stochastic:
            return np.zeros(3)
        return self.sigma * rng.standard_normal(3)

    def advance(self, b, dt, rng):
        """Exact discrete Gauss-Markov update b_k → b_{k+1} (new array)."""
        return self.path(b, dt, rng, 1)[0]

    def path(self, b, dt, rng, n):
        """
        The next ``n`` Gauss-Markov states b_{k+1} .. b_{k+n} after ``b`` (array (n, 3)).

        Draws ``3 n`` standard normals from ``rng`` (none when inactive).
        """
        if not self.stochastic:
            return np.zeros((n, 3))
        from auv_model.fast import gauss_markov_fast
        a = math.exp(-dt / self.time_constant)
        w = self.sigma * math.sqrt(1.0 - a * a) * rng.standard_normal((n, 3))
        return gauss_markov_fast(np.asarray(b, dtype=float), a, w)

    def velocity(self, b):
        """Current velocity in NED [m/s] for Gauss-Markov state ``b``."""
        return self.mean + np.asarray(b, dtype=float)


@dataclass(frozen=True)
class SensorNoise:
    """
    White noise + bias per published channel (all std in SI units, ≥ 0).

    Parameters
    ----------
    position_std : float
        North/east position noise [m].
    depth_std : float
        Depth noise [m].
    attitude_std : float or (3,)
        Euler-angle noise (φ, θ, ψ) [rad].
    velocity_std, rate_std : float or (3,)
        Body linear velocity [m/s] / angular rate [rad/s] noise.
    bias_* : float or (3,)
        Fixed offsets (depth: scalar) added to every measurement.
    bias_std_* : float or (3,)
        Std of a random bias drawn once per run.

    """

    position_std: float = 0.0
    depth_std: float = 0.0
    attitude_std: np.ndarray = 0.0
    velocity_std: np.ndarray = 0.0
    rate_std: np.ndarray = 0.0
    bias_depth: float = 0.0
    bias_attitude: np.ndarray = 0.0
    bias_velocity: np.ndarray = 0.0
    bias_rate: np.ndarray = 0.0
    bias_std_depth: float = 0.0
    bias_std_attitude: np.ndarray = 0.0
    bias_std_velocity: np.ndarray = 0.0
    bias_std_rate: np.ndarray = 0.0

    def __post_init__(self):
        for name in ('position_std', 'depth_std', 'bias_depth', 'bias_std_depth'):
            v = float(getattr(self, name))
            if not math.isfinite(v):
                raise ValueError(f'{name}: must be finite, got {v!r}')
            if 'std' in name and v < 0:
                raise ValueError(f'{name}: must be >= 0, got {v!r}')
            object.__setattr__(self, name, v)
        for name in ('attitude_std', 'velocity_std', 'rate_std', 'bias_attitude',
                     'bias_velocity', 'bias_rate', 'bias_std_attitude', 'bias_std_velocity',
                     'bias_std_rate'):
            v = _vec3(name, getattr(self, name))
            if 'std' in name and np.any(v < 0):
                raise ValueError(f'{name}: must be >= 0, got {v}')
            object.__setattr__(self, name, v)

    def covariance(self):
        """
        ``(pose, twist)`` covariances (6, 6) of a measurement, as ``nav_msgs/Odometry`` carries
        them: diagonal, pose [north, east, depth, roll, pitch, yaw], twist [u, v, w, p, q, r]
        (body FRD).

        Each variance is the white-noise std² plus the random bias std² (``bias_std_*``: drawn
        once per run, unknown to the receiver, so part of its error); the fixed ``bias_*``
        offsets are deterministic and not a variance. The attitude noise is added to the zyx
        Euler angles (:meth:`measure`); geometry_msgs/PoseWithCovariance orders its orientation
        block as rotations about x, y, z, which those angles are to first order near level
        flight.
        """
        pose = np.concatenate([[self.position_std ** 2, self.position_std ** 2,
                                self.depth_std ** 2 + self.bias_std_depth ** 2],
                               self.attitude_std ** 2 + self.bias_std_attitude ** 2])
        twist = np.concatenate([self.velocity_std ** 2 + self.bias_std_velocity ** 2,
                                self.rate_std ** 2 + self.bias_std_rate ** 2])
        return np.diag(pose), np.diag(twist)

    def draw_bias(self, rng):
        """Per-run bias: dict with 'depth' (float), 'attitude', 'velocity', 'rate' (3,)."""
        return {
            'depth': self.bias_depth + self.bias_std_depth * rng.standard_normal(),
            'attitude': self.bias_attitude + self.bias_std_attitude * rng.standard_normal(3),
            'velocity': self.bias_velocity + self.bias_std_velocity * rng.standard_normal(3),
            'rate': self.bias_rate + self.bias_std_rate * rng.standard_normal(3),
        }

    def offsets(self, bias, rng, n):
        """
        Measurement errors of ``n`` samples: array (n, 12), columns :data:`MEAS_CHANNELS`
        (position north/east/depth [m], Euler angles [rad], body velocity [m/s], rates [rad/s]),
        each bias + std * N(0, 1); draws ``12 n`` standard normals from ``rng``.
        """
        std = np.concatenate([[self.position_std, self.position_std, self.depth_std],
                              self.attitude_std, self.velocity_std, self.rate_std])
        off = np.concatenate([[0.0, 0.0, bias['depth']], bias['attitude'], bias['velocity'],
                              bias['rate']])
        return off + std * rng.standard_normal((n, 12))

    def measure(self, truth, rng, bias):
        """Noisy copy of ``truth`` (a :class:`VehicleState`); ``truth`` is not modified."""
        o = self.offsets(bias, rng, 1)[0]
        phi, theta, psi = quaternion_to_euler(truth.quaternion)
        e = np.array([phi, theta, psi]) + o[3:6]
        return VehicleState(np.asarray(truth.position) + o[0:3],
                            euler_to_quaternion(e[0], e[1], e[2]), np.asarray(truth.nu) + o[6:12],
                            truth.t)


def draw_run(current, noise, seed, dt, n_steps, n_samples):
    """
    Everything random in a run of :class:`auv_model.plant.Plant`, drawn in the plant's order.

    Returns ``(vc, offsets)``: the NED current velocity [m/s] of each of the ``n_steps``
    integration steps of length ``dt`` (array (n_steps, 3)) and the measurement errors of the
    ``n_samples`` measurements (:meth:`SensorNoise.offsets`, or None without ``noise``) -- the
    numbers a ``Plant(current=current, noise=noise, seed=seed)`` uses, step by step.
    """
    rng_current, rng_noise = random_streams(seed)
    b0 = current.initial(rng_current)
    b = np.vstack([b0[None, :], current.path(b0, dt, rng_current, max(n_steps - 1, 0))])
    vc = current.velocity(b[:n_steps])
    if noise is None:
        return vc, None
    return vc, noise.offsets(noise.draw_bias(rng_noise), rng_noise, n_samples)
