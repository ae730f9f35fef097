"""``make bench``: run every benchmark, print every target, exit non-zero if any fails.

Each benchmark runs as its own process (``benchmarks/<name>.py --out results/<name>.json``) with
the isolation environment and writes a ``targets`` list (:mod:`targets`: ``{id, target, measured,
limit, op, pass}``). The summary lists every target of every benchmark; the exit code is 1 when
any target fails or has no data, when a benchmark wrote no targets (crashed, or missing), or when
a benchmark exited non-zero. ``summary.json`` collects everything.

Usage::

    .venv/bin/python benchmarks/run_all.py [--quick] [--only model_speed,ros_loop]
                                           [--limit ros_loop.cpu_graph_pct=1]

``--limit ID=VALUE`` replaces one target's limit (repeatable; passed to the benchmarks as
``AUV_BENCH_LIMITS``): a way to check that a target can fail, not to make one pass.
"""
import argparse
import json
import os
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
RESULTS = os.path.join(HERE, 'results')
sys.path.insert(0, os.path.dirname(HERE))
sys.path.insert(0, HERE)

import targets as T  # noqa: E402
from auv_bringup_scripts.launch.procutil import isolated_env  # noqa: E402

#: name -> arguments of a short (``--quick``) run: a smoke test of the structure, not figures.
BENCHMARKS = {
    'model_speed': ['--quick'],
    'control_quality': ['--quick', '--no-plots'],  # keep the committed plots of a full run
    'td_tradeoff': ['--quick', '--no-plots'],
    'ros_loop': ['--duration', '15', '--warmup', '3'],
    'load': ['--vehicles', '1,2', '--duration', '20', '--warmup', '5'],
    'recorder': ['--duration', '15', '--replay-seconds', '5'],
    'report_speed': ['--quick'],
}


def run_one(name, quick, env):
    """Run benchmark ``name``; returns (summary entry, target rows)."""
    script = os.path.join(HERE, f'{name}.py')
    out = os.path.join(RESULTS, f'{name}.json')
    if os.path.exists(out):
        os.remove(out)  # never report a previous run's figures
    cmd = [sys.executable, script, '--out', out] + (BENCHMARKS[name] if quick else [])
    print(f'== {name}: {" ".join(cmd[1:])}', flush=True)
    t0 = time.monotonic()
    proc = subprocess.run(cmd, env=env, cwd=os.path.dirname(HERE))
    entry = {'exit_code': proc.returncode, 'wall_s': round(time.monotonic() - t0, 1)}
    doc = None
    if os.path.exists(out):
        try:
            with open(out) as f:
                doc = json.load(f)
        except ValueError as exc:
            entry['error'] = f'{out}: unreadable JSON ({exc})'
    entry['result'] = doc
    rows = list(doc.get('targets') or []) if isinstance(doc, dict) else []
    if not rows:
        why = entry.get('error') or (f'no targets in {out}' if doc is not None
                                     else f'no result file (exit code {proc.returncode})')
        rows = [T.failed(f'{name}.result', f'{name} wrote its targets', '==', 1, why)]
    elif proc.returncode != 0 and (proc.returncode != 1 or all(r['pass'] for r in rows)):
        # 1 with a failed target is the benchmark's own verdict; anything else is a crash
        rows.append(T.failed(f'{name}.exit_code', f'{name} ran to the end', '==', 0,
                             f'exit code {proc.returncode}'))
    return entry, rows


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    ap.add_argument('--quick', action='store_true', help='short runs (a smoke test, not figures)')
    ap.add_argument('--only', help='comma-separated benchmark names: ' + ', '.join(BENCHMARKS))
    ap.add_argument('--limit', action='append', default=[], metavar='ID=VALUE',
                    help="replace a target's limit (to check that it can fail); repeatable")
    args = ap.parse_args(argv)
    names = args.only.split(',') if args.only else list(BENCHMARKS)
    unknown = [n for n in names if n not in BENCHMARKS]
    if unknown:
        ap.error(f'unknown benchmark(s) {", ".join(unknown)}; known: {", ".join(BENCHMARKS)}')
    limits = ','.join(args.limit)
    try:
        T.limit_overrides(limits)
    except ValueError as exc:
        ap.error(str(exc))
    env = isolated_env()
    if limits:
        env[T.LIMITS_ENV] = limits
    os.makedirs(RESULTS, exist_ok=True)
    summary, rows = {}, []
    for name in names:
        summary[name], got = run_one(name, args.quick, env)
        rows += got
    T.print_targets(rows, 'summary: every target of every benchmark')
    code = T.exit_code(rows)
    unmatched = set(T.limit_overrides(limits)) - {r['id'] for r in rows}
    if unmatched:
        print(f'run_all: --limit names no target of this run: {", ".join(sorted(unmatched))}',
              file=sys.stderr)
        code = 1
    bad = [r['id'] for r in rows if not r['pass']]
    summary['targets'] = rows
    summary['exit_code'] = code
    summary['quick'] = args.quick
    with open(os.path.join(RESULTS, 'summary.json'), 'w') as f:
        json.dump(summary, f, indent=2)
    print(f'\nwrote {os.path.join(RESULTS, "summary.json")}')
    print(f'{len(rows) - len(bad)} of {len(rows)} targets pass' +
          (f'; failing or without data: {", ".join(bad)}' if bad else ''))
    return code


if __name__ == '__main__':
    sys.exit(main())
