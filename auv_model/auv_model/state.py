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
State-vector layout and the plain data objects exchanged with the plant.

One place defines the numeric layout used by every implementation (reference, fast, batch):

* vehicle state ``x`` (13): ``[x, y, z, η, ε1, ε2, ε3, u, v, w, p, q, r]`` -- NED position [m],
  unit quaternion body→NED (scalar first, Fossen 2021, Sec. 2.2.2), body velocity ν in FRD
  [m/s, rad/s];
* actuator vector ``a`` (3): ``[δs, δr, n]`` -- stern plane [rad], rudder [rad], propeller shaft
  speed [rad/s]. The actuator states are kept in a **separate** vector, not appended to ``x``: the
  dynamics take the *actual* (post-servo) actuator values, held constant over one integration step
  (zero-order hold), and :mod:`auv_model.actuators` advances them between steps.

Sign conventions are Prestero's (2001, Sec. 4.5): +δs pitches the nose down (dive), +δr yaws to
port.
"""
from __future__ import annotations

from dataclasses import dataclass, field
import math

from auv_msgs_py.frames import euler_to_quaternion, quaternion_to_euler

import numpy as np

__all__ = [
    'N_STATE', 'POS', 'QUAT', 'NU', 'NU1', 'NU2', 'I_X', 'I_Y', 'I_Z', 'I_QW', 'I_QX', 'I_QY',
    'I_QZ', 'I_U', 'I_V', 'I_W', 'I_P', 'I_Q', 'I_R', 'N_ACT', 'I_STERN', 'I_RUDDER', 'I_PROP',
    'VehicleState', 'ActuatorCommand', 'ActuatorState', 'state_vector', 'check_state_vector',
]

#: Length of the vehicle state vector.
N_STATE = 13
I_X, I_Y, I_Z = 0, 1, 2                 # NED position [m]
I_QW, I_QX, I_QY, I_QZ = 3, 4, 5, 6     # quaternion [η, ε1, ε2, ε3]
I_U, I_V, I_W = 7, 8, 9                 # body linear velocity [m/s]
I_P, I_Q, I_R = 10, 11, 12              # body angular velocity [rad/s]
POS = slice(0, 3)
QUAT = slice(3, 7)
NU = slice(7, 13)
NU1 = slice(7, 10)
NU2 = slice(10, 13)

#: Length of the actuator vector.
N_ACT = 3
I_STERN, I_RUDDER, I_PROP = 0, 1, 2


def _vec(name, value, n):
    a = np.array(value, dtype=float).reshape(-1) if np.ndim(value) else None
    if a is None or a.shape != (n,):
        raise ValueError(f'{name} must have shape ({n},), got {np.shape(value)}')
    if not np.all(np.isfinite(a)):
        raise ValueError(f'{name} must be finite, got {a}')
    a.setflags(write=False)
    return a


@dataclass(frozen=True)
class VehicleState:
    """
    Vehicle state: NED position, attitude quaternion, body velocity and time.

    Parameters
    ----------
    position : array_like, shape (3,)
        ``[x, y, z]`` in ``world_ned`` [m] (z is depth, positive down).
    quaternion : array_like, shape (4,)
        Unit quaternion ``[η, ε1, ε2, ε3]`` rotating body (FRD) to NED. Normalised on creation;
        a norm away from 1 by more than 1e-6 is refused.
    nu : array_like, shape (6,)
        ``[u, v, w, p, q, r]`` in ``base_link_frd`` [m/s, rad/s].
    t : float
        Time [s].

    """

    position: np.ndarray
    quaternion: np.ndarray
    nu: np.ndarray
    t: float = 0.0

    def __post_init__(self):
        object.__setattr__(self, 'position', _vec('position', self.position, 3))
        q = np.array(_vec('quaternion', self.quaternion, 4))
        nrm = float(np.linalg.norm(q))
        if abs(nrm - 1.0) > 1e-6:
            raise ValueError(f'quaternion must have unit norm, got |q| = {nrm}')
        q = q / nrm
        q.setflags(write=False)
        object.__setattr__(self, 'quaternion', q)
        object.__setattr__(self, 'nu', _vec('nu', self.nu, 6))
        t = float(self.t)
        if not math.isfinite(t):
            raise ValueError(f't must be finite, got {self.t}')
        object.__setattr__(self, 't', t)

    @classmethod
    def from_euler(cls, position, euler, nu, t=0.0):
        """Build a state from zyx Euler angles ``euler = (φ, θ, ψ)`` [rad]."""
        e = _vec('euler', euler, 3)
        return cls(position, euler_to_quaternion(e[0], e[1], e[2]), nu, t)

    @classmethod
    def from_vector(cls, x, t=0.0):
        """Build a state from the 13-element layout of this module."""
        x = _vec('x', x, N_STATE)
        q = x[QUAT] / np.linalg.norm(x[QUAT])
        return cls(x[POS], q, x[NU], t)

    @property
    def euler(self):
        """``(φ, θ, ψ)`` [rad] derived from the quaternion (Fossen 2021, Sec. 2.2.3)."""
        phi, theta, psi = quaternion_to_euler(self.quaternion)
        return float(phi), float(theta), float(psi)

    @property
    def depth(self):
        """Depth [m] = NED z."""
        return float(self.position[2])

    def as_vector(self):
        """The 13-element state vector (a fresh writable array)."""
        return np.concatenate([self.position, self.quaternion, self.nu])


def state_vector(state):
    """13-element vector of ``state`` (a :class:`VehicleState` or an array)."""
    if isinstance(state, VehicleState):
        return state.as_vector()
    return check_state_vector(state)


def check_state_vector(x):
    """Return ``x`` as a float array of shape (13,), refusing wrong shape or non-finite values."""
    a = np.asarray(x, dtype=float)
    if a.shape != (N_STATE,):
        raise ValueError(f'state vector must have shape ({N_STATE},), got {a.shape}')
    if not np.all(np.isfinite(a)):
        raise ValueError('state vector must be finite')
    return a


@dataclass(frozen=True)
class ActuatorCommand:
    """
    Commanded actuator values (what a controller asks for).

    Parameters
    ----------
    stern_plane : float
        Stern-plane angle command δs [rad]; + gives nose down (Prestero sign).
    rudder : float
        Rudder angle command δr [rad]; + yaws to port.
    propeller : float
        Shaft speed command n [rad/s].

    Values beyond the actuator limits are accepted and saturated by the actuator model (which
    reports it); non-finite values are refused.

    """

    stern_plane: float = 0.0
    rudder: float = 0.0
    propeller: float = 0.0

    def __post_init__(self):
        for name in ('stern_plane', 'rudder', 'propeller'):
            v = getattr(self, name)
            try:
                fv = float(v)
            except (TypeError, ValueError):
                raise ValueError(f'ActuatorCommand.{name} must be a number, got {v!r}') from None
            if not math.isfinite(fv):
                raise ValueError(f'ActuatorCommand.{name} must be finite, got {v!r}')
            object.__setattr__(self, name, fv)

    def as_vector(self):
        """``[δs, δr, n]`` as a float array."""
        return np.array([self.stern_plane, self.rudder, self.propeller])


@dataclass(frozen=True)
class ActuatorState:
    """
    Actual actuator values after servo dynamics and limits, with saturation flags.

    Attributes
    ----------
    stern_plane, rudder : float
        Fin angles [rad].
    propeller : float
        Shaft speed [rad/s].
    saturated : tuple of bool
        Per actuator ``(stern_plane, rudder, propeller)``: True when, on the last step, the command
        was clipped to the position limit or the servo hit its rate limit.
    position_saturated, rate_saturated : tuple of bool
        The two causes separately.
    saturation_counts : tuple of int
        Number of steps since reset during which each actuator was saturated.

    """

    stern_plane: float = 0.0
    rudder: float = 0.0
    propeller: float = 0.0
    saturated: tuple = (False, False, False)
    position_saturated: tuple = (False, False, False)
    rate_saturated: tuple = (False, False, False)
    saturation_counts: tuple = field(default=(0, 0, 0))

    def as_vector(self):
        """``[δs, δr, n]`` as a float array."""
        return np.array([self.stern_plane, self.rudder, self.propeller])
