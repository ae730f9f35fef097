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
6-DOF kinematics: Euler-angle (zyx) and unit-quaternion forms (Fossen 2021, Ch. 2).

Euler ↔ quaternion conversions and angle wrapping are the contract's own, re-exported from
:mod:`auv_msgs_py.frames` (not duplicated here).

References
----------
.. [1] T. I. Fossen, *Handbook of Marine Craft Hydrodynamics and Motion Control*, 2nd ed.,
   Wiley, 2021, Sec. 2.2.1 (Euler angles: Rzyx, Tzyx) and Sec. 2.2.2 (unit quaternions:
   Rquat, Tquat).
.. [2] T. Prestero, MS thesis, MIT/WHOI, 2001, Sec. 3.2, Eqs. (3.1)-(3.5).
.. [3] ``shared/reference/auv_adrc_reference.md`` §2.1-2.4.

"""
from __future__ import annotations

import math

from auv_msgs_py.frames import euler_to_quaternion, quaternion_to_euler, wrap_angle

import numpy as np

__all__ = [
    'smtrx', 'cross', 'rotation_matrix', 'euler_rate_matrix', 'quaternion_rotation',
    'quaternion_rate_matrix', 'normalize_quaternion', 'euler_to_quaternion',
    'quaternion_to_euler', 'wrap_angle', 'EULER_SINGULARITY_TOL',
]

#: |cos θ| below which :func:`euler_rate_matrix` refuses to evaluate J2 (θ within ~0.06° of ±90°).
EULER_SINGULARITY_TOL = 1e-3


def smtrx(a):
    """
    Skew-symmetric matrix S(a) with S(a) b = a × b (Fossen 2021, Sec. 2.1, ``Smtrx``).

    Parameters
    ----------
    a : array_like, shape (3,)
        The vector whose cross product the matrix applies.

    Returns
    -------
    ndarray, shape (3, 3)

    """
    a = np.asarray(a, dtype=float)
    if a.shape != (3,):
        raise ValueError(f'smtrx: expected shape (3,), got {a.shape}')
    return np.array([[0.0, -a[2], a[1]],
                     [a[2], 0.0, -a[0]],
                     [-a[1], a[0], 0.0]])


def cross(a, b):
    """Cross product a × b of 3-vectors (plain, faster than ``numpy.cross`` for one pair)."""
    return np.array([a[1] * b[2] - a[2] * b[1],
                     a[2] * b[0] - a[0] * b[2],
                     a[0] * b[1] - a[1] * b[0]])


def rotation_matrix(phi, theta, psi):
    """
    J1(η2) = Rz(ψ) Ry(θ) Rx(φ): body (FRD) → NED (Fossen 2021, Sec. 2.2.1, ``Rzyx``).

    The seed paper's printed J1 has three wrong entries (reference §2.3); this is the handbook
    form, verified orthonormal with det +1 in the tests.
    """
    cphi, sphi = math.cos(phi), math.sin(phi)
    cth, sth = math.cos(theta), math.sin(theta)
    cpsi, spsi = math.cos(psi), math.sin(psi)
    return np.array([
        [cpsi * cth, -spsi * cphi + cpsi * sth * sphi, spsi * sphi + cpsi * cphi * sth],
        [spsi * cth, cpsi * cphi + sphi * sth * spsi, -cpsi * sphi + sth * spsi * cphi],
        [-sth, cth * sphi, cth * cphi],
    ])


def euler_rate_matrix(phi, theta, tol=EULER_SINGULARITY_TOL):
    """
    J2(η2) = T(Θ) mapping body rates [p q r] to [φ̇ θ̇ ψ̇] (Fossen 2021, Sec. 2.2.1, ``Tzyx``).

    Raises
    ------
    ValueError
        If |cos θ| < ``tol``: the Euler representation is singular at θ = ±90°. The check is
        explicit because near the singularity cos θ is tiny but not zero. Use the quaternion form
        (:func:`quaternion_rate_matrix`) there.

    """
    cth = math.cos(theta)
    if abs(cth) < tol:
        raise ValueError(f'euler_rate_matrix: singular at theta = {theta!r} rad '
                         f'(|cos theta| = {abs(cth):.3e} < {tol}); use quaternions')
    cphi, sphi = math.cos(phi), math.sin(phi)
    tth = math.sin(theta) / cth
    return np.array([[1.0, sphi * tth, cphi * tth],
                     [0.0, cphi, -sphi],
                     [0.0, sphi / cth, cphi / cth]])


def _quat(q):
    q = np.asarray(q, dtype=float)
    if q.shape != (4,):
        raise ValueError(f'quaternion must have shape (4,), got {q.shape}')
    return q


def quaternion_rotation(q):
    """
    R(q) = I + 2η S(ε) + 2 S(ε)² for q = [η, ε1, ε2, ε3] (Fossen 2021, Sec. 2.2.2, ``Rquat``).

    ``q`` must be a unit quaternion (checked to 1e-6).
    """
    q = _quat(q)
    n = float(np.dot(q, q))
    if abs(n - 1.0) > 1e-6:
        raise ValueError(f'quaternion_rotation: |q|^2 = {n} is not 1')
    s = smtrx(q[1:])
    return np.eye(3) + 2.0 * q[0] * s + 2.0 * s @ s


def quaternion_rate_matrix(q):
    """T(q) (4×3) with q̇ = T(q) ω_b (Fossen 2021, Sec. 2.2.2, ``Tquat``); never singular."""
    eta, e1, e2, e3 = _quat(q)
    return 0.5 * np.array([[-e1, -e2, -e3],
                           [eta, -e3, e2],
                           [e3, eta, -e1],
                           [-e2, e1, eta]])


def normalize_quaternion(q):
    """q/|q| (a new array). Applied after every integration step."""
    q = _quat(q)
    n = math.sqrt(float(np.dot(q, q)))
    if not n > 0.0 or not math.isfinite(n):
        raise ValueError(f'normalize_quaternion: cannot normalise {q}')
    return q / n
