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
"""
The report's numbers: whole-run and per-step metrics of a :class:`~.data.RunData` (from
``odom/ground_truth``, noise-free, with :mod:`auv_adrc_controller.metrics`), their text tables
and CSV exports.
"""
import csv
import io
import math
import re

from auv_adrc_controller import metrics as M
from auv_msgs_py import frames
from auv_msgs_py.loops import REGISTRY

import numpy as np

__all__ = ['compute_metrics', 'format_metrics', 'step_metrics', 'format_step_metrics',
           'write_step_csv', 'write_csv', 'run_labels', 'metrics_rows', 'multi_metrics_rows',
           'track_distance', 'csv_columns']


def _ref(run, key):
    sp = run.setpoints.get(key)
    if sp is None or not len(sp):
        return None
    return M.hold(run.gt['t'], sp.t, sp.v)


def compute_metrics(run, band_pct=2.0):
    """
    {'depth': {...}, 'speed': {...}, 'heading': {...}, 'stern_plane': {...}, 'rudder': {...},
    'propeller': {...}} from the ground truth and the actuator states (commands if no state).
    """
    from auv_model.params import Remus100Params
    out = {}
    t = run.gt['t']
    for key, spec in REGISTRY.items():
        ref = _ref(run, key)
        if ref is None:
            out[key] = None
            continue
        out[key] = M.tracking_metrics(t, run.gt[key], ref, band_pct=band_pct,
                                      band_abs=spec.settle_band, angle=spec.angle)
    p = Remus100Params()
    for j in frames.ALL_JOINTS:
        s = run.actuators.get(j)
        cmd = run.commands.get(j)
        src = 'state'
        if s is None or not len(s):
            s, src = cmd, 'cmd'
        if s is None or not len(s):
            out[j] = None
            continue
        out[j] = dict(M.actuator_metrics(s.t, s.v, p.joint_limit(j),
                                         command=cmd.v if cmd is not None and len(cmd) else None),
                      source=src)
    return out


#: Columns of the per-step table and CSV: (key, header, digits).
STEP_COLUMNS = (('loop', 'loop', None), ('step', 'step', None), ('t_step', 't [s]', 1),
                ('start', 'from', 3), ('ref', 'to', 3), ('rise_s', 'rise s', 2),
                ('overshoot_pct', 'overshoot %', 1), ('settling_s', 'settling s', 1),
                ('iae', 'IAE', 3))


def step_metrics(run, band_pct=2.0):
    """
    Metrics of every setpoint change of every loop (ground truth), in time order per loop:
    dicts with loop, step (1-based), t_step [s], start and ref (setpoint before / after; the
    first step starts from the value at its time), rise_s (10-90 %), overshoot_pct, settling_s
    (nan if not settled before the next step), iae over the step's window; headings in rad.
    """
    rows = []
    t = run.gt['t']
    for key, spec in REGISTRY.items():
        ref = _ref(run, key)
        if ref is None:
            continue
        for k, m in enumerate(M.per_step_metrics(t, run.gt[key], ref, band_pct=band_pct,
                                                 band_abs=spec.settle_band, angle=spec.angle)):
            rows.append({'loop': key, 'step': k + 1, 't_step': m['t_step'],
                         'start': m['ref'] - m['step'], 'ref': m['ref'], 'rise_s': m['rise_s'],
                         'overshoot_pct': m['overshoot_pct'], 'settling_s': m['settling_s'],
                         'iae': m['iae']})
    return rows


def format_step_metrics(rows):
    """The per-step table (text), or a line saying there is no setpoint."""
    if not rows:
        return 'per-step metrics: no setpoint recorded'
    table = [[h for _k, h, _d in STEP_COLUMNS]]
    for r in rows:
        table.append([str(r[k]) if d is None else _fmt(r[k], d) for k, _h, d in STEP_COLUMNS])
    widths = [max(len(r[i]) for r in table) for i in range(len(table[0]))]
    return 'per-step metrics (each setpoint change):\n' + '\n'.join(
        '  '.join(c.ljust(w) for c, w in zip(r, widths)).rstrip() for r in table)


def write_step_csv(rows, path):
    """The per-step metrics as CSV (SI units, headings in rad; empty cell = not defined)."""
    with open(path, 'w', newline='') as f:
        w = csv.writer(f)
        w.writerow(['loop', 'step', 't_step_s', 'from', 'to', 'rise_s', 'overshoot_pct',
                    'settling_s', 'iae'])
        for r in rows:
            w.writerow([r['loop'], r['step']] + [
                '' if not math.isfinite(r[k]) else f'{r[k]:.9g}'
                for k in ('t_step', 'start', 'ref', 'rise_s', 'overshoot_pct', 'settling_s',
                          'iae')])
    return len(rows)


def _fmt(v, digits=3):
    if v is None or (isinstance(v, float) and math.isnan(v)):
        return 'n/a'
    return f'{v:.{digits}f}'


