"""Bags: rosbag2 conventions, independent readers (rosbags, mcap with CRCs), truncation, errors."""
import os
from pathlib import Path

import pytest
import yaml
from mcap.reader import make_reader
from mcap.stream_reader import StreamReader

from auv_bringup_scripts.bag.definitions import _interface_file, message_definition, type_hash
from auv_bringup_scripts.bag.errors import BagError, BagWriteError
from auv_bringup_scripts.bag.reader import BagReader, iter_messages, MAGIC
from auv_bringup_scripts.bag.repair import salvage
from auv_bringup_scripts.bag.writer import BagWriter

T0 = 1_700_000_000_000_000_000


def _odom(i):
    from nav_msgs.msg import Odometry
    m = Odometry()
    m.header.frame_id = 'world_ned'
    m.header.stamp.sec = i
    m.pose.pose.position.z = 0.1 * i
    m.pose.pose.orientation.w = 1.0
    return m


def write_sample(path, n=500, dt_ns=10_000_000, **kw):
    from std_msgs.msg import Float64
    from diagnostic_msgs.msg import DiagnosticArray
    with BagWriter(path, **kw) as w:
        w.add_topic('/odom', 'nav_msgs/msg/Odometry')
        w.add_topic('/setpoint/depth', 'std_msgs/msg/Float64')
        w.add_topic('/diagnostics', 'diagnostic_msgs/msg/DiagnosticArray')
        w.write_message('/setpoint/depth', Float64(data=10.0), T0)
        for i in range(n):
            w.write_message('/odom', _odom(i), T0 + 1 + i * dt_ns)
        w.write_message('/diagnostics', DiagnosticArray(), T0 + 2)
    return w


def test_schema_text_follows_rosbag2_layout():
    enc, data = message_definition('nav_msgs/msg/Odometry')
    assert enc == 'ros2msg'
    text = data.decode()
    root = open(_interface_file('nav_msgs', 'msg', 'Odometry', 'msg')).read()
    assert text.startswith(root)
    headers = [ln[5:] for ln in text.splitlines() if ln.startswith('MSG: ')]
    assert headers == ['geometry_msgs/PoseWithCovariance', 'geometry_msgs/Pose',
                       'geometry_msgs/Point', 'geometry_msgs/Quaternion',
                       'geometry_msgs/TwistWithCovariance', 'geometry_msgs/Twist',
                       'geometry_msgs/Vector3', 'std_msgs/Header', 'builtin_interfaces/Time']
    assert ('\n\n' + '=' * 80 + '\nMSG: geometry_msgs/PoseWithCovariance\n') in text
    assert message_definition('no_such_pkg/msg/Nope') == ('', b'')
    assert type_hash('nav_msgs/msg/Odometry').startswith('RIHS01_')


def test_rosbags_reads_everything_and_hashes_match(tmp_path):
    from rosbags.highlevel import AnyReader
    p = tmp_path / 'run.mcap'
    write_sample(str(p))
    counts = {}
    with AnyReader([p]) as r:
        for conn, t, raw in r.messages(connections=r.connections):
            msg = r.deserialize(raw, conn.msgtype)
            counts[conn.topic] = counts.get(conn.topic, 0) + 1
            if conn.topic == '/odom':
                assert msg.header.frame_id == 'world_ned'
        for name in ('nav_msgs/msg/Odometry', 'std_msgs/msg/Float64',
                     'diagnostic_msgs/msg/DiagnosticArray'):
            assert r.typestore.hash_rihs01(name) == type_hash(name)
        qos = {c.topic: c.ext.offered_qos_profiles for c in r.connections}
    assert counts == {'/odom': 500, '/setpoint/depth': 1, '/diagnostics': 1}
    sp = qos['/setpoint/depth'][0]
    assert sp.durability.name == 'TRANSIENT_LOCAL' and sp.depth == 1


