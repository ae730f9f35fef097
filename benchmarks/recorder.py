"""Recorder benchmark: loss, throughput and CPU at 5,000 Odometry msgs/s; writer ceiling; replay timing.

    .venv/bin/python benchmarks/recorder.py --out benchmarks/results/recorder.json [--duration 60]

1. ``recorder`` (separate process, as bringup runs it) records ``--rate`` msgs/s aggregate of
   Odometry-sized messages on ``--topics`` topics for ``--duration`` s, published by
   ``auv_bringup_scripts.nodes.traffic`` with the contract's state QoS at its production depth
   (``auv_msgs_py.qos.STATE``: reliable, volatile, keep last 10, as the plant publishes ``odom``)
   in bursts every ``--batch-period`` s. ``published`` comes from the publisher, ``recorded``
   from reading the file back; ``cpu_pct`` is the recorder's user+system CPU over its lifetime
   divided by the traffic duration (100 = one core). ``executor`` is the executor the recorder
   reports it ran (``--executor`` asks for one; the recorder falls back to the single-threaded
   one when the events executor is unavailable), ``executor_requested`` what was asked.
2. Ceiling: the same Odometry bytes written in-process through ``bag.writer.BagWriter`` and
   through the bare ``mcap.writer.Writer`` (no DDS), msgs/s.
3. Replay timing: the first ``--replay-seconds`` of the recording are played by ``auv bag play``
   and recorded again; ``replay_timing_err_ms`` = |inter-message gap (replay) - gap (original)|
   over all consecutive message pairs per topic (end-to-end: includes DDS delivery jitter), plus
   the player's own publish-vs-schedule error as reported by it.
Every process uses localhost-only discovery, Fast DDS and a ROS domain id locked like the tests do.
Targets (:mod:`targets` rows ``recorder.*``, exit code 1 if one fails): zero loss, replay timing
median <= 1 ms, and the executor that ran is the one requested.
"""
import argparse
import json
import os
import re
import statistics
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import targets as T  # noqa: E402
from auv_bringup_scripts import recorder as recorder_mod  # noqa: E402
from auv_bringup_scripts.bag.reader import iter_messages  # noqa: E402
from auv_bringup_scripts.bag.writer import BagWriter  # noqa: E402
from auv_bringup_scripts.launch.procutil import allocate_domain, isolated_env, release_domain, \
    start_process, stop_process  # noqa: E402
from auv_msgs_py import qos  # noqa: E402

CLK = os.sysconf('SC_CLK_TCK')
#: ``--executor`` choice -> the class the recorder reports when it got that executor
EXECUTOR_CLASSES = {'events': 'EventsExecutor', 'single': 'SingleThreadedExecutor'}


