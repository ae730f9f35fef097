"""``auv bringup --foxglove``: a real WebSocket client against the real bringup (plant + 3 ADRC
controllers + the bridge, over DDS).

Checked the way Foxglove uses the server: the subprotocol handshake, the advertised channels
(every contract topic as ros2msg/cdr with the MCAP writer's schema, the scene and the transforms
as Foxglove protobuf schemas), the data of a subscription (odometry bytes that deserialize to the
plant's state, at the plant's rate by their stamps; transforms and scene at their rates by the
server's timestamps), that a client sending garbage and unknown channel ids disturbs neither the
server (a second client is served) nor the vehicle (the plant keeps publishing), and that the
bridge reads a vehicle topic only while a client is subscribed to it. ``auv bag play --foxglove``
serves a replayed two-vehicle file with one body frame per vehicle.
"""
import json
import os
import re
import struct
import sys
import time

import pytest

from tests.support.modes import processes
from tests.support.probe import Probe, wait_for

websockets_sync = pytest.importorskip('websockets.sync.client')
from websockets.exceptions import ConnectionClosed, InvalidHandshake  # noqa: E402

pytestmark = [pytest.mark.ros, pytest.mark.slow]

AUV = os.path.join(os.path.dirname(sys.executable), 'auv')
SUBPROTOCOL = 'foxglove.sdk.v1'
CONTRACT = ['/odom', '/odom/ground_truth', '/actuators/cmd', '/actuators/state',
            '/speed_controller/debug', '/depth_controller/debug', '/heading_controller/debug',
            '/diagnostics', '/setpoint/depth']


class Client:
    """A minimal Foxglove WebSocket client (protocol v1 framing, as the Foxglove app speaks it)."""

    def __init__(self, port, subprotocol=SUBPROTOCOL):
        self.ws = websockets_sync.connect(f'ws://127.0.0.1:{port}', subprotocols=[subprotocol],
                                          open_timeout=10, max_size=None, legacy=True)
        self.channels = {}     # topic -> advertised channel
        self.server_info = None
        self.data = {}         # subscription id -> [(server timestamp ns, payload)]
        self.next_sub = 1

    def pump(self, seconds):
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            try:
                frame = self.ws.recv(timeout=max(0.01, end - time.monotonic()))
            except TimeoutError:
                break
            if isinstance(frame, str):
                msg = json.loads(frame)
                if msg.get('op') == 'serverInfo':
                    self.server_info = msg
                elif msg.get('op') == 'advertise':
                    self.channels.update({c['topic']: c for c in msg['channels']})
            elif frame[0] == 0x01:  # message data: op, subscription id, timestamp, payload
                sub, stamp = struct.unpack_from('<IQ', frame, 1)
                self.data.setdefault(sub, []).append((stamp, frame[13:]))

    def wait_channels(self, topics, timeout=30.0):
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline and not set(topics) <= set(self.channels):
            self.pump(0.2)
        missing = set(topics) - set(self.channels)
        assert not missing, f'not advertised: {sorted(missing)}; got {sorted(self.channels)}'

    def subscribe(self, *topics):
        subs = {}
        for t in topics:
            subs[t] = self.next_sub
            self.next_sub += 1
        self.send({'op': 'subscribe', 'subscriptions': [
            {'id': i, 'channelId': self.channels[t]['id']} for t, i in subs.items()]})
        return subs

    def send(self, obj):
        self.ws.send(obj if isinstance(obj, (bytes, str)) else json.dumps(obj))

    def close(self):
        self.ws.close()


def rate_hz(samples):
    """Messages per second by the server's timestamps of the first and last sample."""
    if len(samples) < 2:
        return 0.0
    return (len(samples) - 1) / ((samples[-1][0] - samples[0][0]) * 1e-9)


def odom_stamps(samples):
    from nav_msgs.msg import Odometry
    from rclpy.serialization import deserialize_message
    out = []
    for _, payload in samples:
        msg = deserialize_message(payload, Odometry)
        out.append(convert_stamp(msg))
    return out


def bridge_readers(probe, topic):
    """The foxglove_bridge node's subscriptions to ``topic`` seen in the graph."""
    return sum(1 for info in probe.node.get_subscriptions_info_by_topic(topic)
               if info.node_name == 'foxglove_bridge')


