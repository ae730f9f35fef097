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
Run report from an MCAP file: time series, metrics table, PNG plots, CSV export.

Works on files of the ROS recorder and of ``auv sim`` (same topics and types). All times are the
messages' ``log_time`` relative to the first message of the run, so every series shares one time
base whichever clock wrote the file. Metrics are computed from ``odom/ground_truth`` (noise-free)
with :mod:`auv_adrc_controller.metrics`.

:func:`load_run` (bag -> :class:`RunData`; :func:`run_from_sim` for an ``auv sim`` result) and
:func:`compute_metrics` are pure of plotting;
:func:`plot_report` uses matplotlib's Agg backend (no display needed).
"""
import csv
import dataclasses
import io
import math
import re
from typing import Dict, Optional

from auv_adrc_controller import metrics as M
from auv_bringup_scripts.bag import cdr
from auv_bringup_scripts.bag.errors import BagError
from auv_bringup_scripts.bag.reader import BagReader
from auv_msgs_py import frames, topics
from auv_msgs_py.loops import REGISTRY

import numpy as np

__all__ = ['RunData', 'ReportError', 'load_run', 'compute_metrics', 'format_metrics',
           'step_metrics', 'format_step_metrics', 'write_step_csv',
           'write_csv', 'plot_report', 'plot_runs', 'report_figure', 'run_labels',
           'disturbance_label', 'fin_limits', 'run_from_sim']


class ReportError(BagError):
    """The bag lacks what the report needs."""


@dataclasses.dataclass
class Series:
    t: np.ndarray
    v: np.ndarray

    @classmethod
    def empty(cls):
        return cls(np.zeros(0), np.zeros(0))

    def __len__(self):
        return len(self.t)


@dataclasses.dataclass
class RunData:
    path: str
    namespace: str
    t0_ns: int
    gt: Dict[str, np.ndarray]                      # t, x, y, depth, roll, pitch, heading, speed
    odom: Dict[str, np.ndarray]                    # measured: t, depth, pitch, heading, speed
    setpoints: Dict[str, Series]                   # depth, speed, heading
    actuators: Dict[str, Series]                   # stern_plane, rudder, propeller (state)
    commands: Dict[str, Series]                    # same joints (actuators/cmd)
    disturbance: Optional[Series] = None           # depth ESO total-disturbance estimate
    disturbance_name: str = ''


def fin_limits():
    """(fin_max [rad], shaft_speed_max [rad/s]) of the vehicle model (Prestero / Fossen)."""
    from auv_model.params import Remus100Params
    p = Remus100Params()
    return (float(p.joint_limit(frames.JOINT_STERN_PLANE)),
            float(p.joint_limit(frames.JOINT_PROPELLER)))


def disturbance_label(labels):
    """
    Index of the total-disturbance estimate among debug labels, or None.

    Prefers ``eso_z3`` (auv_adrc_controller's layout), then any label naming z3 or a
    disturbance; labels are matched case-insensitively.
    """
    low = [lb.strip().lower() for lb in labels]
    for want in ('eso_z3', 'z3'):
        if want in low:
            return low.index(want)
    for i, lb in enumerate(low):
        if 'disturb' in lb or lb.endswith('z3') or lb in ('f_hat', 'fhat', 'total_disturbance'):
            return i
    return None


def _find(names, rel, namespace):
    """Full name of contract topic ``rel`` among ``names`` (namespace given, or the only one)."""
    if rel.startswith('/'):
        return rel if rel in names else None
    if namespace is not None:
        full = topics.vehicle_topics(namespace)[rel] if rel in topics.TOPIC_TYPES else \
            f'{namespace.rstrip("/")}/{rel}'
        return full if full in names else None
    cands = sorted(n for n in names if n == '/' + rel or n.endswith('/' + rel))
    return cands[0] if cands else None


def _namespace_of(full, rel):
    return full[:-len(rel) - 1] or '/'


def vehicle_namespaces(topic_names):
    """Namespaces of every vehicle with ground truth among ``topic_names`` ('/' for none)."""
    rel = topics.ODOM_GROUND_TRUTH
    return sorted({_namespace_of(n, rel) for n in topic_names
                   if n == '/' + rel or n.endswith('/' + rel)})


#: Joint -> the JointState array holding its value (the propeller's is its shaft speed).
_JOINT_FIELDS = {j: 'velocity' if j == frames.JOINT_PROPELLER else 'position'
                 for j in frames.ALL_JOINTS}


def _kind(key):
    return {'gt': 'odometry', 'odom': 'odometry', 'state': 'joints', 'cmd': 'joints',
            'debug': 'debug'}.get(key, 'setpoint')


def _decode_arrays(kind, arrays):
    """
    The fields of every message of a :class:`~auv_bringup_scripts.bag.reader.MessageArrays`
    piece, read at once (:mod:`auv_bringup_scripts.bag.cdr`'s vectorised readers); the stamp is
    None for unstamped types.
    """
    if kind == 'odometry':
        return cdr.read_odometries(arrays)
    if kind == 'joints':
        return cdr.read_joint_states(arrays, _JOINT_FIELDS)
    if kind == 'debug':
        return cdr.read_float64_multi_arrays(arrays)
    return cdr.read_float64s(arrays)


def _decode_message(kind, data):
    """
    The same fields as :func:`_decode_arrays` of one message, with the per-message readers:
    the reference the vectorised path is checked against (``load_run(reference=True)``).
    """
    if kind == 'odometry':
        stamp, (x, y, z), (qw, qx, qy, qz), u = cdr.read_odometry(data)
        return {'stamp': stamp, 'x': x, 'y': y, 'z': z, 'qw': qw, 'qx': qx, 'qy': qy, 'qz': qz,
                'u': u}
    if kind == 'joints':
        stamp, names, position, velocity = cdr.read_joint_state(data)
        arrs = {'position': position, 'velocity': velocity}
        return {'stamp': stamp, 'joints': {j: [arrs[f][i] for i, n in enumerate(names)
                                               if n == j and i < len(arrs[f])]
                                           for j, f in _JOINT_FIELDS.items()}}
    if kind == 'debug':
        label, values = cdr.read_float64_multi_array(data)
        return {'label': label, 'values': values}
    return {'value': cdr.read_float64(data)}


def _merge(kind, pieces):
    """
    One table of a series from its decoded pieces [(log times, fields)] in file order,
    sorted stably by log time (the order of :meth:`BagReader.messages`).
    """
    log = np.concatenate([lt for lt, _f in pieces])
    order = np.argsort(log, kind='stable')
    out = {'log': log[order]}
    if kind == 'joints':
        rank = np.empty(len(log), dtype=np.int64)
        rank[order] = np.arange(len(log))
        shift = np.cumsum([0] + [len(lt) for lt, _f in pieces[:-1]])
        out['joints'] = {}
        for j in _JOINT_FIELDS:
            msg = np.concatenate([f['joints'][j][0] + k for (_lt, f), k in zip(pieces, shift)])
            val = np.concatenate([f['joints'][j][1] for _lt, f in pieces])
            by_time = np.argsort(rank[msg], kind='stable')
            out['joints'][j] = (rank[msg][by_time], val[by_time])
    elif kind == 'debug':
        labels = sorted({lb for _lt, f in pieces for lb in f['labels']})
        where = {lb: i for i, lb in enumerate(labels)}
        out['labels'] = labels
        out['label'] = np.concatenate([np.array([where[lb] for lb in f['labels']],
                                                dtype=np.int64)[f['label']]
                                       for _lt, f in pieces])[order]
        width = max(f['data'].shape[1] for _lt, f in pieces)
        out['data'] = np.concatenate([np.pad(f['data'], ((0, 0), (0, width - f['data'].shape[1])),
                                             constant_values=np.nan)
                                      for _lt, f in pieces])[order]
        out['count'] = np.concatenate([f['count'] for _lt, f in pieces])[order]
    for name in pieces[0][1]:
        if name not in ('joints', 'labels', 'label', 'data', 'count'):
            out[name] = np.concatenate([f[name] for _lt, f in pieces])[order]
    return out


def _read_series(path, reader, want):
    """{key: table} of the series ``want`` (key -> topic), each message decoded in bulk."""
    by_topic = {v: k for k, v in want.items()}
    pieces = {}
    for arrays in reader.message_arrays(list(want.values())):
        key = by_topic[arrays.topic]
        try:
            fields = _decode_arrays(_kind(key), arrays)
        except cdr.CdrError as exc:
            raise ReportError(f'{path}: {arrays.topic}: message at log time '
                              f'{int(arrays.log_time[exc.index])} ns: {exc}') from None
        pieces.setdefault(key, []).append((arrays.log_time, fields))
    return {k: _merge(_kind(k), v) for k, v in pieces.items()}


def _read_series_reference(path, reader, want):
    """
    :func:`_read_series` message by message (:meth:`BagReader.messages` and the per-message
    CDR readers): the straightforward reference of the equivalence test.
    """
    by_topic = {v: k for k, v in want.items()}
    rows = {}
    for m in reader.messages(topics=list(want.values())):
        key = by_topic[m.topic]
        try:
            rows.setdefault(key, []).append((m.log_time, _decode_message(_kind(key), m.data)))
        except cdr.CdrError as exc:
            raise ReportError(f'{path}: {m.topic}: message at log time {m.log_time} ns: '
                              f'{exc}') from None
    out = {}
    for key, items in rows.items():
        kind = _kind(key)
        tab = {'log': np.array([lt for lt, _f in items], dtype=np.int64)}
        fields = [f for _lt, f in items]
        if kind == 'joints':
            tab['joints'] = {
                j: (np.array([i for i, f in enumerate(fields) for _v in f['joints'][j]],
                             dtype=np.int64),
                    np.array([v for f in fields for v in f['joints'][j]], dtype=float))
                for j in _JOINT_FIELDS}
        if kind == 'debug':
            tab['labels'] = sorted({f['label'] for f in fields})
            tab['label'] = np.array([tab['labels'].index(f['label']) for f in fields])
            width = max(len(f['values']) for f in fields)
            tab['data'] = np.array([list(f['values']) + [np.nan] * (width - len(f['values']))
                                    for f in fields], dtype=float).reshape(len(fields), width)
            tab['count'] = np.array([len(f['values']) for f in fields], dtype=np.int64)
        for name in fields[0]:
            if name not in ('joints', 'label', 'values'):
                tab[name] = np.array([f[name] for f in fields])
        out[key] = tab
    return out


#: Header stamps further than this from the log times are on another clock [s]. A recorder on
#: the same clock as the publishers logs a message within seconds of its stamp even when busy.
MIXED_TIME_BASE_S = 60.0


def _check_time_base(path, offsets):
    """
    Refuse a bag whose series are on different clocks (:class:`ReportError`).

    ``offsets`` maps topic -> ``sample time - log time`` [ns] of its messages (0 for unstamped
    ones, whose sample time is the log time). Within one clock every topic's median offset is
    about 0; a recorder on the wall clock that recorded publishers on ``/clock`` (``auv bag play
    --clock`` or ``bringup --sim-time`` in another shell) logs wall time beside simulation
    stamps, and a report on that mix spans 1.8e9 s with every error integral 0.
    """
    med = {t: float(np.median(v)) * 1e-9 for t, v in offsets.items()}
    if max(med.values()) - min(med.values()) <= MIXED_TIME_BASE_S:
        return
    groups = {}
    for t, d in sorted(med.items()):
        groups.setdefault(f'{d:+.3g} s', []).append(t)
    lines = '; '.join(f'{", ".join(ts)}: {d}' for d, ts in groups.items())
    raise ReportError(
        f'{path}: mixed time bases: sample times (header stamp, else log time) minus log time '
        f'are {lines}. The publishers ran on /clock (simulation time) while the '
        'recorder used the wall clock: record with `auv bag record --use-sim-time ...` (or '
        '`auv bringup --sim-time --record`), or report the played bag itself')


def load_run(path, namespace=None, reader=None, reference=False):
    """
    Read the series the report needs. Raises :class:`ReportError` if ground truth is absent.

    Only the fields used are read, straight from the CDR bytes
    (:mod:`auv_bringup_scripts.bag.cdr`), every message of a chunk at once with numpy
    (:meth:`BagReader.message_arrays`): a 10-minute bag loads in about a second. ``reader``: a
    :class:`BagReader` of ``path`` already opened (its summary is then not read twice).
    ``reference=True`` reads message by message instead (:func:`_read_series_reference`): the
    same :class:`RunData`, slowly; the tests check the two agree.
    """
    reader = BagReader(path) if reader is None else reader
    summ = reader.summary()
    if summ.damaged:  # a hole in the middle of the run: metrics across it would be wrong
        raise ReportError('; '.join(d.describe(path) for d in summ.damaged)
                          + ' (auv bag repair keeps the readable part)')
    names = set(summ.topics)
    gt_name = _find(names, topics.ODOM_GROUND_TRUTH, namespace)
    if gt_name is None:
        where = f' in namespace {namespace}' if namespace else ''
        raise ReportError(f'{path}: no {topics.ODOM_GROUND_TRUTH} topic{where} '
                          f'(topics: {", ".join(sorted(names)) or "none"})')
    ns = _namespace_of(gt_name, topics.ODOM_GROUND_TRUTH)
    want = {'gt': gt_name}
    for key, rel in (('odom', topics.ODOM), ('state', topics.ACTUATORS_STATE),
                     ('cmd', topics.ACTUATORS_CMD), ('debug', topics.debug_topic('depth')),
                     *((f'sp_{k}', v) for k, v in topics.SETPOINT_TOPICS.items())):
        if ns == '/':
            full = '/' + rel if '/' + rel in names else None
        else:
            full = _find(names, rel, ns)
        if full is not None:
            want[key] = full
    for key, full in want.items():
        tname = summ.topics[full].type
        expected = topics.TOPIC_TYPES.get(
            {'gt': topics.ODOM_GROUND_TRUTH, 'odom': topics.ODOM,
             'state': topics.ACTUATORS_STATE, 'cmd': topics.ACTUATORS_CMD,
             'debug': topics.debug_topic('depth')}.get(key, topics.SETPOINT_DEPTH))
        if tname != expected:
            raise ReportError(f'{path}: {full} has type {tname}, expected {expected}')

    read = _read_series_reference if reference else _read_series
    series = read(path, reader, want)
    if 'gt' not in series:
        raise ReportError(f'{path}: {gt_name} holds no messages')
    for tab in series.values():  # when each sample was taken: header stamp, else log time
        stamp = tab.get('stamp')
        tab['t'] = tab['log'] if stamp is None else np.where(stamp > 0, stamp, tab['log'])
    _check_time_base(path, {want[k]: tab['t'] - tab['log'] for k, tab in series.items()})
    t0 = min(int(tab['t'][0]) for tab in series.values())

    def secs(t_ns):
        return (t_ns - t0) * 1e-9

    def odo(tab):
        q = np.stack([tab['qw'], tab['qx'], tab['qy'], tab['qz']], axis=1).astype(float)
        phi, theta, psi = frames.quaternion_to_euler(q)
        return {'t': secs(tab['t']), 'x': tab['x'].astype(float), 'y': tab['y'].astype(float),
                'depth': tab['z'].astype(float), 'roll': np.asarray(phi),
                'pitch': np.asarray(theta), 'heading': np.asarray(psi),
                'speed': tab['u'].astype(float)}

    gt = odo(series['gt'])
    odom = odo(series['odom']) if 'odom' in series else {}
    sps = {}
    for k in topics.SETPOINT_TOPICS:
        tab = series.get(f'sp_{k}')
        sps[k] = Series.empty() if tab is None else \
            Series(secs(tab['t']), tab['value'].astype(float))

    def joints(tab):
        if tab is None:
            return {j: Series.empty() for j in frames.ALL_JOINTS}
        return {j: Series(secs(tab['t'][msg]), val.astype(float))
                for j, (msg, val) in tab['joints'].items()}

    act = joints(series.get('state'))
    cmd = joints(series.get('cmd'))
    dist, dname = None, ''
    tab = series.get('debug')
    if tab is not None:
        pick = [disturbance_label(lb.split(',') if lb else []) for lb in tab['labels']]
        col = np.array([-1 if i is None else i for i in pick], dtype=np.int64)[tab['label']]
        keep = (col >= 0) & (col < tab['count'])
        if keep.any():
            rows = np.nonzero(keep)[0]
            dist = Series(secs(tab['t'][rows]), tab['data'][rows, col[rows]].astype(float))
            last = tab['labels'][tab['label'][rows[-1]]]
            dname = last.split(',')[pick[tab['label'][rows[-1]]]]
    return RunData(path, ns, t0, gt, odom, sps, act, cmd, dist, dname)


def run_from_sim(res, path=''):
    """
    The :class:`RunData` of an ``auv sim`` run (:class:`auv_bringup_scripts.sim.SimResult`),
    as a recording of it would load: ground truth at every control period, each setpoint as its
    changes, the applied actuators and the controllers' commands; no measured odometry and no
    ESO debug (the result does not hold them). ``path`` names the run in the figure title.
    """
    from auv_bringup_scripts.sim import JOINT
    t = np.asarray(res.t, dtype=float)
    gt = {'t': t, 'x': res.position[:, 0], 'y': res.position[:, 1], 'depth': res.position[:, 2],
          'roll': res.euler[:, 0], 'pitch': res.euler[:, 1], 'heading': res.euler[:, 2],
          'speed': res.nu[:, 0]}
    sps = {}
    for k in topics.SETPOINT_TOPICS:
        ref = np.asarray(res.setpoint[k], dtype=float)
        at = np.searchsorted(t, M.steps(t, ref))
        sps[k] = Series(t[at], ref[at])
    act = {j: Series(t, np.asarray(res.actuator[j], dtype=float)) for j in frames.ALL_JOINTS}
    cmd = {JOINT[k]: Series(t, np.asarray(v, dtype=float)) for k, v in res.command.items()}
    return RunData(path, '/', 0, gt, {}, sps, act, cmd)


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


def plot_report(run, mets, path, title=None):
    """The one-run report figure (PNG at ``path``)."""
    plot_runs([(None, run, mets)], path, title=title)


def plot_runs(items, path, title=None):
    """Report figure of one or several runs, ``items`` = [(label, run, mets)], saved as PNG."""
    import matplotlib.pyplot as plt
    fig = report_figure(items, title=title)
    fig.savefig(path, dpi=90)
    plt.close(fig)


def report_figure(items, title=None):
    """
    The matplotlib figure of :func:`plot_runs`. One run: ground truth, measurement and
    commands in fixed colours; several: one colour per run (ground truth and applied actuator),
    a legend naming each run and a metrics table with a row per run and loop.
    """
    import matplotlib
    matplotlib.use('Agg', force=True)
    import matplotlib.pyplot as plt
    deg, rpm = 180 / math.pi, 60 / (2 * math.pi)
    multi = len(items) > 1
    colours = plt.rcParams['axes.prop_cycle'].by_key()['color']
    if multi:
        rows = multi_metrics_rows([(label, m) for label, _r, m in items])
    else:
        rows = metrics_rows(items[0][2])
    table_h = 0.9 * max(1.0, len(rows) / 8.0)
    fig = plt.figure(figsize=(13, 17.6 + 1.6 * table_h))
    gs = fig.add_gridspec(6, 2, height_ratios=[1, 1, 1, 1, 1.25, table_h], hspace=0.45,
                          wspace=0.22)
    t_end = max(float(r.gt['t'][-1]) for _l, r, _m in items)

    def panel(r, c, ylabel, ttl):
        ax = fig.add_subplot(gs[r, c])
        ax.set_title(ttl, fontsize=10)
        ax.set_ylabel(ylabel)
        ax.set_xlabel('t [s]')
        ax.grid(True, alpha=0.3)
        return ax

    def setpoint(ax, key, scale=1.0):
        drawn = []
        for k, (label, run, _m) in enumerate(items):
            sp = run.setpoints[key]
            if not len(sp):
                continue
            ts = np.concatenate((sp.t, [max(t_end, sp.t[-1])]))
            vs = np.concatenate((sp.v, [sp.v[-1]])) * scale
            if any(len(d[0]) == len(ts) and np.allclose(d[0], ts) and np.allclose(d[1], vs)
                   for d in drawn):
                continue  # the same setpoint sequence as a run already drawn
            colour = 'k' if not drawn else colours[k % len(colours)]
            name = 'setpoint' if not drawn else f'setpoint ({label})'
            ax.step(ts, vs, where='post', color=colour, ls='--', lw=1, label=name)
            drawn.append((ts, vs))

    def truth(ax, key, scale=1.0, unwrap=False):
        for k, (label, run, _m) in enumerate(items):
            v = np.unwrap(run.gt[key]) if unwrap else run.gt[key]
            ax.plot(run.gt['t'], v * scale, color=colours[k % len(colours)], lw=1.2,
                    label=label if multi else 'ground truth')

    def joint(ax, j, scale):
        seen = False
        for k, (label, run, _m) in enumerate(items):
            s, c = run.actuators.get(j), run.commands.get(j)
            if not multi and c is not None and len(c):
                ax.plot(c.t, c.v * scale, color='tab:orange', lw=0.8, alpha=0.7, label='command')
                seen = True
            if (s is None or not len(s)) and multi:
                s = c  # the command stands in for a state that was not recorded
            if s is not None and len(s):
                ax.plot(s.t, s.v * scale, color=colours[k % len(colours)], lw=1,
                        label=label if multi else 'actual')
                seen = True
        if not seen:
            ax.text(0.5, 0.5, 'not recorded', ha='center', va='center', transform=ax.transAxes)

    ax = panel(0, 0, 'depth [m]', 'depth vs setpoint')
    if not multi and items[0][1].odom:
        odom = items[0][1].odom
        ax.plot(odom['t'], odom['depth'], color='tab:gray', lw=0.6, alpha=0.6, label='measured')
    truth(ax, 'depth')
    setpoint(ax, 'depth')
    ax.invert_yaxis()
    ax.legend(fontsize=8)
    ax = panel(0, 1, 'pitch [deg]', 'pitch θ')
    truth(ax, 'pitch', deg)
    if multi:
        ax.legend(fontsize=8)
    ax = panel(1, 0, 'stern plane [deg]', 'stern plane δs' + (' (applied)' if multi else ''))
    joint(ax, frames.JOINT_STERN_PLANE, deg)
    ax.legend(fontsize=8)
    ax = panel(1, 1, 'surge speed [m/s]', 'speed vs setpoint')
    truth(ax, 'speed')
    setpoint(ax, 'speed')
    ax.legend(fontsize=8)
    ax = panel(2, 0, 'propeller [rpm]', 'propeller shaft speed n')
    joint(ax, frames.JOINT_PROPELLER, rpm)
    ax = panel(2, 1, 'heading [deg]', 'heading ψ vs setpoint')
    truth(ax, 'heading', deg, unwrap=True)
    setpoint(ax, 'heading', deg)
    ax.legend(fontsize=8)
    ax = panel(3, 0, 'rudder [deg]', 'rudder δr')
    joint(ax, frames.JOINT_RUDDER, deg)
    names = sorted({r.disturbance_name for _l, r, _m in items if r.disturbance is not None})
    ax = panel(3, 1, 'estimate', 'depth ESO total disturbance ' +
               (f'({", ".join(names)})' if names else ''))
    for k, (label, run, _m) in enumerate(items):
        if run.disturbance is not None:
            ax.plot(run.disturbance.t, run.disturbance.v,
                    color=colours[k % len(colours)] if multi else 'tab:red', lw=1,
                    label=label if multi else None)
    if not names:
        ax.text(0.5, 0.5, 'depth_controller/debug not recorded', ha='center', va='center',
                transform=ax.transAxes)
    elif multi:
        ax.legend(fontsize=8)
    ax = panel(4, 0, 'north x [m]', 'track (north/east, world_ned)')
    ax.set_xlabel('east y [m]')
    for k, (label, run, _m) in enumerate(items):
        colour = colours[k % len(colours)]
        ax.plot(run.gt['y'], run.gt['x'], color=colour, lw=1.2,
                label=label if multi else 'ground truth')
        if len(run.gt['x']):
            ax.plot(run.gt['y'][:1], run.gt['x'][:1], 'o', color=colour, ms=5)
            ax.plot(run.gt['y'][-1:], run.gt['x'][-1:], 's', color=colour, ms=5)
    ax.set_aspect('equal', adjustable='datalim')
    ax.legend(fontsize=8, title='o start, ▪ end', title_fontsize=8)
    ax = panel(4, 1, 'depth [m]', 'depth along the track')
    ax.set_xlabel('distance travelled [m]')
    for k, (label, run, _m) in enumerate(items):
        ax.plot(track_distance(run), run.gt['depth'], color=colours[k % len(colours)], lw=1.2,
                label=label if multi else None)
    ax.invert_yaxis()
    if multi:
        ax.legend(fontsize=8)
    ax = fig.add_subplot(gs[5, :])
    ax.axis('off')
    tab = ax.table(cellText=rows, cellLoc='center', bbox=[0.0, 0.0, 1.0, 0.92])
    tab.auto_set_font_size(False)
    tab.set_fontsize(9)
    heads = set(_header_rows(rows))
    for (r, _c), cell in tab.get_celld().items():
        if r in heads:
            cell.set_facecolor('#dde6f0')
            cell.get_text().set_fontweight('bold')
    ax.set_title('metrics (ground truth; largest setpoint step for overshoot/settling)',
                 fontsize=10)
    if title is None:
        title = ('auv-adrc run report: ' + items[0][1].path if not multi else
                 'auv-adrc run comparison: ' + ' vs '.join(label for label, _r, _m in items))
    fig.suptitle(title, fontsize=12, y=0.995)
    fig.subplots_adjust(top=0.95, bottom=0.03)
    return fig
