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
Frame ids, joint names, units and attitude conventions of the auv-adrc contract.

Internal maths and every topic use Fossen's conventions (Fossen 2021, Ch. 2):

* world frame ``world_ned``: x north, y east, z down (so ``z`` is depth, positive down);
* body frame ``base_link_frd``: x forward, y starboard, z down, origin at the centre of buoyancy;
* Euler angles zyx (roll φ, pitch θ, yaw ψ), θ > 0 nose up, ψ measured from north towards east;
* every vehicle names its own body frame ``<ns>/base_link_frd`` (:func:`vehicle_frame`), the
  multi-robot practice of REP-105 (a per-robot prefix, no leading slash, as tf2 spells frame
  ids); the world frame ``world_ned`` is one for all vehicles, as they share one simulated world
  and the plant's odometry is drift-free (it plays the role REP-105 gives ``map``);
* unit quaternions are stored scalar first, ``[η, ε1, ε2, ε3]`` (Fossen 2021, Eq. 2.69),
  and written to ROS messages as ``x=ε1, y=ε2, z=ε3, w=η``. The quaternion rotates vectors
  from ``base_link_frd`` to ``world_ned``.

Every topic carries SI units (m, m/s, rad, rad/s, N). Degrees and rpm appear only in CLI and
report output, always with a suffix (``heading_deg``, ``propeller_rpm``). Any ENU view of the data
(REP-103: world ``world_enu`` x east, y north, z up; body ``<ns>/base_link`` x forward, y port,
z up) goes through :func:`ned_to_enu_position`, :func:`frd_to_flu_vector`,
:func:`ned_to_enu_quaternion` and the covariance maps below -- the one place where that
conversion is written.

References
----------
.. [1] T. I. Fossen, *Handbook of Marine Craft Hydrodynamics and Motion Control*, 2nd ed.,
   Wiley, 2021, Sections 2.2.1-2.2.2.
.. [2] ``../shared/reference/auv_adrc_reference.md`` Section 2.4 (Euler <-> quaternion).

