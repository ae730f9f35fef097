"""The live Foxglove view without DDS: scene geometry, frames, layout and the bringup spec.

The vehicle drawn in ``base_link_frd`` and placed by the odometry quaternion must show its real
attitude (nose up when θ > 0) and its fins as deflected by Prestero's sign convention; the ENU
view frame must be the same map as :func:`auv_msgs_py.frames.ned_to_enu_position`; the shipped
layout must be the generated one and read only topics the bridge serves.
"""
import json
import math
import os
import textwrap

import numpy as np
import pytest

from auv_bringup_scripts import foxglove_bridge as fb
from auv_bringup_scripts import paths
from auv_bringup_scripts.launch.processes import build_specs, SystemFileError
from auv_bringup_scripts.yaml_lines import load_yaml_with_lines
from auv_msgs_py import frames, topics

pytest.importorskip('foxglove')


def part(parts, name):
    return next(p for p in parts if p.name == name)


def world_point(position, q_body_to_world, body_point):
    """Where a body-frame point is in world_ned when the body frame sits at ``position`` with
    orientation ``q`` (the transform world_ned -> base_link_frd the bridge publishes)."""
    return np.asarray(position) + fb.rotate(q_body_to_world, body_point)


def test_enu_view_frame_is_the_contract_ned_to_enu_map():
    rng = np.random.default_rng(3)
    for p in rng.normal(size=(20, 3)) * 50.0:
        np.testing.assert_allclose(fb.rotate(fb.NED_IN_ENU, p), frames.ned_to_enu_position(p),
                                   atol=1e-12)


def test_the_hull_shows_the_attitude_of_the_odometry():
    parts = fb.vehicle_parts(fb.HullGeometry.from_params())
    nose = np.array(part(parts, 'nose').position) + [0.15 * 1.33, 0.0, 0.0]  # the nose tip
    assert nose[0] == pytest.approx(1.33 / 2)
    position = (10.0, 5.0, 8.0)
    theta, psi = math.radians(15.0), math.radians(90.0)   # nose up, heading east
    q = frames.euler_to_quaternion(0.0, theta, psi)
    tip = world_point(position, q, nose)
    assert tip[2] == pytest.approx(8.0 - 0.665 * math.sin(theta))      # shallower than the centre
    assert tip[1] == pytest.approx(5.0 + 0.665 * math.cos(theta))      # ahead = east
    enu = frames.ned_to_enu_position(tip)
    assert enu[2] > -8.0                                               # higher in the 3D view


def test_fins_turn_with_prestero_sign():
    geo = fb.HullGeometry.from_params()
    lead = np.array([geo.fin_chord / 2, 0.0, 0.0])                     # leading edge of a fin
    neutral = fb.vehicle_parts(geo)
    for name in ('stern_plane_port', 'stern_plane_starboard', 'rudder_top', 'rudder_bottom'):
        p = part(neutral, name)
        assert p.position[0] == pytest.approx(geo.x_fin)
        np.testing.assert_allclose(fb.rotate(p.quaternion, lead), lead, atol=1e-12)
    bent = fb.vehicle_parts(geo, stern_plane=math.radians(10.0), rudder=math.radians(-5.0))
    for name in ('stern_plane_port', 'stern_plane_starboard'):
        edge = fb.rotate(part(bent, name).quaternion, lead)
        assert edge[2] < 0.0 and abs(edge[1]) < 1e-12   # + stern plane: leading edge up (FRD)
    for name in ('rudder_top', 'rudder_bottom'):
        edge = fb.rotate(part(bent, name).quaternion, lead)
        assert edge[1] < 0.0 and abs(edge[2]) < 1e-12   # - rudder: leading edge to port
    assert part(bent, 'stern_plane_port').position[1] < 0 < part(bent, 'stern_plane_starboard') \
        .position[1]
    assert part(bent, 'rudder_top').position[2] < 0 < part(bent, 'rudder_bottom').position[2]


def test_every_vehicle_has_its_own_body_frame():
    assert fb.body_frame_id('/auv1') == 'auv1/base_link_frd'
    assert fb.body_frame_id('/auv2', 'base_link_frd') == 'auv2/base_link_frd'
    assert fb.body_frame_id('/', '') == 'base_link_frd'
    assert fb.body_frame_id('/auv3', 'auv3/base_link_frd') == 'auv3/base_link_frd'
    assert fb.vehicle_namespace('/auv1/odom') == '/auv1'
    assert fb.vehicle_namespace('/odom') == '/'
    assert fb.vehicle_namespace('/auv1/odom/ground_truth') is None


def test_track_keeps_points_a_step_apart_and_bounded():
    tr = fb.Track(max_points=5, min_step=0.5)
    assert tr.add((0, 0, 0)) and not tr.add((0.1, 0.0, 0.2)) and tr.add((0.5, 0.0, 0.0))
    for i in range(10):
        tr.add((float(i + 2), 0.0, 0.0))
    assert len(tr.points) == 5 and tr.points[-1] == (11.0, 0.0, 0.0)
    with pytest.raises(ValueError):
        fb.Track(max_points=1)


