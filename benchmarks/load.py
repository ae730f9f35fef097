"""Load benchmark: N vehicles (N x (plant + 3 controllers)) + one recorder at 100 Hz.

Usage::

    .venv/bin/python benchmarks/load.py [--vehicles 1,2,3,4] [--duration 120] [--warmup 15]
                                        [--out FILE]

For each vehicle count it runs ``auv bringup --vehicles N --record`` on a private domain, with
every plant writing its event trace (``--set plant.trace_dir:=...``, :mod:`auv_model.plant_trace`),
waits until the recorder has subscribed to every vehicle's ``odom`` (bringup's log), then measures
the ``duration`` s that follow a further ``warmup`` (the window is cut from the traces after the
run; nothing is sorted or counted inside the nodes). Per run:

* ``loop_latency_p99_ms``: the worst plant's p99 of (command receipt - odom publish) in the window;
* ``deadline_misses``: states the plants did not publish on time, i.e. expected states
  (``duration x 100 Hz``) minus the states each plant published in the window, summed;
* ``recorder_lost``: per message -- every state a plant published in the window (its stamp, from
  the trace) whose ``odom`` message with that header stamp is missing from the recorded MCAP,
  summed over vehicles (``lost_by_vehicle`` per namespace);
* ``memory_growth_mb_per_node``: the largest RSS growth of any node between the end of the warm-up
  and the end of the run.

Targets (issue; :mod:`targets` rows ``load.vehicles<N>.*`` for every count run, exit code 1 if
one fails): p99 <= 20 ms, zero recorder loss, memory growth < 5 MB per node. The largest count
meeting all three is reported as ``max_vehicles_meeting_targets`` (a figure).
"""
import argparse
import json
import os
import signal
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.dirname(HERE))

sys.path.insert(0, HERE)

import targets as T  # noqa: E402
from auv_bringup_scripts.launch.procutil import allocate_domain, isolated_env, release_domain  # noqa: E402
from auv_model import plant_trace  # noqa: E402

PUBLISH_RATE = 100.0  #: the plant's shipped publish_rate [Hz]


def rss_mb(pid):
    try:
        with open(f'/proc/{pid}/status') as f:
            for line in f:
                if line.startswith('VmRSS:'):
                    return int(line.split()[1]) / 1024.0
    except OSError:
        return None
    return None


def children(pid):
    out = []
    for entry in os.listdir('/proc'):
        if entry.isdigit():
            try:
                with open(f'/proc/{entry}/stat') as f:
                    ppid = int(f.read().rsplit(')', 1)[1].split()[1])
            except (OSError, IndexError, ValueError):
                continue
            if ppid == pid:
                out.append(int(entry))
    return out


def recorded_odom_stamps(bag, namespaces):
    """namespace -> set of header stamps [ns] of its ``odom`` messages in the MCAP ``bag``."""
    from nav_msgs.msg import Odometry
    from rclpy.serialization import deserialize_message

    from auv_bringup_scripts.bag.reader import iter_messages
    from auv_msgs_py import topics
    names = {f'{ns.rstrip("/")}/{topics.ODOM}': ns for ns in namespaces}
    out = {ns: set() for ns in namespaces}
    for m in iter_messages(bag, topics=list(names)):
        st = deserialize_message(m.data, Odometry).header.stamp
        out[names[m.topic]].add(st.sec * 1_000_000_000 + st.nanosec)
    return out


def wait_recording(log_path, namespaces, proc, timeout):
    """Wait until bringup's log shows the recorder subscribed to every vehicle's ``odom``;
    returns None, or the reason it did not happen."""
    want = {f'recorder: subscribed to {ns}/odom ' for ns in namespaces}
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        with open(log_path, errors='replace') as f:
            text = f.read()
        if all(w in text for w in want):
            return None
        if proc.poll() is not None:
            return f'bringup exited ({proc.returncode}) before recording; see {log_path}'
        time.sleep(0.2)
    return f'the recorder did not subscribe to every odom within {timeout:g} s; see {log_path}'


