"""Report benchmark: wall time of ``auv report`` on a 10-minute bag.

    .venv/bin/python benchmarks/report_speed.py --out benchmarks/results/report_speed.json
                                                [--duration 600] [--bag run.mcap]

A bag of ``--duration`` simulated seconds is written by ``auv sim mission_demo -o`` (the same
topics and rates as a recording of ``auv bringup``: ground truth and odometry, actuator states and
commands, setpoints, controller debug), unless ``--bag`` names one. Then ``auv report`` runs on it
as a user runs it (its own process: imports, bag summary, loading, metrics, PNG, CSV) and its wall
time is measured (and its CPU time, ``report_cpu_s``, a figure a busy machine moves less);
``load_s`` is :func:`auv_bringup_scripts.report.load_run` alone, in this process. Target
(:mod:`targets` row ``report_speed.report_10min_s``): <= 5 s for a 10-minute
bag (it took about 35 s when every message was deserialised by rclpy, 11 s with the
per-message CDR readers; the messages are now read a chunk at a time with numpy).
"""
import argparse
import json
import os
import resource
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import targets as T  # noqa: E402

AUV = os.path.join(os.path.dirname(sys.executable), 'auv')


def _children_cpu():
    """CPU seconds (user + system) of the finished child processes: beside the wall time, a
    figure a busy machine moves less."""
    ru = resource.getrusage(resource.RUSAGE_CHILDREN)
    return ru.ru_utime + ru.ru_stime


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    ap.add_argument('--out', required=True, help='JSON result file')
    ap.add_argument('--duration', type=float, default=600.0,
                    help='simulated seconds of the bag (default 600)')
    ap.add_argument('--bag', help='report this bag instead of simulating one')
    ap.add_argument('--quick', action='store_true', help='a 60 s bag (structure check)')
    args = ap.parse_args(argv)
    duration = 60.0 if args.quick else args.duration
    from auv_bringup_scripts import report
    from auv_bringup_scripts.bag.reader import BagReader
    with tempfile.TemporaryDirectory(prefix='report_speed_') as tmp:
        bag = args.bag
        sim_s = None
        if bag is None:
            bag = os.path.join(tmp, 'run.mcap')
            t0 = time.monotonic()
            subprocess.run([AUV, 'sim', 'mission_demo', '--duration', str(duration), '-o', bag],
                           check=True, stdout=subprocess.DEVNULL)
            sim_s = time.monotonic() - t0
        summ = BagReader(bag).summary()
        bag_s = (summ.duration_ns or 0) * 1e-9
        cpu0 = _children_cpu()
        t0 = time.monotonic()
        proc = subprocess.run([AUV, 'report', bag, '-o', os.path.join(tmp, 'r.png'),
                               '--csv', os.path.join(tmp, 'r.csv')],
                              stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
        report_s = time.monotonic() - t0
        report_cpu_s = _children_cpu() - cpu0
        t0 = time.monotonic()
        run = report.load_run(bag)
        load_s = time.monotonic() - t0
    ok = proc.returncode == 0
    # scaled to 10 minutes when the bag is shorter (--quick): the work grows with the messages
    per_10min = report_s * 600.0 / bag_s if ok and bag_s > 0 else None
    res = {'bag_duration_s': bag_s, 'messages': summ.message_count, 'sim_s': sim_s,
           'report_s': report_s, 'report_cpu_s': report_cpu_s, 'report_exit_code': proc.returncode,
           'report_stderr': proc.stderr[-2000:], 'load_s': load_s,
           'ground_truth_samples': int(len(run.gt['t'])), 'report_s_per_10min': per_10min}
    res['targets'] = [T.target(
        'report_speed.report_10min_s', '`auv report` (PNG + CSV) of a 10-minute bag, wall '
        'time in its own process (scaled to 10 min if the bag is shorter)',
        per_10min, '<=', 5.0, unit='s',
        reason=None if ok else f'auv report exited {proc.returncode}: {proc.stderr[-300:]}')]
    os.makedirs(os.path.dirname(os.path.abspath(args.out)), exist_ok=True)
    with open(args.out, 'w') as f:
        json.dump(res, f, indent=2)
    print(f'bag {bag_s:.0f} s, {summ.message_count} messages: auv report {report_s:.2f} s '
          f'(CPU {report_cpu_s:.2f} s), load_run {load_s:.2f} s')
    T.print_targets(res['targets'])
    return T.exit_code(res['targets'])


if __name__ == '__main__':
    sys.exit(main())