def test_mcap_reader_validates_crcs_and_metadata(tmp_path):
    p = str(tmp_path / 'run.mcap')
    write_sample(p)
    n = sum(1 for r in StreamReader(open(p, 'rb'), validate_crcs=True).records
            if type(r).__name__ == 'Message')
    assert n == 502
    with open(p, 'rb') as f:
        reader = make_reader(f, validate_crcs=True)
        assert reader.get_header().profile == 'ros2'
        msgs = list(reader.iter_messages())
        summ = reader.get_summary()
        meta = list(reader.iter_metadata())
    assert len(msgs) == 502
    assert [m.log_time for _, _, m in msgs] == sorted(m.log_time for _, _, m in msgs)
    odom_seq = [m.sequence for _, c, m in msgs if c.topic == '/odom']
    assert odom_seq == list(range(1, 501))
    assert {c.message_encoding for c in summ.channels.values()} == {'cdr'}
    assert {s.encoding for s in summ.schemas.values()} == {'ros2msg'}
    assert all(c.metadata['topic_type_hash'].startswith('RIHS01_')
               for c in summ.channels.values())
    assert {ci.compression for ci in summ.chunk_indexes} == {'zstd'}
    import yaml
    (md,) = [m for m in meta if m.name == 'rosbag2']
    bm = yaml.safe_load(md.metadata['serialized_metadata'])
    assert bm['version'] == 9 and bm['message_count'] == 502
    assert BagReader(p).validate_crcs() == 502


def test_bag_reader_summary_and_order(tmp_path):
    p = str(tmp_path / 'run.mcap')
    write_sample(p)
    s = BagReader(p).summary()
    assert not s.truncated and s.message_count == 502
    assert s.topics['/odom'].count == 500
    assert s.topics['/odom'].rate_hz == pytest.approx(100.0, rel=1e-6)
    assert s.start_ns == T0 and s.compression == ['zstd']
    times = [m.log_time for m in iter_messages(p)]
    assert times == sorted(times) and len(times) == 502
    assert [m.topic for m in iter_messages(p, topics=['/diagnostics'])] == ['/diagnostics']


class FakeClock:
    def __init__(self):
        self.t = 0.0

    def __call__(self):
        return self.t


def test_a_writer_killed_before_its_first_chunk_leaves_a_truncated_file(tmp_path):
    """The magic and header reach the OS when the file is opened: a recorder killed right after
    it says "recording to" leaves a truncated, repairable file, not one without magic bytes."""
    p = str(tmp_path / 'early.mcap')
    w = BagWriter(p, chunk_flush_s=1.0, clock=FakeClock())
    w.add_topic('/odom', 'nav_msgs/msg/Odometry')
    r = BagReader(p)                     # read beside the live writer, as after kill -9
    assert not r.complete
    s = r.summary()
    assert s.truncated and s.message_count == 0
    w.close()


def test_periodic_flush_bounds_loss_of_an_unfinished_file(tmp_path):
    """Chunks are closed every chunk_flush_s; a writer that never finishes (killed) leaves every
    flushed chunk readable by the fallback scan; only the last < 1 s is lost."""
    p = str(tmp_path / 'killed.mcap')
    clock = FakeClock()
    w = BagWriter(p, chunk_flush_s=1.0, clock=clock)
    w.add_topic('/odom', 'nav_msgs/msg/Odometry')
    for i in range(350):                 # 3.5 s of 100 Hz
        clock.t = i * 0.01
        w.write_message('/odom', _odom(i), T0 + i * 10_000_000)
    os.close(os.dup(w._file.fileno()))   # nothing else: simulate kill -9 (no close)
    r = BagReader(p)
    assert not r.complete
    s = r.summary()
    assert s.truncated and 'footer' in s.problem
    assert 300 <= s.message_count < 350          # lost only the unflushed tail (< 1 s)
    assert [m.log_time for m in r.messages()][-1] >= T0 + 299 * 10_000_000
    with pytest.raises(Exception):
        from rosbags.highlevel import AnyReader
        with AnyReader([Path(p)]):
            pass
    fixed = str(tmp_path / 'fixed.mcap')
    assert salvage(p, fixed)[0] == s.message_count
    # the rosbag2 metadata names the repaired file, not the temporary one it was written as
    with open(fixed, 'rb') as f:
        (meta,) = [m for m in make_reader(f).iter_metadata() if m.name == 'rosbag2']
    info = yaml.safe_load(meta.metadata['serialized_metadata'])
    assert info['relative_file_paths'] == ['fixed.mcap']
    assert [x['path'] for x in info['files']] == ['fixed.mcap']
    from rosbags.highlevel import AnyReader
    with AnyReader([Path(fixed)]) as rr:
        assert rr.message_count == s.message_count
        for c, _, raw in rr.messages(connections=rr.connections):
            rr.deserialize(raw, c.msgtype)
    w.abort()