"""
import math

import numpy as np

__all__ = [
    'WORLD_FRAME', 'BODY_FRAME', 'JOINT_STERN_PLANE', 'JOINT_RUDDER', 'JOINT_PROPELLER',
    'FIN_JOINTS', 'ALL_JOINTS', 'UNITS', 'euler_to_quaternion', 'quaternion_to_euler',
    'ned_to_enu_position', 'wrap_angle', 'rad_s_to_rpm', 'rpm_to_rad_s',
    'WORLD_FRAME_ENU', 'BODY_FRAME_FLU', 'vehicle_frame', 'frd_to_flu_vector',
    'quaternion_multiply', 'ned_to_enu_quaternion', 'ned_to_enu_pose_covariance',
    'frd_to_flu_twist_covariance', 'FRAME_PARAMETERS', 'resolve_frames',
]

#: Earth-fixed frame: North-East-Down. ``z`` is depth (positive down).
WORLD_FRAME = 'world_ned'
#: Body frame: Forward-Starboard-Down, origin at the centre of buoyancy.
BODY_FRAME = 'base_link_frd'
#: REP-103 views of the same frames: East-North-Up world, Forward-Left-Up body.
WORLD_FRAME_ENU = 'world_enu'
BODY_FRAME_FLU = 'base_link'

#: Stern plane (the two horizontal fins move together), position in rad. Prestero's sign:
#: a positive angle gives a negative pitch moment (nose down, the vehicle dives).
JOINT_STERN_PLANE = 'stern_plane'
#: Rudder (the two vertical fins move together), position in rad. Positive gives a negative
#: yaw moment (turn to port), per Prestero (2001).
JOINT_RUDDER = 'rudder'
#: Propeller shaft, velocity in rad/s (positive pushes the vehicle forward).
JOINT_PROPELLER = 'propeller'
FIN_JOINTS = (JOINT_STERN_PLANE, JOINT_RUDDER)
ALL_JOINTS = (JOINT_STERN_PLANE, JOINT_RUDDER, JOINT_PROPELLER)

#: Units of every quantity that crosses a topic or a parameter.
UNITS = {
    'position': 'm', 'depth': 'm', 'velocity': 'm/s', 'speed': 'm/s',
    'angle': 'rad', 'heading': 'rad', 'angular_velocity': 'rad/s',
    'fin_angle': 'rad', 'propeller_velocity': 'rad/s', 'force': 'N', 'moment': 'N*m',
    'time': 's',
}


def euler_to_quaternion(phi, theta, psi):
    """
    Unit quaternion ``[η, ε1, ε2, ε3]`` of the zyx Euler angles (φ, θ, ψ) [rad].

    Fossen (2021), Eq. (2.83)-(2.84) written with half angles; equal to the quaternion whose
    rotation matrix is J1(φ, θ, ψ) = Rz(ψ)Ry(θ)Rx(φ). Accepts scalars or equal-shape arrays;
    the quaternion is returned with the scalar part non-negative.
    """
    cphi, sphi = np.cos(np.multiply(phi, 0.5)), np.sin(np.multiply(phi, 0.5))
    cth, sth = np.cos(np.multiply(theta, 0.5)), np.sin(np.multiply(theta, 0.5))
    cpsi, spsi = np.cos(np.multiply(psi, 0.5)), np.sin(np.multiply(psi, 0.5))
    q = np.stack([
        cpsi * cth * cphi + spsi * sth * sphi,
        cpsi * cth * sphi - spsi * sth * cphi,
        cpsi * sth * cphi + spsi * cth * sphi,
        spsi * cth * cphi - cpsi * sth * sphi,
    ], axis=-1)
    sign = np.where(q[..., :1] < 0.0, -1.0, 1.0)
    return q * sign


def quaternion_to_euler(q):
    """
    Zyx Euler angles ``(φ, θ, ψ)`` [rad] of a unit quaternion ``[η, ε1, ε2, ε3]``.

    Fossen (2021), Eq. (2.95)-(2.97) (via the rotation matrix entries). θ is in [-π/2, π/2]; at
    θ = ±π/2 roll and yaw are not separable and the sum is kept in ψ. The argument of ``asin``
    is clipped to [-1, 1] so rounding near the singularity cannot produce NaN.
    """
    if np.ndim(q) == 1:  # one quaternion: scalar math is ~30x faster than numpy here
        eta, e1, e2, e3 = q.tolist() if isinstance(q, np.ndarray) else map(float, q)
        return (math.atan2(2.0 * (e2 * e3 + eta * e1), 1.0 - 2.0 * (e1 * e1 + e2 * e2)),
                -math.asin(min(1.0, max(-1.0, 2.0 * (e1 * e3 - eta * e2)))),
                math.atan2(2.0 * (e1 * e2 + eta * e3), 1.0 - 2.0 * (e2 * e2 + e3 * e3)))
    q = np.asarray(q, dtype=float)
    eta, e1, e2, e3 = q[..., 0], q[..., 1], q[..., 2], q[..., 3]
    phi = np.arctan2(2.0 * (e2 * e3 + eta * e1), 1.0 - 2.0 * (e1 * e1 + e2 * e2))
    theta = -np.arcsin(np.clip(2.0 * (e1 * e3 - eta * e2), -1.0, 1.0))
    psi = np.arctan2(2.0 * (e1 * e2 + eta * e3), 1.0 - 2.0 * (e2 * e2 + e3 * e3))
    return phi, theta, psi


def wrap_angle(angle):
    """
    Smallest signed angle: map ``angle`` [rad] to [-π, π) (Fossen's ``ssa``); scalars in,
    floats out (fast path for the controllers), arrays in, arrays out.
    """
    if isinstance(angle, (float, int)):
        return (angle + math.pi) % (2.0 * math.pi) - math.pi
    return np.mod(np.add(angle, math.pi), 2.0 * math.pi) - math.pi


def vehicle_frame(namespace, frame=BODY_FRAME):
    """
    Frame id of ``frame`` of the vehicle in ``namespace``.

    ``'/auv1'`` gives ``'auv1/base_link_frd'``.

    tf2 frame ids carry no leading slash; the root namespace (``''`` or ``'/'``) gives the bare
    frame name, so a single vehicle keeps ``base_link_frd``. The world frames are shared and never
    prefixed.
    """
    if frame in (WORLD_FRAME, WORLD_FRAME_ENU):
        return frame
    prefix = str(namespace or '').strip('/')
    return f'{prefix}/{frame}' if prefix else frame


#: ROS parameters naming the frames of ``odom`` (plant and controllers declare the same ones), as
#: ``(name, default, description, low, high, read_only)`` for
#: :func:`auv_msgs_py.nodes.shell.declare_many`.
FRAME_PARAMETERS = [
    ('frame_id', WORLD_FRAME, 'world frame of odom (header.frame_id), NED', None, None, True),
    ('child_frame_id', '', 'body frame of odom (child_frame_id), FRD; empty: '
     '<namespace>/base_link_frd of the node (base_link_frd in the root namespace)', None, None,
     True),
]


def resolve_frames(frame_id, child_frame_id, namespace):
    """
    ``(frame_id, child_frame_id)`` of the :data:`FRAME_PARAMETERS` values of a node in
    ``namespace``: an empty child frame becomes :func:`vehicle_frame` of the namespace. Frame ids
    with a leading slash or whitespace are refused (``ValueError``: tf2 rejects them).
    """
    child = child_frame_id or vehicle_frame(namespace)
    for name, value in (('frame_id', frame_id), ('child_frame_id', child)):
        if not value or value.startswith('/') or value != value.strip() or ' ' in value:
            raise ValueError(f'{name}: {value!r} is not a valid frame id (no leading slash, '
                             'no spaces, not empty)')
    return frame_id, child


#: NED <-> ENU axis swap (x<->y, z -> -z); a proper rotation (π about (1, 1, 0)/√2), its own
#: inverse.
_NED_ENU = np.array([[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]])
#: FRD <-> FLU (y -> -y, z -> -z): π about x, its own inverse.
_FRD_FLU = np.diag([1.0, -1.0, -1.0])
#: The two rotations above as quaternions [η, ε1, ε2, ε3] (Fossen 2021, Sec. 2.2.2:
#: η = cos(β/2), ε = λ sin(β/2) for a rotation β about the unit axis λ).
_Q_NED_ENU = np.array([0.0, math.sqrt(0.5), math.sqrt(0.5), 0.0])
_Q_FRD_FLU = np.array([0.0, 1.0, 0.0, 0.0])


def ned_to_enu_position(p_ned):
    """
    Convert a position from ``world_ned`` to an ENU view: (x_e, y_n, z_up) = (y, x, -z).

    The map is its own inverse, so the same function converts ENU back to NED. It applies to any
    world-frame vector (positions, world-frame velocities).
    """
    p = np.asarray(p_ned, dtype=float)
    return np.stack([p[..., 1], p[..., 0], -p[..., 2]], axis=-1)


def frd_to_flu_vector(v_frd):
    """
    A body vector (linear or angular velocity, force) from FRD to FLU: (x, -y, -z).

    Its own inverse (FLU -> FRD).
    """
    v = np.asarray(v_frd, dtype=float)
    return np.stack([v[..., 0], -v[..., 1], -v[..., 2]], axis=-1)


def quaternion_multiply(a, b):
    """
    Hamilton product ``a ⊗ b`` of scalar-first quaternions (Solà 2017, arXiv:1711.02508,
    Sec. 1.2.2 "quaternion product", written scalar first as Fossen 2021, Sec. 2.2.2):
    the rotation ``b`` followed, in the outer frame, by ``a``.
    """
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    eta_a, eps_a = a[..., 0], a[..., 1:]
    eta_b, eps_b = b[..., 0], b[..., 1:]
    eta = eta_a * eta_b - np.sum(eps_a * eps_b, axis=-1)
    eps = eta_a[..., None] * eps_b + eta_b[..., None] * eps_a + np.cross(eps_a, eps_b)
    return np.concatenate([eta[..., None], eps], axis=-1)


def ned_to_enu_quaternion(q_ned_frd):
    """
    Attitude of ``base_link`` (FLU) in ``world_enu`` from that of ``base_link_frd`` in
    ``world_ned``: q_enu_flu = q_enu_ned ⊗ q_ned_frd ⊗ q_frd_flu.

    Both outer rotations are half turns, so (up to the quaternion's sign) the map is its own
    inverse; the result is returned with η >= 0 as :func:`euler_to_quaternion` does. Example: a
    vehicle heading north level (q = [1, 0, 0, 0]) has an ENU yaw of +π/2.
    """
    q = quaternion_multiply(quaternion_multiply(_Q_NED_ENU, q_ned_frd), _Q_FRD_FLU)
    sign = np.where(q[..., :1] < 0.0, -1.0, 1.0)
    return q * sign


def _transform_covariance(cov, t3a, t3b):
    c = np.asarray(cov, dtype=float).reshape(6, 6)
    t = np.zeros((6, 6))
    t[:3, :3], t[3:, 3:] = t3a, t3b
    return t @ c @ t.T


def ned_to_enu_pose_covariance(cov):
    """
    Pose covariance (6x6 or 36, row-major, [x y z rx ry rz]) of ``world_ned``/FRD seen in the
    ENU view: positions swap as the axes do; the attitude errors (roll, pitch, yaw) become
    (roll, -pitch, -yaw) in the FLU/ENU Euler angles (ψ_enu = π/2 - ψ, θ_flu = -θ), so
    Σ' = T Σ Tᵀ with T = blockdiag(NED->ENU, FRD->FLU). Returns a (6, 6) array.
    """
    return _transform_covariance(cov, _NED_ENU, _FRD_FLU)


def frd_to_flu_twist_covariance(cov):
    """
    Twist covariance (body frame, [u v w p q r]) from FRD to FLU: Σ' = T Σ Tᵀ with
    T = blockdiag(FRD->FLU, FRD->FLU). Returns a (6, 6) array.
    """
    return _transform_covariance(cov, _FRD_FLU, _FRD_FLU)


def rad_s_to_rpm(omega):
    """Shaft speed in rpm from rad/s (display only)."""
    return np.multiply(omega, 60.0 / (2.0 * math.pi))


def rpm_to_rad_s(rpm):
    """Shaft speed in rad/s from rpm (CLI input only)."""
    return np.multiply(rpm, 2.0 * math.pi / 60.0)