def cpu_seconds(pid):
    with open(f'/proc/{pid}/stat') as f:
        fields = f.read().rsplit(')', 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / CLK


def percentile(xs, q):
    xs = sorted(xs)
    return xs[min(len(xs) - 1, int(q * len(xs)))] if xs else float('nan')


def start(argv, env, log):
    out = open(log, 'wb')
    p = start_process([sys.executable, *argv], env=env, stdout=out, stderr=out)
    out.close()
    return p


def read(log):
    with open(log, errors='replace') as f:
        return f.read()


def wait_for(log, text, timeout=30):
    t = time.monotonic() + timeout
    while text not in read(log):
        if time.monotonic() > t:
            raise RuntimeError(f'timeout waiting for {text!r} in {log}:\n{read(log)}')
        time.sleep(0.1)


def record_run(env, work, args):
    bag = os.path.join(work, 'bench.mcap')
    rec_log, tr_log = os.path.join(work, 'rec.log'), os.path.join(work, 'traffic.log')
    rec = start(['-m', 'auv_bringup_scripts.nodes.recorder', '-o', bag, '-a', '-q',
                 '--executor', args.executor], env, rec_log)
    tr = start(['-m', 'auv_bringup_scripts.nodes.traffic', '--prefix', '/bench', '--rate',
                str(args.rate), '--odom-topics', str(args.topics), '--duration',
                str(args.duration), '--wait-subs', '1', '--wait-timeout', '60',
                '--depth', str(qos.STATE.depth), '--batch-period', str(args.batch_period)],
               env, tr_log)
    # CPU of the recorder while traffic flows (from the first message to the end)
    tr.wait(timeout=args.duration + 120)
    time.sleep(1.0)
    cpu = cpu_seconds(rec.pid)
    code = stop_process(rec)
    line = [ln for ln in read(tr_log).splitlines() if ln.startswith('{')][-1]
    traffic = json.loads(line)
    counts = {}
    for m in iter_messages(bag):
        counts[m.topic] = counts.get(m.topic, 0) + 1
    published = sum(traffic['published'].values())
    recorded = sum(counts.get(t, 0) for t in traffic['published'])
    ran = re.search(r'^recorder: executor (\w+)', read(rec_log), re.M)
    return bag, dict(
        executor=ran.group(1) if ran else None, executor_requested=args.executor,
        publisher_qos_depth=qos.STATE.depth, batch_period_s=args.batch_period,
        published=published, recorded=recorded, lost=published - recorded,
        msgs_per_s=round(recorded / traffic['duration_s'], 1),
        publisher_rate=round(traffic['rate'], 1),
        cpu_pct=round(100.0 * cpu / traffic['duration_s'], 1),
        cpu_note='recorder process user+sys CPU over its whole life (startup, discovery and '
                 'shutdown included) / traffic duration; 100 = one core',
        recorder_exit_code=code, file_bytes=os.path.getsize(bag))


def writer_ceiling(work, n=100_000):
    from mcap.writer import Writer
    from nav_msgs.msg import Odometry
    from rclpy.serialization import serialize_message
    data = serialize_message(Odometry())
    t0 = 1_700_000_000_000_000_000
    p = os.path.join(work, 'ceiling.mcap')
    tic = time.perf_counter()
    with BagWriter(p, overwrite=True) as w:
        w.add_topic('/odom', 'nav_msgs/msg/Odometry')
        for i in range(n):
            w.write('/odom', data, t0 + i * 200_000)
    bag_rate = n / (time.perf_counter() - tic)
    tic = time.perf_counter()
    with open(p, 'wb') as f:
        w = Writer(f)
        w.start(profile='ros2')
        sid = w.register_schema('nav_msgs/msg/Odometry', 'ros2msg', b'')
        cid = w.register_channel('/odom', 'cdr', sid)
        for i in range(n):
            w.add_message(cid, t0 + i * 200_000, data, t0 + i * 200_000)
        w.finish()
    raw_rate = n / (time.perf_counter() - tic)
    return dict(bagwriter_msgs_per_s=round(bag_rate), raw_mcap_writer_msgs_per_s=round(raw_rate),
                message_bytes=len(data), messages=n)


def replay_timing(env, work, bag, seconds, executor):
    src = os.path.join(work, 'replay_in.mcap')
    msgs = list(iter_messages(bag))
    t_end = msgs[0].log_time + int(seconds * 1e9)
    from auv_bringup_scripts.bag.reader import BagReader
    summ = BagReader(bag).summary()
    with BagWriter(src, overwrite=True) as w:
        for name, ts in summ.topics.items():
            w.add_topic(name, ts.type, qos_yaml=ts.qos_yaml, topic_type_hash=ts.type_hash)
        for m in msgs:
            if m.log_time <= t_end:
                w.write(m.topic, m.data, m.log_time, m.publish_time)
    out = os.path.join(work, 'replay_out.mcap')
    rec_log, pl_log = os.path.join(work, 'rec2.log'), os.path.join(work, 'play.log')
    rec = start(['-m', 'auv_bringup_scripts.nodes.recorder', '-o', out, '-a', '-q',
                 '--executor', executor], env, rec_log)
    pl = start(['-m', 'auv_bringup_scripts.nodes.player', src, '--delay', '3'], env, pl_log)
    pl.wait(timeout=seconds + 120)
    time.sleep(1.0)
    stop_process(rec)
    # match replayed messages to the originals by their bytes (every message is unique)
    a, b = {}, {}
    for m in iter_messages(src):
        a.setdefault(m.topic, []).append((m.log_time, m.data))
    for m in iter_messages(out):
        b.setdefault(m.topic, {})[m.data] = m.log_time
    errs, missing = [], 0
    for topic, ta in a.items():
        tb = b.get(topic, {})
        missing += sum(1 for _, d in ta if d not in tb)
        for (t1, d1), (t2, d2) in zip(ta, ta[1:]):
            if d1 in tb and d2 in tb:
                errs.append(abs((tb[d2] - tb[d1]) - (t2 - t1)) / 1e6)
    self_line = re.search(r'median ([0-9.]+) ms, p99 ([0-9.]+) ms', read(pl_log))
    return dict(
        median=round(statistics.median(errs), 4) if errs else None,
        p99=round(percentile(errs, 0.99), 4) if errs else None,
        max=round(max(errs), 4) if errs else None, pairs=len(errs),
        messages_missing_in_replay=missing, replay_seconds=seconds,
        player_self_reported_ms=(dict(median=float(self_line.group(1)),
                                      p99=float(self_line.group(2))) if self_line else None),
        method='|gap_replay - gap_original| of consecutive messages per topic, both sides '
               'recorded by the recorder (end-to-end, includes DDS jitter)')


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument('--duration', type=float, default=60.0, help='recording seconds (default 60)')
    p.add_argument('--rate', type=float, default=5000.0, help='aggregate msgs/s (default 5000)')
    p.add_argument('--topics', type=int, default=5, help='Odometry topics (default 5)')
    p.add_argument('--replay-seconds', type=float, default=10.0)
    p.add_argument('--executor', choices=('events', 'single'), default='events',
                   help='recorder executor to ask for (see auv bag record --help; bringup runs '
                   'the recorder with its default)')
    p.add_argument('--batch-period', type=float, default=0.002,
                   help='the publisher sends its messages in bursts every S s (default 0.002)')
    p.add_argument('--out', help='write the JSON result here')
    args = p.parse_args(argv)
    dom = allocate_domain()
    env = isolated_env(dom)
    try:
        with tempfile.TemporaryDirectory(prefix='auv-bench-rec-') as work:
            bag, rec = record_run(env, work, args)
            ceiling = writer_ceiling(work)
            replay = replay_timing(env, work, bag, args.replay_seconds, args.executor)
    finally:
        release_domain(dom)
    defaults = argparse.ArgumentParser()
    recorder_mod.add_record_arguments(defaults)
    result = dict(
        benchmark='recorder', rate_target=args.rate, duration_s=args.duration,
        topics=args.topics, message='nav_msgs/msg/Odometry (708 B CDR)', ros_domain=dom,
        cpu_count=os.cpu_count(), load_avg_1min=os.getloadavg()[0],
        bringup_recorder_executor=defaults.get_default('executor'),
        **rec, writer_ceiling=ceiling, replay_timing_err_ms=replay)
    result['targets'] = [
        T.target('recorder.lost', f'messages lost recording {args.rate:g} msg/s Odometry',
                 rec['lost'], '==', 0, baseline=rec['published']),
        T.target('recorder.replay_timing_median_ms', 'replay timing error, median [ms]',
                 replay['median'], '<=', 1.0),
        T.target('recorder.executor_as_requested', f'the recorder ran the {args.executor} '
                 'executor asked for (1 = yes)',
                 None if rec['executor'] is None else
                 float(rec['executor'] == EXECUTOR_CLASSES[args.executor]), '==', 1,
                 reason=(None if rec['executor'] else 'the recorder did not report its '
                         'executor')),
    ]
    text = json.dumps(result, indent=2)
    print(text)
    T.print_targets(result['targets'])
    if args.out:
        os.makedirs(os.path.dirname(os.path.abspath(args.out)), exist_ok=True)
        with open(args.out, 'w') as f:
            f.write(text + '\n')
    return T.exit_code(result['targets'])


if __name__ == '__main__':
    sys.exit(main())