def test_truncated_copy_is_scanned(tmp_path):
    p = str(tmp_path / 'run.mcap')
    write_sample(p, n=3000, chunk_size=16 * 1024)
    data = open(p, 'rb').read()
    cut = str(tmp_path / 'cut.mcap')
    open(cut, 'wb').write(data[:len(data) // 2])
    s = BagReader(cut).summary()
    assert s.truncated and 0 < s.message_count < 3002
    assert len(list(iter_messages(cut))) == s.message_count


def test_refuses_to_overwrite_and_reports_unwritable(tmp_path):
    p = str(tmp_path / 'run.mcap')
    write_sample(p, n=1)
    with pytest.raises(BagWriteError, match='exists.*--overwrite'):
        BagWriter(p)
    BagWriter(p, overwrite=True).close()
    with pytest.raises(BagWriteError, match='does not exist'):
        BagWriter(str(tmp_path / 'missing' / 'x.mcap'))
    ro = tmp_path / 'ro'
    ro.mkdir()
    ro.chmod(0o555)
    try:
        # as root, directory permissions are not enforced; sysfs refuses file creation to root too
        target = ro if not os.access(str(ro), os.W_OK) else Path('/sys')
        with pytest.raises(BagWriteError, match='not writable'):
            BagWriter(str(target / 'x.mcap'))
    finally:
        ro.chmod(0o755)
    with pytest.raises(BagWriteError, match='.mcap'):
        BagWriter(str(tmp_path / 'x.bag'))


@pytest.mark.skipif(not os.path.exists('/dev/full'), reason='needs /dev/full')
def test_disk_full_is_an_error_not_a_silent_loss(tmp_path):
    link = tmp_path / 'full.mcap'
    link.symlink_to('/dev/full')
    # the header goes to the OS when the file is opened: a full disk is found there, at once
    with pytest.raises(BagWriteError, match='no space left'):
        BagWriter(str(link), overwrite=True)


def test_split_by_duration_and_size(tmp_path):
    from rosbags.highlevel import AnyReader
    p = str(tmp_path / 'run.mcap')
    w = write_sample(p, n=500, max_duration_s=1.0)
    assert [os.path.basename(x) for x in w.paths] == [f'run_{i}.mcap' for i in range(5)]
    assert not os.path.exists(p)
    total = 0
    for f in w.paths:
        with AnyReader([Path(f)]) as r:
            total += r.message_count
            assert '/setpoint/depth' in r.topics
    assert total == 502
    w2 = write_sample(str(tmp_path / 'big.mcap'), n=3000, max_size=40_000, chunk_size=8192)
    assert len(w2.paths) >= 2
    assert sum(BagReader(f).summary().message_count for f in w2.paths) == 3002


def test_foreign_schema_and_bad_inputs(tmp_path):
    p = str(tmp_path / 'foreign.mcap')
    with BagWriter(p) as w:
        w.add_topic('/x', 'foreign_msgs/msg/Thing', qos_yaml='')
        w.write('/x', b'\x00\x01\x00\x00abcd', T0)
    s = BagReader(p).summary()
    assert s.topics['/x'].type == 'foreign_msgs/msg/Thing'
    assert s.topics['/x'].schema_encoding == ''
    with pytest.raises(BagError, match='no such file'):
        BagReader(str(tmp_path / 'nope.mcap'))
    junk = tmp_path / 'junk.mcap'
    junk.write_bytes(b'not an mcap file at all')
    with pytest.raises(BagError, match='not an MCAP'):
        BagReader(str(junk))
    with pytest.raises(BagError, match='directory'):
        BagReader(str(tmp_path))
    with BagWriter(str(tmp_path / 'w.mcap')) as w:
        w.add_topic('/a', 'std_msgs/msg/Float64')
        with pytest.raises(ValueError):
            w.write('/a', b'\x00\x01\x00\x00' + bytes(8), 0)
        with pytest.raises(BagError, match='not added'):
            w.write('/b', b'', T0)


def _chunked_sample(path):
    """500 odom messages in several chunks (closed by size, so the layout is fixed)."""
    write_sample(path, chunk_size=8_000, chunk_flush_s=1e9)
    with open(path, 'rb') as f:
        chunks = sorted(make_reader(f).get_summary().chunk_indexes,
                        key=lambda c: c.chunk_start_offset)
    assert len(chunks) >= 4
    return chunks


def _flip(path, offset, n=4):
    data = bytearray(Path(path).read_bytes())
    data[offset:offset + n] = bytes(b ^ 0xFF for b in data[offset:offset + n])
    Path(path).write_bytes(bytes(data))


def test_corrupt_chunk_is_skipped_named_and_counted(tmp_path):
    p = str(tmp_path / 'flip.mcap')
    chunks = _chunked_sample(p)
    good = [(m.topic, m.log_time) for m in BagReader(p).messages()]
    bad = chunks[2]
    lost = [x for x in good if bad.message_start_time <= x[1] <= bad.message_end_time]
    _flip(p, bad.chunk_start_offset + 53)  # the zstd frame magic
    r = BagReader(p)
    s = r.summary()
    assert not s.truncated and len(s.damaged) == 1
    d = s.damaged[0]
    assert d.offset == bad.chunk_start_offset and d.reason.startswith('zstd: ')
    assert d.messages == len(lost) == s.lost_messages > 0
    assert s.message_count == len(good) - len(lost) == s.topics['/odom'].count + 2
    assert f'chunk at offset {bad.chunk_start_offset} is corrupt (zstd: ' in r.damage_report()[0]
    # every other chunk is read, in log-time order, indexed path and scan path alike
    rest = [x for x in good if x not in lost]
    assert [(m.topic, m.log_time) for m in r.messages()] == rest
    cut = str(tmp_path / 'flip_cut.mcap')
    Path(cut).write_bytes(Path(p).read_bytes()[:-200])  # no footer: scanned
    sc = BagReader(cut).summary()
    assert sc.truncated and [x.offset for x in sc.damaged] == [bad.chunk_start_offset]
    assert sc.damaged[0].messages == len(lost)  # counted once although scanned twice
    assert [(m.topic, m.log_time) for m in BagReader(cut).messages()] == rest
    with pytest.raises(BagError, match='is corrupt'):
        r.validate_crcs()


def test_salvage_of_a_damaged_file_and_of_an_unreadable_one(tmp_path):
    p = str(tmp_path / 'flip.mcap')
    chunks = _chunked_sample(p)
    _flip(p, chunks[1].chunk_start_offset + chunks[1].chunk_length // 2, 8)  # CRC or zstd
    fixed = str(tmp_path / 'fixed.mcap')
    n, s = salvage(p, fixed)
    assert n == s.message_count > 0 and s.damaged
    assert BagReader(fixed).summary().message_count == n and not BagReader(fixed).summary().damaged
    # nothing readable: an error, and the existing output is not touched (not even truncated)
    before = Path(fixed).read_bytes()
    junk = tmp_path / 'junk.mcap'
    junk.write_bytes(MAGIC + b'\x05' + b'\xff' * 40)
    with pytest.raises(BagError, match='no readable message to copy'):
        salvage(str(junk), fixed, overwrite=True)
    assert Path(fixed).read_bytes() == before
    assert sorted(os.listdir(tmp_path)) == ['fixed.mcap', 'flip.mcap', 'junk.mcap']
