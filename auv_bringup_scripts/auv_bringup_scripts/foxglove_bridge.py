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
The live Foxglove view as data: scene, frame transforms, channel plan and layout (no rclpy).

:mod:`auv_bringup_scripts.nodes.foxglove_bridge` is the thin rclpy shell that feeds these pure
functions with the vehicle's messages and serves the result over Foxglove's WebSocket protocol
(official ``foxglove-sdk``). What a Foxglove client sees:

* every topic of the graph under its ROS name (``/odom``, ``/auv1/actuators/state``, ...) as a
  ``ros2msg``/``cdr`` channel: the bridge forwards the serialized bytes as they came off DDS
  (nothing decoded, nothing re-encoded), with the full concatenated ``.msg`` definition the MCAP
  writer stores (:func:`auv_bringup_scripts.bag.definitions.message_definition`). Foxglove
  decodes them natively, so the plot panels address the same fields with the same message paths
  live and in a recorded ``.mcap`` file: one layout serves both;
* ``/foxglove/transforms`` (``foxglove.FrameTransforms``): ``world_enu -> world_ned`` (a fixed
  rotation, so the 3D panel shows depth downwards) and ``world_ned -> <ns>/base_link_frd`` per
  vehicle, from its ``odom`` (pose in ``world_ned``, quaternion rotating ``base_link_frd`` into
  ``world_ned``, :mod:`auv_msgs_py.frames`);
* ``/foxglove/scene`` (``foxglove.SceneUpdate``): per vehicle a hull (cylinder, ellipsoid nose,
  tail cone, propeller disc) drawn in its body frame -- so the transform orients it by its
  attitude -- with the four fins turned by the actual fin angles of ``actuators/state``, its track
  (line strip of recent positions in ``world_ned``) and the depth setpoint as a translucent plane.

Geometry: REMUS 100 length, diameter, fin post position and fin area from
:class:`auv_model.params.Remus100Params` (Prestero 2001, Tables 2.1, 2.2).

Fin sign (Prestero 2001, Sec. 2.2, as in :mod:`auv_msgs_py.frames`): a positive stern plane angle
pitches the fin about body +y (leading edge up, trailing edge down), which lifts the tail and
pitches the nose down; a positive rudder angle turns the fin about body +z (leading edge to
starboard), which turns the vehicle to port.

References
----------
.. [1] T. Prestero, "Verification of a six-degree of freedom simulation model for the REMUS
   autonomous underwater vehicle", MSc thesis, MIT/WHOI, 2001.
.. [2] T. I. Fossen, *Handbook of Marine Craft Hydrodynamics and Motion Control*, 2nd ed.,
   Wiley, 2021, Sec. 2.2 (NED/FRD frames, unit quaternions).