def test_messages_encode_with_the_frames_they_name():
    vehicles = {'/auv1': dict(frame='auv1/base_link_frd', position=(1.0, 2.0, 3.0),
                              fins={frames.JOINT_STERN_PLANE: 0.1},
                              track=[(0.0, 0.0, 0.0), (1.0, 2.0, 3.0)], depth_setpoint=10.0),
                '/auv2': dict(frame='auv2/base_link_frd', position=(0.0, 20.0, 0.0), fins={},
                              track=[], depth_setpoint=None)}
    scene = fb.scene_update(vehicles, 1_700_000_000_123_456_789).encode()
    for text in (b'auv1/base_link_frd', b'auv2/base_link_frd', b'auv1/vehicle', b'auv1/track',
                 b'auv1/depth_setpoint', b'auv2/depth_setpoint', frames.WORLD_FRAME.encode()):
        assert text in scene
    assert b'auv2/track' not in scene  # fewer than two points: no line yet
    tf = fb.frame_transforms([('auv1/base_link_frd', (1.0, 2.0, 3.0), (1.0, 0.0, 0.0, 0.0))],
                             1).encode()
    for text in (b'world_enu', b'world_ned', b'auv1/base_link_frd'):
        assert text in tf


def test_forwarded_channels_carry_the_mcap_writer_schema():
    enc, data = fb.ros2msg_schema('nav_msgs/msg/Odometry')
    assert enc == 'ros2msg' and b'MSG: geometry_msgs/PoseWithCovariance' in data
    assert fb.ros2msg_schema('no_such_pkg/msg/Nothing') is None


def test_shipped_layout_is_the_generated_one_and_reads_served_topics():
    path = os.path.join(paths.share_dir('auv_bringup_scripts'), 'config', 'foxglove_layout.json')
    with open(path, encoding='utf-8') as f:
        text = f.read()
    assert text == fb.layout_json(), ('regenerate it: python -m auv_bringup_scripts.'
                                      'foxglove_bridge > auv_bringup_scripts/config/'
                                      'foxglove_layout.json')
    shipped = json.loads(text)
    served = set(topics.vehicle_topics('/').values()) | {fb.SCENE_TOPIC, fb.TRANSFORMS_TOPIC}
    used = fb.layout_topics(shipped)
    assert {'/odom', '/setpoint/depth', '/actuators/state', fb.SCENE_TOPIC} <= used <= served
    kinds = {key.split('!')[0] for key in shipped['configById']}
    assert kinds == {'3D', 'Plot'}
    tree = json.dumps(shipped['layout'])
    assert all(key in tree for key in shipped['configById'])
    assert fb.layout('/auv2')['configById']['3D!auv']['followTf'] == 'auv2/base_link_frd'


# ------------------------------------------------------------------------- bringup wiring

def resolver(package, executable):
    return [f'/bin/{executable}']


SYSTEM = 'nodes:\n  plant: {package: auv_model, executable: plant}\n'


def specs(text, **kw):
    data = load_yaml_with_lines(textwrap.dedent(text), 'system.yaml')
    return build_specs(data, 'system.yaml', resolver=resolver, share_dir=lambda p: f'/s/{p}', **kw)


def test_foxglove_flag_adds_an_optional_bridge_bound_to_localhost():
    assert [s.name for s in specs(SYSTEM)] == ['plant']
    out = specs(SYSTEM, foxglove=8765, mission='m.yaml')
    assert [s.name for s in out] == ['plant', 'foxglove_bridge', 'mission_player']
    br = out[1]
    assert br.argv[:5] == ('/bin/foxglove_bridge', '--port', '8765', '--host', '127.0.0.1')
    assert br.kind == 'foxglove' and not br.required and not br.respawn
    assert '__node:=foxglove_bridge' in br.argv
    wide = specs(SYSTEM, foxglove=0, foxglove_host='0.0.0.0')[1]
    assert wide.argv[1:5] == ('--port', '0', '--host', '0.0.0.0')


def test_system_file_key_turns_it_on_and_is_validated():
    on = specs(SYSTEM + 'foxglove: {enabled: true, port: 9000}\n')
    assert on[-1].name == 'foxglove_bridge' and on[-1].argv[1:3] == ('--port', '9000')
    assert specs(SYSTEM + 'foxglove: {port: 9000}\n')[-1].name == 'plant'   # off unless enabled
    assert specs(SYSTEM + 'foxglove: {port: 9000}\n', foxglove=8765)[-1].argv[2] == '8765'
    with pytest.raises(SystemFileError) as exc:
        specs(SYSTEM + 'foxglove:\n  enabled: true\n  port: 70000\n  colour: red\n')
    text = str(exc.value)
    assert 'system.yaml:5: foxglove.port: must be an integer >= 0 <= 65535' in text
    assert 'system.yaml:6: foxglove.colour: unknown key' in text
