"""Recorder and player as real processes over DDS (isolated domain, localhost discovery).

Traffic comes from ``auv_bringup_scripts.nodes.traffic`` (real nav_msgs/Odometry and a transient-local
std_msgs/Float64 setpoint); every file is checked with the independent readers (rosbags AnyReader
deserialising every message, the mcap stream reader validating CRCs).
"""
import json
import os
import signal
import subprocess
import sys
import time

import pytest

from auv_bringup_scripts.bag.reader import BagReader, iter_messages
from auv_bringup_scripts.bag.repair import salvage
from auv_bringup_scripts.bag.writer import BagWriter
from tests.support.probe import wait_for
from tests.support.bagcheck import check_with_rosbags

pytestmark = pytest.mark.ros
REC = ('-m', 'auv_bringup_scripts.nodes.recorder')
PLAY = ('-m', 'auv_bringup_scripts.nodes.player')
TRAFFIC = ('-m', 'auv_bringup_scripts.nodes.traffic')


def wait_exit(proc, timeout):
    try:
        return proc.wait(timeout=timeout)
    except subprocess.TimeoutExpired:
        pytest.fail(f'process {proc.args} did not finish within {timeout} s')


def published(procs, name='traffic'):
    lines = [ln for ln in procs.log(name).splitlines() if ln.startswith('{')]
    assert lines, procs.log(name)
    return json.loads(lines[-1])['published']


def check_independent_readers(path, expected_counts=None):
    # bytes taken off the wire: rosbags reads each one and its size is the CDR size
    counts = check_with_rosbags(path, exact=False)
    assert BagReader(path).validate_crcs() == sum(counts.values())
    if expected_counts is not None:
        assert {k: counts.get(k, 0) for k in expected_counts} == expected_counts
    return counts


def recorded(path, prefix):
    """Messages on topics under ``prefix`` in the file a recorder is still writing (its closed
    chunks: one at least every second), 0 while it is not readable yet."""
    from auv_bringup_scripts.bag.errors import BagError
    try:
        topics = BagReader(path).summary().topics
    except (BagError, OSError, ValueError):
        return 0
    return sum(t.count for name, t in topics.items() if name.startswith(prefix))


def by_topic(path, prefix):
    out = {}
    for m in iter_messages(path):
        if m.topic.startswith(prefix):
            out.setdefault(m.topic, []).append(m)
    return out