"""
from collections import deque
from dataclasses import dataclass
import math

from auv_msgs_py import frames, topics

import numpy as np

__all__ = ['DEFAULT_HOST', 'DEFAULT_PORT', 'SCENE_TOPIC', 'TRANSFORMS_TOPIC', 'ENU_FRAME',
           'NED_IN_ENU', 'Part', 'HullGeometry', 'Track', 'vehicle_parts', 'body_frame_id',
           'vehicle_namespace', 'rotate', 'scene_update', 'frame_transforms', 'layout',
           'layout_json', 'layout_topics', 'ros2msg_schema']

#: The server binds to this address unless told otherwise (``--foxglove-host``): this machine only.
DEFAULT_HOST = '127.0.0.1'
#: Foxglove's usual WebSocket port.
DEFAULT_PORT = 8765
SCENE_TOPIC = '/foxglove/scene'
TRANSFORMS_TOPIC = '/foxglove/transforms'
#: A view frame for tools that draw z up (the Foxglove 3D panel): x east, y north, z up.
ENU_FRAME = 'world_enu'
#: Orientation of ``world_ned`` in ``world_enu``, ``[η, ε1, ε2, ε3]``: 180 deg about
#: (1, 1, 0)/sqrt(2), i.e. the rotation matrix [[0, 1, 0], [1, 0, 0], [0, 0, -1]] that maps a NED
#: point to (y, x, -z) -- the same map as :func:`auv_msgs_py.frames.ned_to_enu_position`.
NED_IN_ENU = (0.0, math.sqrt(0.5), math.sqrt(0.5), 0.0)

_HULL_YELLOW = (1.0, 0.78, 0.05, 1.0)
_FIN_GREY = (0.2, 0.2, 0.22, 1.0)
_TRACK_BLUE = (0.1, 0.55, 1.0, 1.0)
_PLANE_GREEN = (0.2, 0.9, 0.4, 0.25)
#: Quaternion turning a primitive's z axis (a Foxglove cylinder's axis) onto body x: +90° about y.
_Z_TO_X = tuple(float(v) for v in frames.euler_to_quaternion(0.0, math.pi / 2, 0.0))


# ---------------------------------------------------------------------------------- geometry

def rotate(quaternion, vector):
    """
    ``vector`` rotated by the unit quaternion ``[η, ε1, ε2, ε3]`` (Fossen 2021, Eq. 2.72:
    R(q) = I + 2η S(ε) + 2 S(ε)^2, S the cross-product matrix).
    """
    eta = float(quaternion[0])
    eps = np.asarray(quaternion[1:], dtype=float)
    v = np.asarray(vector, dtype=float)
    t = 2.0 * np.cross(eps, v)
    return v + eta * t + np.cross(eps, t)


@dataclass(frozen=True)
class Part:
    """
    One primitive of the vehicle, in its body frame ``base_link_frd``.

    ``kind`` is cylinder | sphere | cube; ``quaternion`` ``[η, ε1, ε2, ε3]`` rotates the
    primitive's own axes into the body frame (a Foxglove cylinder's axis is its z); ``size`` is the
    extent along the primitive's x, y, z [m]; ``scales`` the (bottom, top) diameter scales of a
    cylinder (a cone when they differ); ``color`` RGBA in 0..1.
    """

    name: str
    kind: str
    position: tuple
    quaternion: tuple
    size: tuple
    color: tuple
    scales: tuple = (1.0, 1.0)


@dataclass(frozen=True)
class HullGeometry:
    """Dimensions of the drawn vehicle [m]."""

    length: float = 1.33      # hull length; Prestero Table 2.1
    diameter: float = 0.191   # maximum hull diameter; Prestero Table 2.1
    x_fin: float = -0.638     # fin post position from the centre of buoyancy; Prestero Table 2.2
    fin_area: float = 6.65e-3  # planform area of one fin; Prestero Table 2.2
    fin_span: float = 0.085   # drawn span of one fin (chord = area / span)

    @classmethod
    def from_params(cls, params=None):
        """The geometry of :class:`auv_model.params.Remus100Params` (defaults if ``None``)."""
        if params is None:
            from auv_model.params import Remus100Params
            params = Remus100Params()
        return cls(length=params.length, diameter=params.diameter, x_fin=params.x_fin,
                   fin_area=params.fin_area)

    @property
    def fin_chord(self):
        return self.fin_area / self.fin_span


def vehicle_parts(geometry=HullGeometry(), stern_plane=0.0, rudder=0.0):
    """
    The vehicle's primitives in ``base_link_frd`` with the fins at the given angles [rad].

    Hull: a cylinder from -0.25 L to +0.35 L, an ellipsoid nose to +0.5 L, a tail cone to -0.5 L
    and a propeller disc behind it. Stern planes (port, starboard) turn about body +y by
    ``stern_plane``, rudders (top, bottom) about body +z by ``rudder`` (see the module doc).
    """
    L, d = geometry.length, geometry.diameter
    chord, span, thick = geometry.fin_chord, geometry.fin_span, 0.01
    parts = [
        Part('hull', 'cylinder', (0.05 * L, 0.0, 0.0), _Z_TO_X, (d, d, 0.6 * L), _HULL_YELLOW),
        Part('nose', 'sphere', (0.35 * L, 0.0, 0.0), (1.0, 0.0, 0.0, 0.0), (0.3 * L, d, d),
             _HULL_YELLOW),
        # bottom of the cylinder (its -z, turned to body -x) is aft: narrow there
        Part('tail', 'cylinder', (-0.375 * L, 0.0, 0.0), _Z_TO_X, (d, d, 0.25 * L), _HULL_YELLOW,
             scales=(0.35, 1.0)),
        Part('propeller', 'cylinder', (-0.5 * L - 0.01, 0.0, 0.0), _Z_TO_X,
             (0.7 * d, 0.7 * d, 0.015), _FIN_GREY),
    ]
    q_s = tuple(float(v) for v in frames.euler_to_quaternion(0.0, stern_plane, 0.0))
    q_r = tuple(float(v) for v in frames.euler_to_quaternion(0.0, 0.0, rudder))
    off = 0.2 * d + 0.5 * span  # fin root on the tail cone (radius ~0.2 d), centre half a span out
    for name, y in (('stern_plane_port', -off), ('stern_plane_starboard', off)):
        parts.append(Part(name, 'cube', (geometry.x_fin, y, 0.0), q_s, (chord, span, thick),
                          _FIN_GREY))
    for name, z in (('rudder_top', -off), ('rudder_bottom', off)):
        parts.append(Part(name, 'cube', (geometry.x_fin, 0.0, z), q_r, (chord, thick, span),
                          _FIN_GREY))
    return parts


class Track:
    """Recent positions of one vehicle in ``world_ned`` (a new point every ``min_step`` m)."""

    def __init__(self, max_points=3000, min_step=0.2):
        if max_points < 2 or not min_step > 0:
            raise ValueError('a track needs max_points >= 2 and min_step > 0')
        self.points = deque(maxlen=int(max_points))
        self.min_step = float(min_step)

    def add(self, position):
        """Append ``position`` (3,) [m] if it is ``min_step`` from the last point (True if so)."""
        p = tuple(float(v) for v in position)
        if self.points and math.dist(p, self.points[-1]) < self.min_step:
            return False
        self.points.append(p)
        return True


def vehicle_namespace(odom_topic):
    """
    The vehicle namespace of an odometry topic: ``/auv1/odom`` -> ``/auv1``, ``/odom`` -> ``/``;
    ``None`` if the topic is not a vehicle's ``odom``.
    """
    suffix = '/' + topics.ODOM
    if not odom_topic.endswith(suffix):
        return None
    return odom_topic[:-len(suffix)] or '/'


def body_frame_id(namespace, child_frame_id=''):
    """
    The per-vehicle body frame of the transforms: ``<ns>/base_link_frd``.

    A ``child_frame_id`` that already names a vehicle (contains ``/``) is used as it is; an empty
    or bare one (``base_link_frd``) gets the namespace, so two vehicles never share a frame.
    """
    child = (child_frame_id or frames.BODY_FRAME).strip('/')
    if '/' in child:
        return child
    ns = namespace.strip('/')
    return f'{ns}/{child}' if ns else child


# ----------------------------------------------------------------------- foxglove messages

def _stamp(t_ns):
    from foxglove.messages import Timestamp
    return Timestamp(int(t_ns) // 1_000_000_000, int(t_ns) % 1_000_000_000)


def _pose(position, quaternion):
    from foxglove.messages import Pose, Quaternion, Vector3
    q = quaternion
    return Pose(position=Vector3(x=float(position[0]), y=float(position[1]), z=float(position[2])),
                orientation=Quaternion(x=float(q[1]), y=float(q[2]), z=float(q[3]), w=float(q[0])))


def _color(rgba):
    from foxglove.messages import Color
    return Color(r=rgba[0], g=rgba[1], b=rgba[2], a=rgba[3])


def _vector(v):
    from foxglove.messages import Vector3
    return Vector3(x=float(v[0]), y=float(v[1]), z=float(v[2]))


def _vehicle_entity(parts, frame_id, t_ns, entity_id):
    from foxglove.messages import CubePrimitive, CylinderPrimitive, SceneEntity, SpherePrimitive
    cylinders, spheres, cubes = [], [], []
    for p in parts:
        pose, size, color = _pose(p.position, p.quaternion), _vector(p.size), _color(p.color)
        if p.kind == 'cylinder':
            cylinders.append(CylinderPrimitive(pose=pose, size=size, bottom_scale=p.scales[0],
                                               top_scale=p.scales[1], color=color))
        elif p.kind == 'sphere':
            spheres.append(SpherePrimitive(pose=pose, size=size, color=color))
        else:
            cubes.append(CubePrimitive(pose=pose, size=size, color=color))
    return SceneEntity(timestamp=_stamp(t_ns), frame_id=frame_id, id=entity_id,
                       frame_locked=True, cylinders=cylinders, spheres=spheres, cubes=cubes)


def _track_entity(points, t_ns, entity_id):
    from foxglove.messages import LinePrimitive, LinePrimitiveLineType, Point3, SceneEntity
    line = LinePrimitive(type=LinePrimitiveLineType.LineStrip, thickness=2.0,
                         scale_invariant=True, color=_color(_TRACK_BLUE),
                         points=[Point3(x=p[0], y=p[1], z=p[2]) for p in points],
                         pose=_pose((0.0, 0.0, 0.0), (1.0, 0.0, 0.0, 0.0)))
    return SceneEntity(timestamp=_stamp(t_ns), frame_id=frames.WORLD_FRAME, id=entity_id,
                       lines=[line])


def _plane_entity(depth, center, t_ns, entity_id, size=60.0):
    from foxglove.messages import CubePrimitive, SceneEntity
    cube = CubePrimitive(pose=_pose((center[0], center[1], depth), (1.0, 0.0, 0.0, 0.0)),
                         size=_vector((size, size, 0.02)), color=_color(_PLANE_GREEN))
    return SceneEntity(timestamp=_stamp(t_ns), frame_id=frames.WORLD_FRAME, id=entity_id,
                       cubes=[cube])


def scene_update(vehicles, t_ns, geometry=HullGeometry()):
    """
    ``foxglove.SceneUpdate`` of every vehicle.

    ``vehicles``: ``{namespace: dict(frame=<body frame id>, position=(3,), fins={joint: rad},
    track=[(3,), ...], depth_setpoint=float or None)}``. Entity ids are ``<ns>/vehicle``,
    ``<ns>/track`` and ``<ns>/depth_setpoint`` (a vanished setpoint deletes its plane).
    """
    from foxglove.messages import SceneEntityDeletion, SceneEntityDeletionType, SceneUpdate
    entities, deletions = [], []
    for ns, v in sorted(vehicles.items()):
        key = ns.rstrip('/')
        fins = v.get('fins') or {}
        parts = vehicle_parts(geometry, fins.get(frames.JOINT_STERN_PLANE, 0.0),
                              fins.get(frames.JOINT_RUDDER, 0.0))
        entities.append(_vehicle_entity(parts, v['frame'], t_ns, f'{key}/vehicle'))
        if len(v.get('track') or ()) >= 2:
            entities.append(_track_entity(v['track'], t_ns, f'{key}/track'))
        if v.get('depth_setpoint') is not None:
            entities.append(_plane_entity(v['depth_setpoint'], v['position'], t_ns,
                                          f'{key}/depth_setpoint'))
        else:
            deletions.append(SceneEntityDeletion(timestamp=_stamp(t_ns),
                                                 type=SceneEntityDeletionType.MatchingId,
                                                 id=f'{key}/depth_setpoint'))
    return SceneUpdate(deletions=deletions, entities=entities)


def frame_transforms(poses, t_ns):
    """
    ``foxglove.FrameTransforms``: ``world_enu -> world_ned`` and, for each
    ``(child_frame, position (3,), quaternion [η ε1 ε2 ε3])`` of ``poses``,
    ``world_ned -> child_frame`` (the odometry pose unchanged).
    """
    from foxglove.messages import FrameTransform, FrameTransforms, Quaternion
    stamp = _stamp(t_ns)

    def tf(parent, child, p, q):
        return FrameTransform(timestamp=stamp, parent_frame_id=parent, child_frame_id=child,
                              translation=_vector(p),
                              rotation=Quaternion(x=float(q[1]), y=float(q[2]), z=float(q[3]),
                                                  w=float(q[0])))
    out = [tf(ENU_FRAME, frames.WORLD_FRAME, (0.0, 0.0, 0.0), NED_IN_ENU)]
    out += [tf(frames.WORLD_FRAME, child, p, q) for child, p, q in poses]
    return FrameTransforms(transforms=out)


def ros2msg_schema(type_name):
    """
    ``(encoding, data)`` of a ROS message type's Foxglove channel schema: the definition the
    MCAP writer stores (``ros2msg``, dependencies concatenated; ``ros2idl`` if only the .idl is
    installed); ``None`` if the type is not installed (the bridge skips such a topic).
    """
    from auv_bringup_scripts.bag.definitions import message_definition
    encoding, data = message_definition(type_name)
    return (encoding, data) if encoding else None


# ------------------------------------------------------------------------------------ layout

def _plot(title, series, y_label):
    return {
        'paths': [dict(value=v, label=lab, enabled=True, timestampMethod='receiveTime',
                       **({'lineInterpolation': 'step'} if step else {}))
                  for v, lab, step in series],
        'foxglovePanelTitle': title, 'showLegend': True, 'legendDisplay': 'floating',
        'showXAxisLabels': True, 'showYAxisLabels': True, 'isSynced': True,
        'xAxisVal': 'timestamp', 'yAxisLabel': y_label, 'timeWindowMode': 'sliding',
        'followingViewWidth': 60.0,
    }


def layout(namespace='/'):
    """
    A Foxglove layout, in the app's export format (``configById`` + ``layout`` tree).

    The 3D view follows the vehicle of ``namespace``, beside depth, pitch and fin plots.

    The plots use message paths into the forwarded ROS messages, e.g.
    ``/odom.pose.pose.position.z`` and ``/odom.pose.pose.orientation.@rpy.pitch.@degrees`` (the
    quaternion's zyx angles are Fossen's φ, θ, ψ; θ > 0 nose up).
    """
    ns = namespace.rstrip('/')
    t = {k: f'{ns}/{v}' for k, v in (('odom', topics.ODOM), ('state', topics.ACTUATORS_STATE),
                                     ('depth', topics.SETPOINT_DEPTH),
                                     ('debug', topics.debug_topic('depth')))}
    frame = body_frame_id(namespace)
    three_d = {
        'foxglovePanelTitle': '3D: vehicle, track, depth setpoint',
        'followTf': frame, 'followMode': 'follow-position', 'fixedFrame': ENU_FRAME,
        'cameraState': {'distance': 12.0, 'perspective': True, 'phi': 65.0, 'thetaOffset': 135.0,
                        'targetOffset': [0.0, 0.0, 0.0], 'fovy': 45.0, 'near': 0.05,
                        'far': 5000.0},
        'scene': {'transforms': {'showLabel': False, 'axisSize': 0.3}},
        'topics': {SCENE_TOPIC: {'visible': True}},
        'transforms': {},
        'layers': {'grid': {'visible': True, 'frameLocked': True, 'layerId': 'foxglove.Grid',
                            'instanceId': 'grid', 'label': 'surface grid', 'frameId': ENU_FRAME,
                            'size': 200, 'divisions': 40, 'lineWidth': 1, 'color': '#248eff40',
                            'position': [0, 0, 0], 'rotation': [0, 0, 0], 'order': 1}},
    }
    deg = '.@degrees'
    config = {
        '3D!auv': three_d,
        'Plot!depth': _plot('depth [m, positive down]', [
            (f'{t["odom"]}.pose.pose.position.z', 'depth', False),
            (f'{t["depth"]}.data', 'depth setpoint', True)], 'm'),
        'Plot!pitch': _plot('pitch [deg, nose up]', [
            (f'{t["odom"]}.pose.pose.orientation.@rpy.pitch{deg}', 'pitch', False)], 'deg'),
        'Plot!fins': _plot('fins [deg]', [
            (f'{t["state"]}.position[0]{deg}', 'stern plane', False),
            (f'{t["state"]}.position[1]{deg}', 'rudder', False)], 'deg'),
    }
    return {
        'configById': config,
        'globalVariables': {}, 'userNodes': {}, 'linkedGlobalVariables': [],
        'playbackConfig': {'speed': 1.0},
        'layout': {'direction': 'row', 'splitPercentage': 55, 'first': '3D!auv',
                   'second': {'direction': 'column', 'splitPercentage': 34,
                              'first': 'Plot!depth',
                              'second': {'direction': 'column', 'splitPercentage': 50,
                                         'first': 'Plot!pitch', 'second': 'Plot!fins'}}},
    }


def layout_json(namespace='/'):
    """
    The text of the shipped ``config/foxglove_layout.json``; regenerate it with ``python -m
    auv_bringup_scripts.foxglove_bridge > auv_bringup_scripts/config/foxglove_layout.json``.
    """
    import json
    return json.dumps(layout(namespace), indent=2) + '\n'


def layout_topics(doc):
    """Every topic a layout (:func:`layout`) reads: the 3D panel's topics and the plot paths."""
    out = set()
    for key, conf in doc['configById'].items():
        out.update(conf.get('topics', {}))
        for series in conf.get('paths', []):
            value = series['value']
            out.add(value.split('.', 1)[0])
    return out


if __name__ == '__main__':
    import sys
    sys.stdout.write(layout_json(sys.argv[1] if len(sys.argv) > 1 else '/'))
