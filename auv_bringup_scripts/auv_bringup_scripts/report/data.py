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
A run's time series from an MCAP file (:func:`load_run`) or an ``auv sim`` result
(:func:`run_from_sim`): :class:`RunData`, on one time base.

Works on files of the ROS recorder and of ``auv sim`` (same topics and types). All times are the
messages' ``log_time`` relative to the first message of the run, so every series shares one time
base whichever clock wrote the file; a file whose header stamps and log times come from
different clocks is refused. Only the fields used are read, straight from the CDR bytes.
"""
import dataclasses
from typing import Dict, Optional

from auv_adrc_controller import metrics as M
from auv_bringup_scripts.bag import cdr
from auv_bringup_scripts.bag.errors import BagError
from auv_bringup_scripts.bag.reader import BagReader
from auv_msgs_py import frames, topics

import numpy as np

__all__ = ['RunData', 'Series', 'ReportError', 'load_run', 'run_from_sim', 'fin_limits',
           'disturbance_label', 'vehicle_namespaces']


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