def metrics_rows(mets):
    """Table rows (list of lists of str) with a header row."""
    rows = [['loop', 'IAE', 'overshoot %', 'settling s', 'RMS error']]
    units = {'depth': 'm', 'speed': 'm/s', 'heading': 'rad'}
    for k in ('depth', 'speed', 'heading'):
        m = mets.get(k)
        if m is None:
            rows.append([f'{k} [{units[k]}]', 'no setpoint', '', '', ''])
        else:
            rows.append([f'{k} [{units[k]}]', _fmt(m['iae']), _fmt(m['overshoot_pct'], 1),
                         _fmt(m['settling_s'], 1), _fmt(m['rms_error'])])
    rows.append(['actuator', 'total variation', 'saturated s', 'saturated %', 'source'])
    for j in frames.ALL_JOINTS:
        m = mets.get(j)
        unit = 'rad/s' if j == frames.JOINT_PROPELLER else 'rad'
        if m is None:
            rows.append([f'{j} [{unit}]', 'not recorded', '', '', ''])
        else:
            rows.append([f'{j} [{unit}]', _fmt(m['total_variation']), _fmt(m['saturated_s'], 2),
                         _fmt(m['saturated_pct'], 1), m['source']])
    return rows


def format_metrics(mets):
    rows = metrics_rows(mets)
    widths = [max(len(r[i]) for r in rows) for i in range(len(rows[0]))]
    return '\n'.join('  '.join(c.ljust(w) for c, w in zip(r, widths)).rstrip() for r in rows)


def csv_columns(run):
    """Ordered {column: array} sampled at the ground-truth instants (zero-order hold), SI units."""
    t = run.gt['t']
    cols = {'t_s': t}
    for k in ('x', 'y', 'depth', 'roll', 'pitch', 'heading', 'speed'):
        unit = {'roll': 'rad', 'pitch': 'rad', 'heading': 'rad', 'speed': 'm_s'}.get(k, 'm')
        cols[f'{k}_{unit}'] = run.gt[k]
    for k, unit in (('depth', 'm'), ('speed', 'm_s'), ('heading', 'rad')):
        sp = run.setpoints[k]
        cols[f'{k}_setpoint_{unit}'] = M.hold(t, sp.t, sp.v)
    if run.odom:
        cols['depth_measured_m'] = M.hold(t, run.odom['t'], run.odom['depth'])
    for j in frames.ALL_JOINTS:
        unit = 'rad_s' if j == frames.JOINT_PROPELLER else 'rad'
        for label, src in (('state', run.actuators), ('cmd', run.commands)):
            s = src.get(j)
            cols[f'{j}_{label}_{unit}'] = M.hold(t, s.t, s.v) if s is not None and len(s) \
                else np.full(t.shape, np.nan)
    if run.disturbance is not None:
        cols['depth_disturbance_estimate'] = M.hold(t, run.disturbance.t, run.disturbance.v)
    return cols


#: A non-finite number as ``%.9g`` writes it, alone in its CSV cell: written as an empty cell.
_NON_FINITE_CELL = re.compile(r'(?<![^,\n])-?(?:nan|inf)(?![^,\r])')


def write_csv(run, path):
    """
    The :func:`csv_columns` as CSV (``%.9g``, empty cell = not defined), formatted a row at a
    time by numpy.
    """
    cols = csv_columns(run)
    names = list(cols)
    table = np.column_stack([np.asarray(cols[n], dtype=float) for n in names])
    with open(path, 'w', newline='') as f:
        csv.writer(f).writerow(names)
        if len(table):
            text = io.StringIO()
            np.savetxt(text, table, fmt='%.9g', delimiter=',', newline='\r\n')
            f.write(_NON_FINITE_CELL.sub('', text.getvalue()))
    return len(table)


def track_distance(run):
    """Horizontal distance travelled along the ground-truth track [m] at each sample."""
    x, y = run.gt['x'], run.gt['y']
    if not len(x):
        return np.zeros(0)
    return np.concatenate(([0.0], np.cumsum(np.hypot(np.diff(x), np.diff(y)))))


def run_labels(paths, labels=None):
    """
    Legend names of the runs: ``labels`` if given (one per path), else each file's name
    without its extension (the whole path where two names would be the same).
    """
    import os
    if labels:
        if len(labels) != len(paths):
            raise ValueError(f'{len(labels)} --label for {len(paths)} files: give one per file '
                             'or none')
        return list(labels)
    names = [os.path.splitext(os.path.basename(p))[0] for p in paths]
    return [n if names.count(n) == 1 else p for n, p in zip(names, paths)]


def multi_metrics_rows(items):
    """
    Table rows of several runs, ``items`` = [(label, mets)]: each metrics row of
    :func:`metrics_rows` once per run, with a leading run column; header rows keep their place.
    """
    per_run = [(label, metrics_rows(m)) for label, m in items]
    base = per_run[0][1]
    rows = []
    for i, r in enumerate(base):
        if i in (0, 4):  # the two header rows
            rows.append(['run'] + r)
            continue
        rows.extend([label] + rr[i] for label, rr in per_run)
    return rows


def _header_rows(rows):
    return [i for i, r in enumerate(rows) if r[0] in ('loop', 'actuator', 'run')
            and r[1] in ('loop', 'actuator', 'IAE', 'total variation')]
