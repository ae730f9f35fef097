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
Message builders and parsers: numpy state <-> ROS messages of the auv-adrc contract.

* ``nav_msgs/Odometry``: pose of ``base_link_frd`` in ``world_ned`` (position in m, z = depth,
  orientation as the unit quaternion of :mod:`auv_msgs_py.frames`), twist in ``base_link_frd``
  (ν = [u v w p q r] in m/s and rad/s), as ROS's Odometry convention puts the twist in
  ``child_frame_id``.
* ``sensor_msgs/JointState``: fins (``stern_plane``, ``rudder``) use ``position`` [rad], the
  propeller uses ``velocity`` [rad/s].
* ``std_msgs/Float64`` setpoints (SI units).
* ``std_msgs/Float64MultiArray`` debug vectors: ``layout.dim[0].label`` holds the comma-separated
  field labels, ``dim[0].size`` their number, so any reader can name every element.
* ``rosgraph_msgs/Clock`` and ``diagnostic_msgs/DiagnosticArray``.

Parsers validate: NaN, infinities, unknown joints, inconsistent arrays and out-of-range values
raise :class:`auv_msgs_py.validate.ValidationError`, naming the field, the value and the range.
"""
from dataclasses import dataclass
import math

from auv_msgs_py import frames
from auv_msgs_py.frames import BODY_FRAME, JOINT_PROPELLER, WORLD_FRAME
from auv_msgs_py.validate import check_finite, check_range, validate_setpoint, ValidationError

from builtin_interfaces.msg import Time
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from nav_msgs.msg import Odometry
import numpy as np
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64, Float64MultiArray, MultiArrayDimension

__all__ = [
    'ns_to_stamp', 'stamp_to_ns', 'OdometryState', 'build_odometry', 'parse_odometry',
    'odometry_to_enu', 'build_transform',
    'build_joint_command', 'build_joint_state', 'parse_joint_state', 'build_setpoint',
    'parse_setpoint', 'build_debug', 'parse_debug', 'build_clock', 'build_diagnostics',
    'DIAG_OK', 'DIAG_WARN', 'DIAG_ERROR', 'DIAG_STALE', 'QUATERNION_NORM_TOL',
]

#: A quaternion whose norm differs from 1 by more than this is refused.
QUATERNION_NORM_TOL = 1e-6

#: builtin_interfaces/Time keeps seconds in an int32.
MAX_STAMP_NS = 2**31 * 1_000_000_000

DIAG_OK = DiagnosticStatus.OK
DIAG_WARN = DiagnosticStatus.WARN
DIAG_ERROR = DiagnosticStatus.ERROR
DIAG_STALE = DiagnosticStatus.STALE


def ns_to_stamp(t_ns):
    """``builtin_interfaces/Time`` of an integer time in nanoseconds (>= 0)."""
    t_ns = int(t_ns)
    if not 0 <= t_ns < MAX_STAMP_NS:
        raise ValidationError('stamp', t_ns, f'outside the allowed range [0, {MAX_STAMP_NS})',
                              'ns')
    return Time(sec=t_ns // 1_000_000_000, nanosec=t_ns % 1_000_000_000)


def stamp_to_ns(stamp):
    """Integer nanoseconds of a ``builtin_interfaces/Time``."""
    return int(stamp.sec) * 1_000_000_000 + int(stamp.nanosec)


@dataclass(frozen=True)
class OdometryState:
    """
    A parsed Odometry: ``position`` (3,) NED [m], ``quaternion`` (4,) [η ε1 ε2 ε3],
    ``nu`` (6,) FRD [m/s, rad/s], ``stamp_ns`` [ns].
    """

    stamp_ns: int
    position: np.ndarray
    quaternion: np.ndarray
    nu: np.ndarray

    @property
    def t(self):
        """Stamp in seconds."""
        return self.stamp_ns * 1e-9

    @property
    def euler(self):
        """(φ, θ, ψ) [rad], derived from the quaternion."""
        return tuple(float(a) for a in frames.quaternion_to_euler(self.quaternion))

    @property
    def depth(self):
        """Depth [m, positive down]: z of ``world_ned``."""
        return float(self.position[2])


def _finite_vector(field, values, n):
    arr = np.asarray(values, dtype=float)
    if arr.shape != (n,):
        raise ValidationError(field, list(np.ravel(arr)), f'not a vector of {n} numbers')
    bad = ~np.isfinite(arr)
    if bad.any():
        i = int(np.argmax(bad))
        raise ValidationError(f'{field}[{i}]', float(arr[i]),
                              'not finite (NaN and infinities are refused)')
    return arr


def _set_stamped_pose(msg, xyz, wxyz, position, quaternion, stamp_ns, frame_id, child_frame_id):
    """
    Set the header, child frame and pose of a stamped message, both vectors checked finite.

    ``position`` goes into ``xyz`` (a Point or Vector3), ``quaternion`` (w, x, y, z) into ``wxyz``.
    """
    p = _finite_vector('position', position, 3)
    q = _finite_vector('quaternion', quaternion, 4)
    msg.header.stamp = ns_to_stamp(stamp_ns)
    msg.header.frame_id = frame_id
    msg.child_frame_id = child_frame_id
    xyz.x, xyz.y, xyz.z = float(p[0]), float(p[1]), float(p[2])
    wxyz.w, wxyz.x, wxyz.y, wxyz.z = float(q[0]), float(q[1]), float(q[2]), float(q[3])


def build_odometry(position, quaternion, nu, stamp_ns, frame_id=WORLD_FRAME,
                   child_frame_id=BODY_FRAME, pose_covariance=None, twist_covariance=None):
    """``nav_msgs/Odometry`` of a vehicle state (see the module doc for frames and units)."""
    msg = Odometry()
    _set_stamped_pose(msg, msg.pose.pose.position, msg.pose.pose.orientation, position,
                      quaternion, stamp_ns, frame_id, child_frame_id)
    v = _finite_vector('nu', nu, 6)
    lin, ang = msg.twist.twist.linear, msg.twist.twist.angular
    lin.x, lin.y, lin.z = float(v[0]), float(v[1]), float(v[2])
    ang.x, ang.y, ang.z = float(v[3]), float(v[4]), float(v[5])
    if pose_covariance is not None:
        msg.pose.covariance = np.asarray(pose_covariance, dtype=float).reshape(36)
    if twist_covariance is not None:
        msg.twist.covariance = np.asarray(twist_covariance, dtype=float).reshape(36)
    return msg


def parse_odometry(msg, frame_id=WORLD_FRAME, child_frame_id=None):
    """
    Validated :class:`OdometryState` of an Odometry message.

    Refuses non-finite values, a quaternion that is not unit length (within
    :data:`QUATERNION_NORM_TOL`) and frames other than ``frame_id``/``child_frame_id``
    (an empty frame id is accepted, as many hand-written publishers leave it empty).
    ``child_frame_id=None`` accepts the body frame of any vehicle (``base_link_frd`` or
    ``<ns>/base_link_frd``, :func:`auv_msgs_py.frames.vehicle_frame`); the controllers pass their
    configured frame and accept only that one.
    """
    if msg.header.frame_id not in ('', frame_id):
        raise ValidationError('header.frame_id', msg.header.frame_id, f'not {frame_id!r}')
    child = msg.child_frame_id
    if child_frame_id is None:
        if child not in ('', BODY_FRAME) and not child.endswith('/' + BODY_FRAME):
            raise ValidationError('child_frame_id', child,
                                  f'not a vehicle body frame (<ns>/{BODY_FRAME})')
    elif child not in ('', child_frame_id):
        raise ValidationError('child_frame_id', child, f'not {child_frame_id!r}')
    pp, o = msg.pose.pose.position, msg.pose.pose.orientation
    lin, ang = msg.twist.twist.linear, msg.twist.twist.angular
    position = _finite_vector('pose.position', (pp.x, pp.y, pp.z), 3)
    quat = _finite_vector('pose.orientation', (o.w, o.x, o.y, o.z), 4)
    norm = math.sqrt(float(quat @ quat))
    if abs(norm - 1.0) > QUATERNION_NORM_TOL:
        raise ValidationError('pose.orientation', norm,
                              f'not a unit quaternion (norm must be 1 +- {QUATERNION_NORM_TOL:g})')
    nu = _finite_vector('twist', (lin.x, lin.y, lin.z, ang.x, ang.y, ang.z), 6)
    return OdometryState(stamp_to_ns(msg.header.stamp), position, quat, nu)


def build_transform(position, quaternion, stamp_ns, frame_id, child_frame_id):
    """
    ``geometry_msgs/TransformStamped`` of the pose of ``child_frame_id`` in ``frame_id`` (as
    ``/tf`` carries it: the translation and rotation that map child-frame coordinates into the
    parent frame, the same quantities as the Odometry pose).
    """
    from geometry_msgs.msg import TransformStamped
    t = TransformStamped()
    _set_stamped_pose(t, t.transform.translation, t.transform.rotation, position, quaternion,
                      stamp_ns, frame_id, child_frame_id)
    return t


def odometry_to_enu(msg):
    """
    The REP-103 view of a ``world_ned``/FRD Odometry: ``world_enu`` / ``<ns>/base_link`` (FLU),
    position, attitude, body twist and both covariances converted by :mod:`auv_msgs_py.frames`
    (stamp kept). The input is validated as :func:`parse_odometry` does.
    """
    s = parse_odometry(msg, msg.header.frame_id or WORLD_FRAME, msg.child_frame_id)
    child = msg.child_frame_id or BODY_FRAME
    if child.endswith(BODY_FRAME):
        child = child[:-len(BODY_FRAME)] + frames.BODY_FRAME_FLU
    return build_odometry(
        frames.ned_to_enu_position(s.position), frames.ned_to_enu_quaternion(s.quaternion),
        np.concatenate([frames.frd_to_flu_vector(s.nu[:3]), frames.frd_to_flu_vector(s.nu[3:])]),
        s.stamp_ns, frame_id=frames.WORLD_FRAME_ENU, child_frame_id=child,
        pose_covariance=frames.ned_to_enu_pose_covariance(msg.pose.covariance),
        twist_covariance=frames.frd_to_flu_twist_covariance(msg.twist.covariance))


def _is_velocity_joint(name):
    return name == JOINT_PROPELLER


def build_joint_command(joint, value, stamp_ns):
    """
    ``sensor_msgs/JointState`` commanding one joint: a fin angle [rad] or the propeller
    shaft speed [rad/s].
    """
    if joint not in frames.ALL_JOINTS:
        raise ValidationError('joint', joint, f'not one of {", ".join(frames.ALL_JOINTS)}')
    x = check_finite(joint, value)
    msg = JointState()
    msg.header.stamp = ns_to_stamp(stamp_ns)
    msg.name = [joint]
    if _is_velocity_joint(joint):
        msg.velocity = [x]
    else:
        msg.position = [x]
    return msg


def build_joint_state(values, stamp_ns, rates=None):
    """
    ``sensor_msgs/JointState`` of several joints (``{name: value}``), as the plant publishes
    ``actuators/state``: ``position`` holds the fin angles (0 for the propeller), ``velocity`` the
    fin rates from ``rates`` (0 if not given) and the propeller shaft speed.
    """
    rates = rates or {}
    msg = JointState()
    msg.header.stamp = ns_to_stamp(stamp_ns)
    msg.name = list(values)
    pos, vel = [], []
    for name, x in values.items():
        if name not in frames.ALL_JOINTS:
            raise ValidationError('joint', name, f'not one of {", ".join(frames.ALL_JOINTS)}')
        x = check_finite(name, x)
        if _is_velocity_joint(name):
            pos.append(0.0)
            vel.append(x)
        else:
            pos.append(x)
            vel.append(check_finite(f'{name} rate', rates.get(name, 0.0)))
    msg.position, msg.velocity = pos, vel
    return msg


def parse_joint_state(msg, limits=None):
    """
    ``{joint: value}`` of a JointState: fins from ``position``, the propeller from ``velocity``.

    ``limits`` (``{joint: (low, high)}``) adds a range check; without it only names, array
    lengths and finiteness are checked (the plant saturates and reports out-of-range commands
    itself).
    """
    names = list(msg.name)
    if not names:
        raise ValidationError('name', names, 'empty (a JointState must name its joints)')
    if len(set(names)) != len(names):
        raise ValidationError('name', names, 'repeating a joint')
    for field in ('position', 'velocity'):
        n = len(getattr(msg, field))
        if n not in (0, len(names)):
            raise ValidationError(field, n, f'of the wrong length (0 or {len(names)} expected)')
    out = {}
    for i, name in enumerate(names):
        if name not in frames.ALL_JOINTS:
            raise ValidationError('name', name, f'not one of {", ".join(frames.ALL_JOINTS)}')
        field = 'velocity' if _is_velocity_joint(name) else 'position'
        arr = getattr(msg, field)
        if len(arr) == 0:
            raise ValidationError(f'{field}', [], f'empty, but joint {name!r} needs its {field}')
        if limits and name in limits:
            out[name] = check_range(f'{name} {field}', arr[i], *limits[name])
        else:
            out[name] = check_finite(f'{name} {field}', arr[i])
    return out


def build_setpoint(kind, value, limits=None):
    """``std_msgs/Float64`` of a validated setpoint (``kind``: depth|speed|heading, SI units)."""
    return Float64(data=validate_setpoint(kind, value, limits))


def parse_setpoint(kind, msg, limits=None):
    """The validated value of a setpoint message."""
    return validate_setpoint(kind, msg.data, limits)


def build_debug(labels, values):
    """``std_msgs/Float64MultiArray`` with labelled layout (labels comma-separated in dim[0])."""
    labels = tuple(labels)
    if len(labels) != len(values):
        raise ValidationError('debug', len(values), f'not {len(labels)} values for {labels}')
    if any(',' in lb or not lb for lb in labels):
        raise ValidationError('debug labels', labels, 'invalid (labels are non-empty, no commas)')
    msg = Float64MultiArray()
    msg.layout.dim = [MultiArrayDimension(label=','.join(labels), size=len(labels),
                                          stride=len(labels))]
    msg.data = [float(v) for v in values]
    return msg


def parse_debug(msg):
    """``{label: value}`` of a debug array built by :func:`build_debug`."""
    if len(msg.layout.dim) != 1:
        raise ValidationError('layout.dim', len(msg.layout.dim), 'not 1 labelled dimension')
    labels = msg.layout.dim[0].label.split(',')
    if len(labels) != len(msg.data):
        raise ValidationError('data', len(msg.data), f'not {len(labels)} values')
    return dict(zip(labels, (float(x) for x in msg.data)))


def build_clock(t_ns):
    """``rosgraph_msgs/Clock`` at ``t_ns``."""
    return Clock(clock=ns_to_stamp(t_ns))


def build_diagnostics(name, level, message, values=None, stamp_ns=0, hardware_id='remus100'):
    """
    ``diagnostic_msgs/DiagnosticArray`` with one status for node ``name``.

    ``level`` is one of DIAG_OK, DIAG_WARN, DIAG_ERROR, DIAG_STALE; ``values`` a mapping whose
    items become KeyValue pairs (values formatted with ``str``).
    """
    status = DiagnosticStatus(level=bytes([int(level)]) if isinstance(level, int) else level,
                              name=name, message=message, hardware_id=hardware_id)
    status.values = [KeyValue(key=str(k), value=str(v)) for k, v in (values or {}).items()]
    arr = DiagnosticArray()
    arr.header.stamp = ns_to_stamp(stamp_ns)
    arr.status = [status]
    return arr