def run(n, duration, warmup, workdir, start_timeout=120.0, compose=False):
    domain = allocate_domain()
    bag = os.path.join(workdir, f'load_{n}.mcap')
    trace_dir = os.path.join(workdir, f'trace_{n}')
    os.makedirs(trace_dir)
    env = isolated_env(domain)
    cmd = [sys.executable, '-m', 'auv_bringup_scripts.cli', 'bringup', '--vehicles', str(n),
           '--record', bag, '--overwrite', '--set', f'plant.trace_dir:={trace_dir}'] + \
        (['--compose'] if compose else [])
    log_path = os.path.join(workdir, f'bringup_{n}.log')
    log = open(log_path, 'wb')
    proc = subprocess.Popen(cmd, env=env, stdout=log, stderr=subprocess.STDOUT,
                            start_new_session=True)
    namespaces = [f'/auv{k}' for k in range(1, n + 1)]   # auv bringup --vehicles N
    try:
        not_started = wait_recording(log_path, namespaces, proc, start_timeout)
        time.sleep(warmup)
        nodes = children(proc.pid)
        rss0 = {p: rss_mb(p) for p in nodes}
        t0 = time.monotonic_ns()
        time.sleep(duration)
        t1 = time.monotonic_ns()
        rss1 = {p: rss_mb(p) for p in nodes}
    finally:
        os.killpg(proc.pid, signal.SIGINT)
        try:
            proc.wait(timeout=60)
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
        log.close()
        release_domain(domain)
    window_s = (t1 - t0) * 1e-9
    expected = int(window_s * PUBLISH_RATE)
    traces = {}   # namespace -> (states in the window, latencies)
    for f in sorted(os.listdir(trace_dir)):
        ns = '/' + f[:-len('.plant.trace')].replace('.', '/')
        states, commands = plant_trace.read_trace(os.path.join(trace_dir, f))
        traces[ns] = (plant_trace.states_in(states, t0, t1),
                      plant_trace.loop_latencies(states, commands, t0, t1))
    why = not_started or (None if len(traces) == n else
                          f'{len(traces)} of {n} plants wrote a trace (see {log_path})')
    p99 = {ns: plant_trace.latency_summary_ms(lat)['p99'] for ns, (_, lat) in traces.items()}
    worst = None if why or None in p99.values() else max(p99.values(), default=None)
    published = {ns: len(w) for ns, (w, _) in traces.items()}
    misses = sum(max(0, expected - c) for c in published.values())
    growth = [rss1[p] - rss0[p] for p in nodes if rss0.get(p) and rss1.get(p)]
    lost_by = {}
    if os.path.exists(bag) and traces:
        recorded = recorded_odom_stamps(bag, list(traces))
        lost_by = {ns: sum(1 for stamp, _ in w if stamp not in recorded[ns])
                   for ns, (w, _) in traces.items()}
    elif why is None:
        why = f'no recording {bag} (see {log_path})'
    lost = None if why else sum(lost_by.values())
    return {'vehicles': n, 'nodes': 4 * n + 1, 'processes': (n if compose else 4 * n) + 1,
            'composed': compose, 'window_s': window_s,
            'loop_latency_p99_ms': worst, 'loop_latency_p99_ms_by_vehicle': p99,
            'deadline_misses': misses, 'expected_states_per_vehicle': expected,
            'published_odom_in_window': sum(published.values()),
            'recorder_lost': lost, 'lost_by_vehicle': lost_by,
            'memory_growth_mb_per_node': max(growth) if growth else None, 'error': why}


def run_targets(r):
    n, why = r['vehicles'], r['error']
    key = f'load.{"composed." if r.get("composed") else ""}vehicles{n}'
    return [
        T.target(f'{key}.loop_latency_p99_ms', f'{n} vehicle(s) + recorder: worst plant loop '
                 'latency p99 [ms]', r['loop_latency_p99_ms'], '<=', 20.0, reason=why),
        T.target(f'{key}.recorder_lost', f'{n} vehicle(s): odom messages published in the '
                 'window and missing from the recording', r['recorder_lost'], '==', 0,
                 reason=why),
        T.target(f'{key}.memory_growth_mb_per_node', f'{n} vehicle(s): largest RSS growth of a '
                 'process over the window [MB]', r['memory_growth_mb_per_node'], '<', 5.0),
    ]


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    ap.add_argument('--vehicles', default='1,2,3,4', help='comma-separated vehicle counts')
    ap.add_argument('--duration', type=float, default=120.0, help='seconds measured per count')
    ap.add_argument('--warmup', type=float, default=15.0,
                    help='seconds between the recorder subscribing to every odom and measuring')
    ap.add_argument('--out', help='write the JSON result here')
    ap.add_argument('--compose', action='store_true',
                    help='auv bringup --compose: one vehicle_container process per vehicle')
    args = ap.parse_args(argv)
    workdir = tempfile.mkdtemp(prefix='auv_load_')
    rows, targets = [], []
    for n in (int(x) for x in args.vehicles.split(',')):
        r = run(n, args.duration, args.warmup, workdir, compose=args.compose)
        got = run_targets(r)
        r['meets_targets'] = all(t['pass'] for t in got)
        rows.append(r)
        targets += got
        print(f'{n} vehicle(s), {r["nodes"]} nodes: p99 {r["loop_latency_p99_ms"]} ms, '
              f'deadline misses {r["deadline_misses"]}, recorder lost {r["recorder_lost"]} of '
              f'{r["published_odom_in_window"]} odom, memory growth '
              f'{r["memory_growth_mb_per_node"]} MB/node -> '
              f'{"meets" if r["meets_targets"] else "misses"} the targets'
              + (f' ({r["error"]})' if r['error'] else ''), flush=True)
    best = max((r['vehicles'] for r in rows if r['meets_targets']), default=0)
    res = {'duration_s': args.duration, 'warmup_s': args.warmup, 'workdir': workdir,
           'composed': args.compose, 'load_average': os.getloadavg(),
           'runs': rows, 'max_vehicles_meeting_targets': best, 'targets': targets}
    print(f'largest vehicle count meeting the targets: {best}')
    T.print_targets(targets)
    if args.out:
        with open(args.out, 'w') as f:
            json.dump(res, f, indent=2)
    return T.exit_code(targets)


if __name__ == '__main__':
    sys.exit(main())