def test_record_play_record_round_trip(procs, tmp_path):
    first, second = str(tmp_path / 'first.mcap'), str(tmp_path / 'second.mcap')
    procs.python('rec1', *REC, '-o', first, '-a')
    tr = procs.python('traffic', *TRAFFIC, '--prefix', '/rt', '--rate', '400', '--odom-topics', '2',
                      '--duration', '2.5', '--wait-subs', '1')
    assert wait_exit(tr, 60) == 0
    pub = published(procs)
    assert wait_for(lambda: recorded(first, '/rt') >= sum(pub.values()), 30), \
        (recorded(first, '/rt'), pub)
    assert procs.stop('rec1') == 0
    log = procs.log('rec1')
    assert 'received' in log and 'written' in log
    pub = published(procs)
    assert pub['/rt/setpoint/depth'] == 1   # transient local, recorded too
    check_independent_readers(first, pub)
    # On rclpy's EventsExecutor (the default) as rosbag2: publish_time is the DDS source time,
    # log_time the rmw receive time, so each sample's receipt follows its sending.
    assert 'recorder: executor EventsExecutor' in log, log
    early = [m for m in iter_messages(first) if m.topic.startswith('/rt')
             and not m.publish_time < m.log_time]
    assert not early, [(m.topic, m.publish_time, m.log_time) for m in early[:3]]

    procs.python('rec2', *REC, '-o', second, '-a')
    pl = procs.python('play', *PLAY, first, '--delay', '2.5')
    assert wait_exit(pl, 60) == 0, procs.log('play')
    # stop once the recorder has everything on disk, not after an assumed catch-up time
    assert wait_for(lambda: recorded(second, '/rt') >= sum(pub.values()), 30), \
        (recorded(second, '/rt'), pub)
    assert procs.stop('rec2') == 0
    check_independent_readers(second, pub)

    a, b = by_topic(first, '/rt'), by_topic(second, '/rt')
    assert set(a) == set(b)
    gaps = []
    for topic in a:
        assert [m.data for m in a[topic]] == [m.data for m in b[topic]], topic
        ta = [m.log_time for m in a[topic]]
        tb = [m.log_time for m in b[topic]]
        gaps += [abs((tb[i + 1] - tb[i]) - (ta[i + 1] - ta[i])) / 1e6 for i in range(len(ta) - 1)]
    gaps.sort()
    median, p99 = gaps[len(gaps) // 2], gaps[int(0.99 * len(gaps))]
    print(f'inter-message timing error: median {median:.3f} ms, p99 {p99:.3f} ms, '
          f'max {gaps[-1]:.3f} ms')
    # The 2 ms applies to the typical gap; the tail depends on the machine's load (other
    # test workers: 23 ms seen on a busy 2-core box), so it only guards against gross errors here
    # (a wrong rate or offset) and is measured properly by benchmarks/recorder.py.
    assert median <= 2.0
    assert p99 <= 100.0


def test_kill_9_loses_at_most_about_one_second(procs, tmp_path):
    path = str(tmp_path / 'killed.mcap')
    rec = procs.python('rec', *REC, '-o', path, '-a')
    tr = procs.python('traffic', *TRAFFIC, '--prefix', '/k', '--rate', '500', '--duration', '8',
                      '--wait-subs', '1')
    assert wait_for(lambda: 'subscribed to /k/odom0' in procs.log('rec'), 30), procs.log('rec')
    # kill once a few chunks are on disk (read back), not after an assumed time
    assert wait_for(lambda: recorded(path, '/k/odom0') > 1000, 30), recorded(path, '/k/odom0')
    os.killpg(rec.pid, signal.SIGKILL)
    t_kill = time.time_ns()
    rec.wait(timeout=5)
    # `auv bag info` on the killed file: reported as truncated, readable part summarised
    res = subprocess.run([sys.executable, '-m', 'auv_bringup_scripts.cli', 'bag', 'info', path],
                         capture_output=True, text=True, env=procs.env(), timeout=60)
    assert res.returncode == 1 and 'TRUNCATED' in res.stdout and 'Traceback' not in res.stderr
    summ = BagReader(path).summary()
    assert summ.truncated and summ.topics['/k/odom0'].count > 500
    msgs = [m for m in iter_messages(path) if m.topic == '/k/odom0']
    lost_s = (t_kill - msgs[-1].log_time) / 1e9
    print(f'kill -9: {len(msgs)} messages readable, last one {lost_s:.3f} s before the kill')
    assert lost_s <= 1.3
    counters = [int(m.data[m.data.find(b'seq') + 3:][:10]) for m in msgs]
    assert counters == list(range(counters[0], counters[0] + len(counters)))  # no holes
    # recovery path for rosbags (needs a footer): salvage into a finished file
    fixed = str(tmp_path / 'fixed.mcap')
    n, _ = salvage(path, fixed)
    assert n == summ.message_count
    check_independent_readers(fixed)
    assert wait_exit(tr, 30) == 0


def test_sigterm_finishes_split_files(procs, tmp_path):
    base = str(tmp_path / 'split.mcap')
    rec = procs.python('rec', *REC, '-o', base, '/s/odom0', '/s/setpoint/depth',
                       '--max-duration', '1')
    tr = procs.python('traffic', *TRAFFIC, '--prefix', '/s', '--rate', '200', '--duration', '2.6',
                      '--wait-subs', '1')
    assert wait_exit(tr, 60) == 0
    pub = published(procs)
    assert wait_for(lambda: sum(recorded(str(f), '/s') for f in tmp_path.glob('split_*.mcap'))
                    >= sum(pub.values()), 30), pub
    os.killpg(rec.pid, signal.SIGTERM)
    assert wait_exit(rec, 20) == 0
    log = procs.log('rec')
    assert '/s/odom0' in log and 'received' in log and 'NOT WRITTEN' not in log
    files = sorted(tmp_path.glob('split_*.mcap'))
    assert len(files) >= 3, log
    total = {}
    for f in files:
        assert BagReader(str(f)).complete
        for k, v in check_independent_readers(str(f)).items():
            total[k] = total.get(k, 0) + v
    assert total == published(procs)


@pytest.mark.skipif(not os.path.exists('/dev/full'), reason='needs /dev/full')
def test_disk_full_stops_with_an_error(procs, tmp_path):
    link = tmp_path / 'full.mcap'
    link.symlink_to('/dev/full')
    rec = procs.python('rec', *REC, '-o', str(link), '--overwrite', '-a')
    procs.python('traffic', *TRAFFIC, '--prefix', '/f', '--rate', '200', '--duration', '20',
                 '--wait-subs', '1')
    assert wait_exit(rec, 30) == 1
    log = procs.log('rec')
    assert 'no space left on device' in log and 'Traceback' not in log


def _synthetic_bag(path, n=100, dt_ns=10_000_000):
    from std_msgs.msg import Float64
    t0 = time.time_ns() - 10 ** 9
    with BagWriter(path) as w:
        w.add_topic('/p/a', 'std_msgs/msg/Float64')
        w.add_topic('/p/b', 'std_msgs/msg/Float64')
        for i in range(n):
            w.write_message('/p/a', Float64(data=float(i)), t0 + i * dt_ns)
            w.write_message('/p/b', Float64(data=-float(i)), t0 + i * dt_ns + 1)
    return t0


def test_play_options_remap_topics_offset_rate_clock(procs, tmp_path):
    bag, out = str(tmp_path / 'in.mcap'), str(tmp_path / 'out.mcap')
    t0 = _synthetic_bag(bag)
    procs.python('rec', *REC, '-o', out, '-a')
    pl = procs.python('play', *PLAY, bag, '--topics', '/p/a', '--remap', '/p/a:=/q/a',
                      '--start-offset', '0.5', '--rate', '2', '--clock', '50', '--delay', '2.5')
    assert wait_exit(pl, 60) == 0, procs.log('play')
    assert wait_for(lambda: recorded(out, '/q/a') >= 50, 30), recorded(out, '/q/a')
    assert procs.stop('rec') == 0
    got = by_topic(out, '/')
    assert '/p/b' not in got and '/p/a' not in got
    from rclpy.serialization import deserialize_message
    from rosgraph_msgs.msg import Clock
    from std_msgs.msg import Float64
    vals = [deserialize_message(m.data, Float64).data for m in got['/q/a']]
    assert vals == [float(i) for i in range(50, 100)]
    span = (got['/q/a'][-1].log_time - got['/q/a'][0].log_time) / 1e9
    assert span == pytest.approx(0.49 / 2, abs=0.02)
    clocks = [deserialize_message(m.data, Clock).clock for m in got['/clock']]
    stamps = [c.sec * 10 ** 9 + c.nanosec for c in clocks]
    assert stamps == sorted(stamps)
    assert t0 + 0.5e9 - 1e6 <= stamps[0] and stamps[-1] <= t0 + 1.1e9
    check_independent_readers(out)


def test_play_loop_and_ctrl_c(procs, tmp_path):
    bag, out = str(tmp_path / 'in.mcap'), str(tmp_path / 'out.mcap')
    _synthetic_bag(bag, n=30)
    procs.python('rec', *REC, '-o', out, '/p/a')
    pl = procs.python('play', *PLAY, bag, '--loop', '--topics', '/p/a', '--delay', '2.5')
    # more than one pass of the 30-message bag recorded, read back (not an assumed 7 s)
    assert wait_for(lambda: recorded(out, '/p/a') > 45, 60), recorded(out, '/p/a')
    assert procs.stop('play') == 0
    log = procs.log('play')
    assert 'interrupted after' in log and 'Traceback' not in log
    assert procs.stop('rec') == 0
    n = len(by_topic(out, '/p/a').get('/p/a', []))
    assert n > 45, (n, procs.log('rec'))   # more than one pass of the 30-message bag


def test_recording_beside_play_clock_needs_use_sim_time(procs, tmp_path):
    """Issue 11: a simulated run replayed with ``--clock`` and recorded live. A recorder on the
    wall clock logs wall time beside the run's own stamps and ``auv report`` refuses the mix;
    ``--use-sim-time`` (like ``ros2 bag record --use-sim-time``) logs /clock time instead."""
    from auv_bringup_scripts import report
    src = str(tmp_path / 'run.mcap')
    auv = os.path.join(os.path.dirname(sys.executable), 'auv')
    subprocess.run([auv, 'sim', 'dive_10m', '--duration', '4', '-o', src], check=True,
                   env=procs.env(), stdout=subprocess.DEVNULL, timeout=300)
    out = {}
    for mode, extra in (('wall', []), ('sim', ['--use-sim-time'])):
        out[mode] = str(tmp_path / f'{mode}.mcap')
        procs.python(f'rec_{mode}', *REC, '-o', out[mode], '-a', '-x', '^/clock$', *extra)
        pl = procs.python(f'play_{mode}', *PLAY, src, '--clock', '100', '--delay', '2.5')
        assert wait_exit(pl, 120) == 0, procs.log(f'play_{mode}')
        time.sleep(0.5)
        assert procs.stop(f'rec_{mode}') == 0, procs.log(f'rec_{mode}')
    with pytest.raises(report.ReportError, match='mixed time bases'):
        report.load_run(out['wall'])
    gt = [m for m in BagReader(out['sim']).messages(topics=['/odom/ground_truth'])]
    from nav_msgs.msg import Odometry
    from rclpy.serialization import deserialize_message
    lags = []
    for m in gt:
        st = deserialize_message(m.data, Odometry).header.stamp
        lags.append((m.log_time - (st.sec * 10**9 + st.nanosec)) / 1e9)
    lags.sort()
    assert len(gt) > 100 and abs(lags[len(lags) // 2]) < 0.5, lags[len(lags) // 2]
    run = report.load_run(out['sim'])
    mets = report.compute_metrics(run)
    assert mets['depth']['iae'] > 1.0  # the dive from 0 m towards 10 m, not the all-zero mix
