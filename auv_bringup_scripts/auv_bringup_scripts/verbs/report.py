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
"""``auv report``: plots and metrics of a recorded (or simulated) run."""
import json
import math
import os
import sys

DESCRIPTION = ('Plot a run (MCAP file) and compute its control metrics; given several files, '
               'overlay the runs in one figure with a legend and a metrics table per run.')
EPILOG = """examples:
  auv report run.mcap -o report.png
  auv report adrc.mcap pid.mcap --label ADRC --label PID -o compare.png
  auv report run.mcap -o report.png --csv run.csv --json metrics.json
  auv report run.mcap --steps-csv steps.csv      # rise/overshoot/settling/IAE per setpoint step
  auv report fleet.mcap -o fleet.png                  # every vehicle, overlaid
  auv report fleet.mcap -o auv1.png --ns /auv1
"""


def add_arguments(parser):
    parser.add_argument('paths', nargs='+', metavar='path',
                        help='the .mcap file(s) (from auv bag record, bringup or auv sim); '
                        'several are overlaid')
    parser.add_argument('--label', action='append', metavar='NAME',
                        help='legend name of a run, once per file in order (default: the file '
                        'name without .mcap)')
    parser.add_argument('-o', '--output', help='PNG to write (default: <first bag>.png)')
    parser.add_argument('--csv', metavar='FILE',
                        help='also export the time series as CSV (one run only)')
    parser.add_argument('--steps-csv', metavar='FILE',
                        help='also write the per-step metrics (each setpoint change) as CSV '
                        '(one run only)')
    parser.add_argument('--json', metavar='FILE', help='also write the metrics as JSON '
                        '(several runs: an object keyed by label)')
    parser.add_argument('--ns', metavar='NS', help='report only this vehicle namespace (default: '
                        'every vehicle of the bag, overlaid)')
    parser.add_argument('--band', type=float, default=2.0, metavar='PCT',
                        help='settling band in %% of the step (default 2)')
    parser.add_argument('--overwrite', action='store_true', help='replace existing outputs')


def clean_json(obj):
    """``obj`` with every non-finite float as None (JSON has no nan)."""
    if isinstance(obj, dict):
        return {k: clean_json(v) for k, v in obj.items()}
    if isinstance(obj, float) and (math.isnan(obj) or math.isinf(obj)):
        return None
    return obj


def _load(path, ns):
    """
    [(namespace, run)] of one bag (every vehicle in it unless ``ns`` names one), or an error
    message (str) for the user.
    """
    from auv_bringup_scripts import report
    from auv_bringup_scripts.bag.errors import BagError
    from auv_bringup_scripts.bag.reader import BagReader
    try:
        reader = BagReader(path)
        summary = reader.summary()
        if summary.damaged:  # metrics across a hole would be wrong without saying so
            from auv_bringup_scripts.verbs.bag import damage_message
            return damage_message('auv report', summary, 'no report written')
        spaces = [ns] if ns is not None else report.vehicle_namespaces(summary.topics) or [None]
        runs = [(space, report.load_run(path, namespace=space, reader=reader))
                for space in spaces]
    except BagError as exc:
        return f'auv report: {exc}'
    except (ImportError, AttributeError) as exc:
        return f'auv report: cannot decode a message type: {exc}'
    if summary.truncated:  # say so: the metrics below cover only what was recorded before the cut
        print(f'auv report: warning: {path} is truncated ({summary.problem}); the report '
              'covers its readable part only', file=sys.stderr)
    return runs


def _csv_refused(args, multi):
    """True (after saying why) if a per-run CSV is asked of several runs."""
    for flag, value in (('--csv', args.csv), ('--steps-csv', args.steps_csv)):
        if multi and value:
            print(f'auv report: {flag} exports one run: report each file (or --ns) alone for '
                  'its CSV', file=sys.stderr)
            return True
    return False


def report_runs(loaded, band, echo=True):
    """
    Metrics of each run of ``loaded`` = [(label, where, run)], printed unless not ``echo``
    (whole-run table and per-step table; with a ``== label (where) ==`` line when there are
    several runs). Returns
    ``([(label, run, metrics)], the last run's per-step rows)``.
    """
    from auv_bringup_scripts import report
    items, step_rows = [], []
    for label, where, run in loaded:
        mets = report.compute_metrics(run, band_pct=band)
        step_rows = report.step_metrics(run, band_pct=band)
        if echo:
            if len(loaded) > 1:
                print(f'== {label} ({where}) ==')
            print(report.format_metrics(mets))
            print(report.format_step_metrics(step_rows))
        items.append((label, run, mets))
    return items, step_rows


def main(args):
    from auv_bringup_scripts import report
    paths = args.paths
    multi = len(paths) > 1
    out = args.output or os.path.splitext(paths[0])[0] + '.png'
    from auv_bringup_scripts.paths import output_problem
    for path in (out, args.csv, args.steps_csv, args.json):
        problem = None if path is None else output_problem(path, args.overwrite)
        if problem:
            print(f'auv report: {problem}', file=sys.stderr)
            return 1
    if not 0 < args.band < 100:
        print('auv report: --band must be between 0 and 100', file=sys.stderr)
        return 2
    try:
        labels = report.run_labels(paths, args.label)
    except ValueError as exc:
        print(f'auv report: {exc}', file=sys.stderr)
        return 2
    if _csv_refused(args, multi):  # before loading: several files are several runs
        return 2
    loaded = []
    for label, path in zip(labels, paths):
        runs = _load(path, args.ns)
        if isinstance(runs, str):
            print(runs, file=sys.stderr)
            return 1
        for space, run in runs:  # a bag of several vehicles: each one is a run of its own
            loaded.append((label if len(runs) == 1 else f'{label} {space}', path, run))
    multi = len(loaded) > 1
    if _csv_refused(args, multi):  # one bag of several vehicles
        return 2
    items, step_rows = report_runs(loaded, args.band)
    try:
        report.plot_runs(items, out)
        print(f'auv report: wrote {out}')
        if args.csv:
            n = report.write_csv(items[0][1], args.csv)
            print(f'auv report: wrote {args.csv} ({n} rows)')
        if args.steps_csv:
            n = report.write_step_csv(step_rows, args.steps_csv)
            print(f'auv report: wrote {args.steps_csv} ({n} steps)')
        if args.json:
            doc = {label: clean_json(m) for label, _r, m in items} if multi else \
                clean_json(items[0][2])
            with open(args.json, 'w') as f:
                json.dump(doc, f, indent=2)
            print(f'auv report: wrote {args.json}')
    except OSError as exc:
        print(f'auv report: cannot write output: {exc}', file=sys.stderr)
        return 1
    return 0