def convert_stamp(msg):
    return msg.header.stamp.sec * 10 ** 9 + msg.header.stamp.nanosec


def test_live_view_serves_channels_rates_and_survives_a_bad_client(procs):
    procs.start('bringup', [AUV, 'bringup', '--foxglove', '0', '--ready-timeout', '120'])
    m = wait_for(lambda: re.search(r'foxglove_bridge: serving ws://localhost:(\d+) '
                                   r'\(bound to 127\.0\.0\.1\)', procs.log('bringup')), 60)
    assert m, procs.log('bringup')[-3000:]
    port = int(m.group(1))
    assert wait_for(lambda: f'all {processes(others=1)} processes ready' in procs.log('bringup'), 130), \
        procs.log('bringup')[-3000:]
    probe = Probe(procs.domain_id)
    clients = []
    try:
        from nav_msgs.msg import Odometry
        probe.publish_setpoint('depth', 5.0)
        probe.subscribe('/odom', Odometry)   # what the plant published, as a reliable reader saw
        a = Client(port)
        clients.append(a)
        a.wait_channels(CONTRACT + ['/foxglove/scene', '/foxglove/transforms'])
        assert a.ws.subprotocol == SUBPROTOCOL and a.server_info['name'] == 'auv-adrc'
        odom = a.channels['/odom']
        assert (odom['encoding'], odom['schemaName'], odom['schemaEncoding']) == \
            ('cdr', 'nav_msgs/msg/Odometry', 'ros2msg')
        assert 'MSG: geometry_msgs/PoseWithCovariance' in odom['schema']
        for topic, schema in (('/foxglove/scene', 'foxglove.SceneUpdate'),
                              ('/foxglove/transforms', 'foxglove.FrameTransforms')):
            assert (a.channels[topic]['encoding'], a.channels[topic]['schemaName']) == \
                ('protobuf', schema)

        # nobody subscribed yet: the bridge reads no vehicle topic. Counted by node name, not
        # against a total taken while the probe may still be discovering the controllers' readers
        # (once the probe has discovered the bridge's endpoints: its /rosout writer)
        assert wait_for(lambda: any(i.node_name == 'foxglove_bridge' for i in
                                    probe.node.get_publishers_info_by_topic('/rosout')), 20)
        assert bridge_readers(probe, '/odom') == 0
        subs = a.subscribe('/odom', '/foxglove/transforms', '/foxglove/scene', '/setpoint/depth')
        assert wait_for(lambda: bridge_readers(probe, '/odom') == 1, 20)
        a.pump(1.0)
        latched = a.data.get(subs['/setpoint/depth'], [])
        a.data.clear()
        a.pump(4.0)
        got = {t: a.data.get(i, []) for t, i in subs.items()}
        stamps = odom_stamps(got['/odom'])
        assert stamps == sorted(stamps) and (stamps[-1] - stamps[0]) * 1e-9 > 2.0
        published = {convert_stamp(m) for _, m in probe.received('/odom')
                     if stamps[0] <= convert_stamp(m) <= stamps[-1]}
        # the odometry the plant published in the window reached the client (by their stamps;
        # on a loaded machine the plant publishes fewer than 100 per second, whatever the bridge)
        assert len(published & set(stamps)) >= 0.8 * len(published), \
            (len(published & set(stamps)), len(published))
        n_tf = len(got['/foxglove/transforms'])
        assert 0.3 * len(stamps) <= n_tf <= len(stamps) + 5   # odometry-driven, up to --tf-rate
        assert rate_hz(got['/foxglove/transforms']) <= 60.0
        assert 3.0 <= rate_hz(got['/foxglove/scene']) <= 12.0   # the 10 Hz scene timer
        assert all(b'base_link_frd' in p and b'world_enu' in p
                   for _, p in got['/foxglove/transforms'])
        assert any(b'/depth_setpoint' in p for _, p in got['/foxglove/scene'])
        assert len(latched) == 1 and not got['/setpoint/depth']  # the latched setpoint, once
        from std_msgs.msg import Float64
        from rclpy.serialization import deserialize_message
        assert deserialize_message(latched[0][1], Float64).data == 5.0

        # a client that sends garbage and unknown channel ids
        bad = Client(port)
        clients.append(bad)
        bad.pump(0.5)
        try:
            bad.send('this is not json')
            bad.send(b'\x07\xff\x00garbage')
            bad.send({'op': 'subscribe', 'subscriptions': [{'id': 1, 'channelId': 987654}]})
            bad.send({'op': 'unsubscribe', 'subscriptionIds': [424242]})
            bad.send({'op': 'no-such-op'})
            bad.send({'op': 'subscribe'})
            bad.pump(1.0)
        except ConnectionClosed:
            pass   # the server may drop a client that speaks garbage; it must not fall over
        n_before = len(a.data[subs['/odom']])
        a.pump(2.0)
        last = odom_stamps(a.data[subs['/odom']][-5:])
        assert len(a.data[subs['/odom']]) > n_before + 100   # A is still served
        assert last[-1] > stamps[-1]                          # and the plant still publishes
        c = Client(port)
        clients.append(c)
        c.wait_channels(['/odom', '/foxglove/scene'])
        csub = c.subscribe('/odom')['/odom']
        c.pump(2.0)
        assert len(c.data.get(csub, [])) > 50

        # the older subprotocol name: foxglove-sdk 0.30 answers HTTP 400 (only foxglove.sdk.v1)
        with pytest.raises(InvalidHandshake):
            clients.append(Client(port, 'foxglove.websocket.v1'))

        for cl in clients:
            cl.close()
        clients.clear()
        # no client left: the bridge unsubscribes from the vehicle again
        assert wait_for(lambda: bridge_readers(probe, '/odom') == 0, 20), \
            bridge_readers(probe, '/odom')
        assert 'died' not in procs.log('bringup')
    finally:
        for cl in clients:
            try:
                cl.close()
            except Exception:  # noqa: B902 - closing anyway
                pass
        probe.close()
    assert procs.stop('bringup', sigint_timeout=40.0) == 0   # the processes one by one


