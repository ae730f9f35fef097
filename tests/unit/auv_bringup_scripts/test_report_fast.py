"""The report's bulk reading (numpy over whole chunks) against the straightforward one (every
message through BagReader.messages and the per-message CDR readers): the same RunData to the
last bit, the same metrics and the same CSV, on a simulated recording, a many-chunk file with
messages out of log-time order, and a truncated file (read by the fallback scan)."""
import dataclasses
import shutil
import struct

import numpy as np
import pytest

from auv_bringup_scripts import report, sim
from auv_bringup_scripts.bag.reader import BagReader
from auv_bringup_scripts.bag.writer import BagWriter
from auv_msgs_py import topics

from .test_report import synth_run


def _assert_same(a, b, name='run'):
    if isinstance(a, dict):
        assert set(a) == set(b), name
        for k in a:
            _assert_same(a[k], b[k], f'{name}.{k}')
    elif isinstance(a, report.Series):
        _assert_same(a.t, b.t, f'{name}.t')
        _assert_same(a.v, b.v, f'{name}.v')
    elif isinstance(a, np.ndarray):
        assert (a.dtype, a.shape) == (b.dtype, b.shape), name
        assert np.array_equal(a, b, equal_nan=True), name
    else:
        assert a == b, (name, a, b)


def _check_paths_agree(path, tmp_path):
    fast, ref = report.load_run(path), report.load_run(path, reference=True)
    for f in dataclasses.fields(fast):
        _assert_same(getattr(fast, f.name), getattr(ref, f.name), f.name)
    mf, mr = report.compute_metrics(fast), report.compute_metrics(ref)
    assert repr(mf) == repr(mr)  # nan-safe, every key and digit
    report.write_csv(fast, tmp_path / 'fast.csv')
    report.write_csv(ref, tmp_path / 'ref.csv')
    assert (tmp_path / 'fast.csv').read_bytes() == (tmp_path / 'ref.csv').read_bytes()
    return fast


@pytest.fixture(scope='module')
def sim_bag(tmp_path_factory):
    """30 s of ``auv sim`` with depth, speed and heading steps: odometry, ground truth, three
    controllers' commands on one topic, actuator states, debug arrays, setpoints."""
    scn = sim.scenario_from_dict({'duration': 30.0, 'initial': {'depth': 1.0, 'speed': 1.0},
                                  'setpoints': [{'t': 0.0, 'speed': 1.5, 'depth': 3.0},
                                                {'t': 12.0, 'depth': 5.0, 'heading_deg': 30.0},
                                                {'t': 20.0, 'speed': 1.2}]})
    path = str(tmp_path_factory.mktemp('sim') / 'sim.mcap')
    sim.run(scn, record=path, backend='python')
    return path


def test_bulk_read_equals_per_message_read_on_a_simulated_bag(sim_bag, tmp_path):
    run = _check_paths_agree(sim_bag, tmp_path)
    assert len(run.gt['t']) > 2000 and len(run.commands['rudder']) > 2000
    assert run.disturbance is not None and len(run.setpoints['depth']) == 2


def test_bulk_read_equals_per_message_read_across_chunks_out_of_order(tmp_path):
    src = synth_run(str(tmp_path / 'src.mcap'), ns='/auv1', T=20.0)
    path = str(tmp_path / 'chunky.mcap')
    msgs = list(BagReader(src).messages())
    with BagWriter(path, chunk_size=4096) as w:  # dozens of chunks
        for name, ts in BagReader(src).summary().topics.items():
            w.add_topic(name, ts.type)
        late = [m for m in msgs if 'setpoint' in m.topic]
        for m in msgs:
            if m not in late:
                w.write(m.topic, m.data, m.log_time)
        extra = topics.vehicle_topics('/auv1')[topics.SETPOINT_DEPTH]
        big_endian = b'\x00\x00\x00\x00' + struct.pack('>d', 4.0)  # CDR_BE std_msgs/Float64
        w.write(extra, big_endian, msgs[len(msgs) // 2].log_time)
        for m in late:  # written last, logged first: only the log-time sort puts them first
            w.write(m.topic, m.data, m.log_time)
    assert BagReader(path).summary().chunk_count > 20
    run = _check_paths_agree(path, tmp_path)
    assert list(run.setpoints['depth'].v) == [10.0, 4.0]


def test_bulk_read_equals_per_message_read_on_a_truncated_bag(sim_bag, tmp_path):
    cut = str(tmp_path / 'cut.mcap')
    shutil.copy(sim_bag, cut)
    with open(cut, 'r+b') as f:
        f.truncate(int(f.seek(0, 2) * 0.7))
    assert BagReader(cut).summary().truncated
    _check_paths_agree(cut, tmp_path)


def test_a_message_index_that_disagrees_with_its_chunk_is_not_trusted(sim_bag, tmp_path):
    """The first message index entry of a chunk points at the wrong byte: that chunk is read
    record by record instead, and the run is still the reference one."""
    from mcap.reader import make_reader
    path = str(tmp_path / 'bad_index.mcap')
    shutil.copy(sim_bag, path)
    with open(path, 'rb') as f:
        ci = make_reader(f).get_summary().chunk_indexes[1]
    off = min(ci.message_index_offsets.values())
    with open(path, 'r+b') as f:
        f.seek(off + 1 + 8 + 2 + 4 + 8)  # opcode, length, channel, records length, log time
        (rec,) = struct.unpack('<Q', f.read(8))
        f.seek(-8, 1)
        f.write(struct.pack('<Q', rec + 3))
    summ = BagReader(path).summary()
    assert not summ.damaged
    assert summ.message_count == BagReader(sim_bag).summary().message_count
    _check_paths_agree(path, tmp_path)


def test_a_cut_message_is_named_alike_by_both_paths(tmp_path):
    src = synth_run(str(tmp_path / 'src.mcap'), T=2.0)
    path = str(tmp_path / 'cut_msg.mcap')
    gt = '/' + topics.ODOM_GROUND_TRUTH
    with BagWriter(path) as w:
        for name, ts in BagReader(src).summary().topics.items():
            w.add_topic(name, ts.type)
        seen = 0
        for m in BagReader(src).messages():
            seen += m.topic == gt
            w.write(m.topic, m.data[:60] if m.topic == gt and seen == 20 else m.data, m.log_time)
    with pytest.raises(report.ReportError) as fast:
        report.load_run(path)
    with pytest.raises(report.ReportError) as ref:
        report.load_run(path, reference=True)
    assert str(fast.value) == str(ref.value)
    assert 'odom/ground_truth: message at log time' in str(fast.value)
    assert 'nav_msgs/Odometry cut short' in str(fast.value)
