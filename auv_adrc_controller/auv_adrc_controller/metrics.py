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
Control-performance metrics on sampled time series (pure numpy; no ROS, no files).

The one metrics module: ``auv report``, ``auv sim`` (both backends), the tuner, the loop studies
of :mod:`auv_adrc_controller.loops` and the benchmarks use it, so every consumer computes the same
numbers with the same meaning. Conventions:

* ``t`` in seconds (strictly increasing after :func:`clean_series`), ``y`` the response, ``ref``
  the reference sampled at the same instants (zero-order hold of the setpoint topic, see
  :func:`hold`). Integrals use the trapezoidal rule.
* A *step* is a change of ``ref``; :func:`step_metrics` evaluates the response to one step, from
  ``t_step`` to the end of the window (the caller cuts the window at the next step, see
  :func:`steps`).
* Overshoot is the excursion beyond the final reference in the step's direction, in percent of
  the step size; settling time is the time after ``t_step`` from which ``|y - ref_final|`` stays
  within ``band_pct`` % of the step size (or ``band_abs``, whichever is larger) until the end of
  the window; ``nan`` if it never settles. The loops' ``band_abs`` is their registry entry
  (:data:`auv_msgs_py.loops.REGISTRY` ``settle_band``).
* Actuator effort (:func:`actuator_metrics`): ``total_variation`` and ``rate_rms`` of the
  *applied* actuator value (``actuators/state``, after servo dynamics); ``saturated_pct`` /
  ``saturated_s``: share of samples / seconds the **applied value** sits at its limit;
  ``cmd_saturated_pct``: share of the controller's **commands** at or beyond the limit (a command
  can saturate while the servo is still on its way). One name, one meaning, everywhere.