def test_bag_play_serves_the_replay_to_foxglove_one_frame_per_vehicle(procs, tmp_path):
    from auv_bringup_scripts.bag.writer import BagWriter
    from auv_msgs_py import convert
    bag = str(tmp_path / 'run.mcap')
    t0 = 1_700_000_000_000_000_000
    with BagWriter(bag) as w:
        for ns in ('/auv1', '/auv2'):
            w.add_topic(f'{ns}/odom', 'nav_msgs/msg/Odometry')
        for i in range(200):   # 2 s of two vehicles at 5 m depth, 20 m apart, north at 1 m/s
            t = t0 + i * 10_000_000
            for k, ns in enumerate(('/auv1', '/auv2')):
                w.write_message(f'{ns}/odom', convert.build_odometry(
                    (0.01 * i, 20.0 * k, 5.0), (1.0, 0.0, 0.0, 0.0), (1.0, 0, 0, 0, 0, 0), t), t)
    procs.start('play', [AUV, 'bag', 'play', bag, '--loop', '--foxglove', '0'])
    m = wait_for(lambda: re.search(r'serving ws://localhost:(\d+)', procs.log('play')), 60)
    assert m, procs.log('play')
    client = Client(int(m.group(1)))
    try:
        client.wait_channels(['/auv1/odom', '/auv2/odom', '/foxglove/scene',
                              '/foxglove/transforms'])
        subs = client.subscribe('/auv1/odom', '/foxglove/transforms', '/foxglove/scene')
        client.pump(3.0)
        stamps = odom_stamps(client.data.get(subs['/auv1/odom'], []))
        assert len(stamps) > 100 and all(t0 <= t < t0 + 2 * 10 ** 9 for t in stamps)
        tfs = [p for _, p in client.data.get(subs['/foxglove/transforms'], [])]
        assert len(tfs) > 20
        for ns in ('auv1', 'auv2'):   # each vehicle its own child frame, in transforms and scene
            assert any(f'{ns}/base_link_frd'.encode() in p for p in tfs)
            assert any(f'{ns}/vehicle'.encode() in p and f'{ns}/base_link_frd'.encode() in p
                       for _, p in client.data.get(subs['/foxglove/scene'], []))
    finally:
        client.close()
    assert procs.stop('play', sigint_timeout=20.0) == 0