"""
import math

from auv_msgs_py import frames

import numpy as np

__all__ = ['clean_series', 'hold', 'wrap_angle', 'iae', 'itae', 'ise', 'step_metrics', 'steps',
           'per_step_metrics', 'tracking_metrics', 'total_variation', 'saturated_pct',
           'saturated_time', 'rate_rms', 'actuator_metrics']


def clean_series(t, *ys):
    """Sort by time, drop duplicate instants and non-finite samples; returns arrays."""
    t = np.asarray(t, dtype=float)
    arrs = [np.asarray(y, dtype=float) for y in ys]
    if any(a.shape != t.shape for a in arrs):
        raise ValueError('all series must have the same length as t')
    ok = np.isfinite(t)
    for a in arrs:
        ok &= np.isfinite(a)
    order = np.argsort(t[ok], kind='stable')
    t = t[ok][order]
    arrs = [a[ok][order] for a in arrs]
    if t.size:
        keep = np.concatenate(([True], np.diff(t) > 0))
        t = t[keep]
        arrs = [a[keep] for a in arrs]
    return (t, *arrs)


def hold(t_query, t_events, values, before=np.nan):
    """Zero-order hold: the last value of ``values`` at or before each ``t_query``."""
    t_query = np.asarray(t_query, dtype=float)
    t_events = np.asarray(t_events, dtype=float)
    values = np.asarray(values, dtype=float)
    if t_events.size == 0:
        return np.full(t_query.shape, before, dtype=float)
    order = np.argsort(t_events, kind='stable')
    t_events, values = t_events[order], values[order]
    idx = np.searchsorted(t_events, t_query, side='right') - 1
    out = np.where(idx >= 0, values[np.clip(idx, 0, None)], before)
    return out.astype(float)


def wrap_angle(a):
    """Angle(s) wrapped to [-pi, pi) as a float array (:func:`auv_msgs_py.frames.wrap_angle`)."""
    return np.asarray(frames.wrap_angle(np.asarray(a, dtype=float)), dtype=float)


def _trapz(y, t):
    if len(t) < 2:
        return 0.0
    return float(np.sum(0.5 * (y[1:] + y[:-1]) * np.diff(t)))


def iae(t, e):
    """Integral of the absolute error."""
    return _trapz(np.abs(np.asarray(e, dtype=float)), np.asarray(t, dtype=float))


def ise(t, e):
    """Integral of the squared error."""
    e = np.asarray(e, dtype=float)
    return _trapz(e * e, np.asarray(t, dtype=float))


def itae(t, e, t0=None):
    """Integral of time-weighted absolute error, time measured from ``t0`` (default ``t[0]``)."""
    t = np.asarray(t, dtype=float)
    if t.size == 0:
        return 0.0
    t0 = t[0] if t0 is None else t0
    return _trapz((t - t0) * np.abs(np.asarray(e, dtype=float)), t)


def step_metrics(t, y, ref, t_step=None, y0=None, band_pct=2.0, band_abs=0.0, angle=False):
    """
    Metrics of the response ``y`` to the reference step at ``t_step`` (default ``t[0]``).

    Returns ``dict(iae, itae, ise, overshoot_pct, settling_s, rise_s, final_error, step,
    t_step, duration_s)``. ``y0`` is the starting value (default: ``y`` at ``t_step``); the final
    reference is ``ref[-1]``. ``angle=True`` wraps errors to [-pi, pi) (headings).
    """
    t, y, ref = clean_series(t, y, ref)
    nan = float('nan')
    if t.size == 0:
        return {'iae': nan, 'itae': nan, 'ise': nan, 'overshoot_pct': nan, 'settling_s': nan,
                'rise_s': nan, 'final_error': nan, 'step': nan, 't_step': nan, 'duration_s': 0.0}
    t_step = float(t[0]) if t_step is None else float(t_step)
    m = t >= t_step
    t, y, ref = t[m], y[m], ref[m]
    if t.size == 0:
        return step_metrics([], [], [])
    e = ref - y
    if angle:
        e = wrap_angle(e)
        y = ref - e  # response unwrapped around the reference
    r_final = float(ref[-1])
    y_start = float(y[0]) if y0 is None else float(y0)
    step = r_final - y_start
    if angle:
        step = float(wrap_angle(step))
    out = {'iae': iae(t, e), 'itae': itae(t, e, t_step), 'ise': ise(t, e),
           'final_error': float(e[-1]), 'step': float(step), 't_step': t_step,
           'duration_s': float(t[-1] - t_step)}
    mag = abs(step)
    if mag < 1e-12:
        out.update(overshoot_pct=0.0, settling_s=0.0, rise_s=0.0)
        return out
    direction = math.copysign(1.0, step)
    beyond = direction * (y - r_final)
    out['overshoot_pct'] = float(max(0.0, beyond.max()) / mag * 100.0)
    band = max(band_pct / 100.0 * mag, band_abs)
    outside = np.abs(y - r_final) > band
    if not outside.any():
        out['settling_s'] = 0.0
    elif outside[-1]:
        out['settling_s'] = nan
    else:
        last_out = int(np.nonzero(outside)[0][-1])
        out['settling_s'] = float(t[last_out + 1] - t_step)
    # 10 % -> 90 % rise time
    progress = direction * (y - y_start) / mag
    i10 = np.nonzero(progress >= 0.1)[0]
    i90 = np.nonzero(progress >= 0.9)[0]
    out['rise_s'] = float(t[i90[0]] - t[i10[0]]) if i10.size and i90.size else nan
    return out


def steps(t, ref, min_change=1e-9):
    """Times at which ``ref`` changes (the first sample counts as a step if ``ref`` is finite)."""
    t = np.asarray(t, dtype=float)
    ref = np.asarray(ref, dtype=float)
    if t.size == 0:
        return []
    a, b = ref[:-1], ref[1:]
    with np.errstate(invalid='ignore'):  # inf - inf: not finite, decided by isfinite below
        change = np.isfinite(b) & (~np.isfinite(a) | (np.abs(b - a) > min_change))
    first = [float(t[0])] if np.isfinite(ref[0]) else []
    return first + t[1:][change].tolist()


def per_step_metrics(t, y, ref, band_pct=2.0, band_abs=0.0, angle=False):
    """
    :func:`step_metrics` of every setpoint step of a run, each over its own window (from
    its change of ``ref`` to the next one), in time order; windows of fewer than two samples
    where ``ref`` and ``y`` are defined are left out. Each dict also holds ``ref``, the
    setpoint of the window.
    """
    t, y, ref = np.asarray(t, float), np.asarray(y, float), np.asarray(ref, float)
    ok = np.isfinite(ref) & np.isfinite(y) & np.isfinite(t)
    t, y, ref = t[ok], y[ok], ref[ok]
    times = steps(t, ref)
    out = []
    for k, ts in enumerate(times):
        te = times[k + 1] if k + 1 < len(times) else np.inf
        w = (t >= ts) & (t < te)
        if w.sum() < 2:
            continue
        m = step_metrics(t[w], y[w], ref[w], t_step=ts, band_pct=band_pct, band_abs=band_abs,
                         angle=angle)
        m['ref'] = float(ref[w][-1])
        out.append(m)
    return out


def tracking_metrics(t, y, ref, band_pct=2.0, band_abs=0.0, angle=False):
    """
    Whole-run metrics of a tracking loop: IAE/ISE over every sample where ``ref`` is defined,
    plus step metrics of the *largest* setpoint step (overshoot, settling, rise).
    """
    t, y, ref = np.asarray(t, float), np.asarray(y, float), np.asarray(ref, float)
    ok = np.isfinite(ref) & np.isfinite(y) & np.isfinite(t)
    t, y, ref = t[ok], y[ok], ref[ok]
    e = wrap_angle(ref - y) if angle else ref - y
    out = {'iae': iae(t, e), 'ise': ise(t, e), 'itae': itae(t, e),
           'rms_error': float(np.sqrt(np.mean(e * e))) if e.size else float('nan'),
           'max_abs_error': float(np.max(np.abs(e))) if e.size else float('nan'), 'n_steps': 0}
    out['n_steps'] = len(steps(t, ref))
    best = None
    for m in per_step_metrics(t, y, ref, band_pct=band_pct, band_abs=band_abs, angle=angle):
        if best is None or abs(m['step']) > abs(best['step']):
            best = m
    if best is None:
        best = {'overshoot_pct': float('nan'), 'settling_s': float('nan'), 'rise_s': float('nan'),
                'step': float('nan'), 't_step': float('nan')}
    out.update(overshoot_pct=best['overshoot_pct'], settling_s=best['settling_s'],
               rise_s=best['rise_s'], step=best['step'], t_step=best['t_step'])
    return out


def total_variation(u):
    """Sum of |u[k+1] - u[k]|: actuator activity (chattering shows up here)."""
    u = np.asarray(u, dtype=float)
    u = u[np.isfinite(u)]
    return float(np.sum(np.abs(np.diff(u)))) if u.size > 1 else 0.0


def saturated_pct(u, limit, tol=1e-3):
    """Percent of samples with ``|u| >= limit * (1 - tol)``."""
    u = np.asarray(u, dtype=float)
    u = u[np.isfinite(u)]
    if u.size == 0:
        return 0.0
    return float(np.mean(np.abs(u) >= abs(limit) * (1.0 - tol)) * 100.0)


def saturated_time(t, u, limit, tol=1e-3):
    """Seconds spent at the limit (each sample holds until the next one)."""
    t, u = clean_series(t, u)
    if t.size < 2:
        return 0.0
    sat = np.abs(u[:-1]) >= abs(limit) * (1.0 - tol)
    return float(np.sum(np.diff(t)[sat]))


def rate_rms(t, u):
    """RMS of the sample-to-sample rate ``du/dt`` [unit/s]."""
    t, u = clean_series(t, u)
    if t.size < 2:
        return 0.0
    return float(np.sqrt(np.mean((np.diff(u) / np.diff(t)) ** 2)))


def actuator_metrics(t, applied, limit, command=None):
    """
    Effort of one actuator (see the module docstring for the meaning of each name).

    ``applied``: the actuator value after servo dynamics sampled at ``t``; ``limit``: its
    symmetric limit (``Remus100Params.joint_limit``); ``command``: the controller's commands (any
    sampling), for ``cmd_saturated_pct``.
    """
    out = {'total_variation': total_variation(applied), 'rate_rms': rate_rms(t, applied),
           'saturated_pct': saturated_pct(applied, limit),
           'saturated_s': saturated_time(t, applied, limit), 'limit': float(limit)}
    if command is not None:
        out['cmd_saturated_pct'] = saturated_pct(command, limit)
    return out
