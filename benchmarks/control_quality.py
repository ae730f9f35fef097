"""Control-quality benchmark: TDs, depth/speed/heading loops, real-time factor, Monte Carlo.

Usage::

    python benchmarks/control_quality.py                 # full run (prints tables)
    python benchmarks/control_quality.py --quick         # short smoke run
    python benchmarks/control_quality.py --out r.json    # also write JSON

Sections (metric definitions: reference section 5, :mod:`auv_adrc_controller.metrics`):

* ``td`` -- the three tracking differentiators on the same noisy references, dt = 0.01 s:
  a unit step at t = 1 s and a sine ``sin(0.5 t)`` (A = 1, omega = 0.5 rad/s), both with white
  noise sigma = 0.01 added per sample (seed 1). Equal design: small-signal bandwidth
  omega = 5 rad/s (linear ``r = 5``; fhan ``h0 = 1/omega``, whose near-origin poles are at
  ``1 - h/h0``; improved ``omega = 5``) and equal acceleration bound ``r = 10`` (fhan, improved).
  ``fhan_classic`` (h0 = 5 dt, Han's usual choice) is shown for information only.
  ``deriv_rms_error`` = RMS(x2 - dv/dt) after the transient (step: t >= 6 s, sine: t >= 5 s);
  ``tracking_lag_s``: step -- time from the step to x1 = 0.5; sine -- delay of x1 behind the
  true sine from a least-squares sine fit at the known frequency (reference section 5, "phase
  lag from the fitted sine"); ``steady_tv`` = total variation of x2 over the same window.
* ``depth`` -- ``auv sim``'s own loop (:func:`auv_bringup_scripts.sim.run`) with sensor noise
  (depth sigma 0.02 m; attitude 0.002 rad, rate 0.002 rad/s, velocity 0.01 m/s as the shipped
  ``disturbed_step_10m``), a 0.3 m/s current (north-east, 45 deg) and a fixed +30 % hydrodynamic
  mismatch (``mismatch: 1.3``): ``step_10m`` (0 -> 10 m), ``staircase`` (0 -> 5 -> 10 -> 15 -> 8 m
  every 60 s) and ``sine`` (10 + 3 sin(2 pi t / 80) m, setpoint updated every 0.5 s; overshoot
  and settling are not defined for it and reported as null). Controllers ``adrc_improved``,
  ``adrc_fhan``, ``ladrc``, ``adrc_rate`` (rate-aided ESO), ``pid`` with the tuned defaults of
  ``auv_adrc_controller/config/tuned_gains.yaml`` on every loop (``--untuned``: model-derived
  defaults). The tuner never saw these scenarios nor these conditions (it tunes under noise,
  x0.75 / x1.25 mismatch and 0.22 m/s currents, every family within one actuator budget:
  :mod:`auv_bringup_scripts.sim.tuning`).
* ``speed``, ``heading`` -- a step each (1.0 -> 1.5 m/s; 0 -> 45 deg) with the same disturbances.
  ``fin_tv_rad``/``fin_rate_rms`` are those of the loop's own actuator (propeller: rad/s).
* ``closed_loop_rtf`` -- simulated s per wall s of one vehicle, full model, three ADRC loops,
  control period 0.01 s, on the compiled closed loop (``fastsim.simulate``, the loop ``auv sim``
  runs for noise-free scenarios); ``closed_loop_rtf_readable`` the same scenario through the
  readable classes step by step (``sim.run(backend='python')``).
* ``rtf_noise`` -- the same closed loop on the disturbed 10 m step with the sensor noise on
  (``sim.run``, compiled backend; median of 5 runs).
* ``monte_carlo`` -- N runs (default 500) per controller of the disturbed 0 -> 10 m step (100 s;
  60 s with ``--quick``), run ``k`` with every hydrodynamic coefficient drawn with a +-30 %
  spread (``mismatch: {spread: 0.3, seed: k}``), a random constant current (U(0, 0.3) m/s from
  a uniform direction) and the sensor noise with seed ``k``; the same N scenarios for every
  controller, on the compiled closed loop.

Targets (:mod:`targets` rows, ids ``control_quality.*``): the scoreboard of issue 13, for the
paper's family ``adrc_improved`` (ids unprefixed) and for ``adrc_rate``
(``control_quality.adrc_rate.*``), each against the PID baseline in the same run, both families
tuned by the same noise-aware procedure within the same actuator budget: depth and heading IAE
ratio on the disturbed steps (<= 0.8), fin travel ratio on those two runs (<= 1.05), p95 depth
IAE ratio over the Monte Carlo (<= 0.8), stable fraction (== 1), overshoot on the disturbed step
(<= 2 %); and ``rtf_noise`` >= 3000. They are evaluated as measured, nothing here is adjusted to
make a target pass, and the exit code is 1 when any fails. The TD section is information: the
TD targets are ``benchmarks/td_tradeoff.py``'s (at equal lag, not at one equal design). The
gains are the tuned ones: when the tuned-gains file cannot be loaded (missing, unreadable, a
family or loop absent) the run stops with the target ``control_quality.tuned_gains`` failed and
the reason, instead of running with other gains.
"""
from __future__ import annotations

import argparse
import json
import math
import os
import sys
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)

import targets as T  # noqa: E402
from auv_bringup_scripts.sim.tuning import SENSOR_NOISE  # noqa: E402 (the disturbed levels)
from auv_msgs_py.loops import LOOP_JOINT  # noqa: E402
RESULTS = os.path.join(HERE, 'results')
CONTROLLERS = ('adrc_improved', 'adrc_fhan', 'ladrc', 'adrc_rate', 'pid')
#: The ADRC families the scoreboard's targets are evaluated for: the paper's (improved TD) and
#: the rate-aided one; each against the PID baseline.
SCORED = ('adrc_improved', 'adrc_rate')
CELL_KEYS = ('iae', 'itae', 'overshoot_pct', 'settling_s', 'fin_tv_rad', 'fin_rate_rms',
             'saturated_pct', 'stable')


# ---- TD ---------------------------------------------------------------------------------------
TD_DT = 0.01
TD_SIGMA = 0.01
TD_OMEGA = 5.0
TD_R = 10.0
SINE_W = 0.5


def _td_objects():
    from auv_adrc_controller.td import FhanTD, ImprovedTD, LinearTD
    return {'linear': LinearTD(TD_OMEGA), 'fhan': FhanTD(TD_R, 1.0 / TD_OMEGA),
            'improved': ImprovedTD(TD_R, TD_OMEGA), 'fhan_classic': FhanTD(TD_R, 5 * TD_DT)}


def _lag_sine_fit(t, x, omega):
    """Delay [s] of ``x`` behind ``sin(omega t)``: least-squares fit ``a sin + b cos + c``."""
    A = np.column_stack([np.sin(omega * t), np.cos(omega * t), np.ones_like(t)])
    a, b, _ = np.linalg.lstsq(A, x, rcond=None)[0]
    return float(math.atan2(-b, a) / omega)


def bench_td(quick=False):
    from auv_adrc_controller.metrics import total_variation
    rng = np.random.default_rng(1)
    dt = TD_DT
    signals = {}
    t = np.arange(0.0, 12.0 if quick else 16.0, dt)
    v_true = (t >= 1.0).astype(float)
    signals['step'] = dict(t=t, v_true=v_true, dv_true=np.zeros_like(t),
                           v=v_true + TD_SIGMA * rng.standard_normal(t.size), t0=6.0)
    t = np.arange(0.0, 20.0 if quick else 40.0, dt)
    v_true = np.sin(SINE_W * t)
    signals['sine'] = dict(t=t, v_true=v_true, dv_true=SINE_W * np.cos(SINE_W * t),
                           v=v_true + TD_SIGMA * rng.standard_normal(t.size), t0=5.0)
    out = {'config': {'dt': dt, 'sigma': TD_SIGMA, 'omega': TD_OMEGA, 'r': TD_R,
                      'sine_omega': SINE_W, 'sine_amplitude': 1.0, 'step_at_s': 1.0,
                      'fhan_h0': 1.0 / TD_OMEGA, 'fhan_classic_h0': 5 * dt}}
    for sig, d in signals.items():
        d['td'] = {}
        out[sig] = {}
        for name, td in _td_objects().items():
            td.reset(d['v'][0], 0.0)
            x1 = np.empty(d['t'].size)
            x2 = np.empty(d['t'].size)
            for k, vk in enumerate(d['v']):
                x1[k], x2[k] = td.update(vk, dt)
            d['td'][name] = (x1, x2)
            w = d['t'] >= d['t0']
            if sig == 'step':
                idx = np.nonzero(x1 >= 0.5)[0]
                lag = float(d['t'][idx[0]] - 1.0) if idx.size else float('nan')
            else:
                lag = _lag_sine_fit(d['t'][w], x1[w], SINE_W)
            out[sig][name] = {
                'deriv_rms_error': float(np.sqrt(np.mean((x2[w] - d['dv_true'][w]) ** 2))),
                'tracking_lag_s': lag,
                'steady_tv': total_variation(x2[w]),
                'peak_x2': float(np.max(np.abs(x2))),
            }
    return out, signals


# ---- closed-loop scenarios --------------------------------------------------------------------
_DIST = {'current': {'north': 0.3 * math.cos(math.pi / 4), 'east': 0.3 * math.sin(math.pi / 4)},
         'noise': dict(SENSOR_NOISE), 'mismatch': 1.3, 'seed': 7}


def depth_scenarios(quick=False):
    f = 0.5 if quick else 1.0
    sine_T = 80.0
    dur_sine = 160.0 * f
    sine_sp = [{'t': 0.0, 'depth': 10.0, 'speed': 1.5, 'heading_deg': 0.0}]
    sine_sp += [{'t': float(tk), 'depth': float(10.0 + 3.0 * math.sin(2 * math.pi * tk / sine_T))}
                for tk in np.arange(0.5, dur_sine, 0.5)]
    stair = [{'t': 0.0, 'depth': 5.0, 'speed': 1.5, 'heading_deg': 0.0}]
    stair += [{'t': 60.0 * f * i, 'depth': d} for i, d in ((1, 10.0), (2, 15.0), (3, 8.0))]
    return {
        'step_10m': {**_DIST, 'name': 'step_10m', 'duration': 120.0 * f,
                     'initial': {'depth': 0.0, 'speed': 1.5},
                     'setpoints': [{'t': 0.0, 'depth': 10.0, 'speed': 1.5, 'heading_deg': 0.0}]},
        'staircase': {**_DIST, 'name': 'staircase', 'duration': 240.0 * f,
                      'initial': {'depth': 0.0, 'speed': 1.5}, 'setpoints': stair},
        'sine': {**_DIST, 'name': 'sine', 'duration': dur_sine,
                 'initial': {'depth': 10.0, 'speed': 1.5}, 'setpoints': sine_sp},
    }


def speed_heading_scenarios(quick=False):
    f = 0.5 if quick else 1.0
    return {
        'speed': {**_DIST, 'name': 'speed_step', 'duration': 60.0 * f,
                  'initial': {'depth': 5.0, 'speed': 1.0},
                  'setpoints': [{'t': 0.0, 'speed': 1.5, 'depth': 5.0, 'heading_deg': 0.0}]},
        'heading': {**_DIST, 'name': 'heading_step', 'duration': 60.0 * f,
                    'initial': {'depth': 5.0, 'speed': 1.5},
                    'setpoints': [{'t': 0.0, 'speed': 1.5, 'depth': 5.0, 'heading_deg': 45.0}]},
    }


class TunedGainsError(Exception):
    """The tuned gains the benchmark is defined with could not be loaded."""


def load_tuned_gains(path=None):
    """family -> loop -> tuned flat parameters from ``path`` (default: the shipped
    ``auv_adrc_controller/config/tuned_gains.yaml``). Raises :class:`TunedGainsError` with the
    reason when the file is missing, unreadable, or lacks a family or loop: the tables below are
    defined with the tuned gains, so the benchmark does not fall back to other gains."""
    import yaml

    from auv_adrc_controller.runtime import default_tuned_path, load_tuned, tuned_overrides
    path = path or default_tuned_path()
    if not os.path.isfile(path):
        raise TunedGainsError(f'{path}: no such file')
    try:
        load_tuned(path)
        gains = {fam: {kind: tuned_overrides(fam, kind, path) for kind in LOOPS}
                 for fam in CONTROLLERS}
    except (OSError, ValueError, yaml.YAMLError) as exc:
        raise TunedGainsError(f'{path}: {exc}') from None
    missing = [f'{fam}.{kind}' for fam, loops in gains.items() for kind, g in loops.items()
               if not g]
    if missing:
        raise TunedGainsError(f'{path}: no tuned gains for {", ".join(missing)}')
    return gains


LOOPS = ('speed', 'depth', 'heading')


def family_overrides(family, tuned=None):
    """loop -> flat parameters of ``family``: its gains from ``tuned`` (the result of
    :func:`load_tuned_gains`), or the model-derived defaults when ``tuned`` is None."""
    from auv_bringup_scripts.sim import tuning
    return {kind: {**tuning.derived_values(family, kind), **(tuned or {}).get(family, {}).get(
        kind, {})} for kind in LOOPS}


_SERIES = {'depth': 'depth', 'speed': 'speed', 'heading': 'heading'}


def cell(res, kind, periodic=False):
    m = res.metrics()
    tm = m.get(kind) or {}
    j = m[LOOP_JOINT[kind]]
    c = {'iae': tm.get('iae', float('nan')), 'itae': tm.get('itae', float('nan')),
         'overshoot_pct': float('nan') if periodic else tm.get('overshoot_pct', float('nan')),
         'settling_s': float('nan') if periodic else tm.get('settling_s', float('nan')),
         'fin_tv_rad': j['total_variation'], 'fin_rate_rms': j['rate_rms'],
         'saturated_pct': j['saturated_pct'], 'stable': bool(res.stable)}
    return c


def bench_loops(scenarios, kind, tuned=None, keep=None):
    from auv_bringup_scripts import sim
    out = {}
    for sname, d in scenarios.items():
        scn = sim.scenario_from_dict(d)
        out[sname] = {}
        for fam in CONTROLLERS:
            res = sim.run(scn, overrides=family_overrides(fam, tuned))
            out[sname][fam] = cell(res, kind, periodic=sname == 'sine')
            out[sname][fam]['wall_s'] = res.wall_s
            if keep is not None:
                keep.setdefault(sname, {})[fam] = res
    return out


def bench_rtf(quick=False, tuned=None):
    from auv_bringup_scripts.sim import fast as fastsim
    from auv_bringup_scripts import sim
    d = {'name': 'rtf', 'duration': 10.0 if quick else 30.0, 'period': 0.01, 'dt': 0.005,
         'initial': {'speed': 1.5},
         'setpoints': [{'t': 0.0, 'depth': 10.0, 'speed': 1.5, 'heading_deg': 30.0}]}
    scn = sim.scenario_from_dict(d)
    ov = family_overrides('adrc_improved', tuned)
    r = sim.run(scn, overrides=ov, backend='python')   # the readable classes, step by step
    fastsim.simulate(scn, ov)                     # compile (cached) before timing
    t0 = time.perf_counter()
    rf = fastsim.simulate(scn, ov)                # the compiled closed loop (auv sim's fast path)
    wall_fast = time.perf_counter() - t0
    return {'closed_loop_rtf': rf.rtf, 'closed_loop_rtf_readable': r.rtf,
            'closed_loop_rtf_fast': rf.rtf,
            'closed_loop_rtf_fast_incl_setup': float(d['duration'] / wall_fast),
            'sim_s': d['duration'], 'plant_dt': 0.005, 'control_period': 0.01}


def monte_carlo_scenarios(n, quick=False):
    """The Monte Carlo's ``n`` disturbed 10 m steps: run ``k`` draws every hydrodynamic
    coefficient with a +-30 % spread (``mismatch: {spread: 0.3, seed: k}``), a constant current
    of U(0, 0.3) m/s from a uniform direction, and the disturbed scenarios' sensor noise with
    noise seed ``k``; one random stream (seed 2024) draws the currents."""
    rng = np.random.default_rng(2024)
    out = []
    for k in range(n):
        ang, spd = rng.uniform(0, 2 * math.pi), rng.uniform(0.0, 0.3)
        out.append({'name': f'mc_step_10m_{k}', 'duration': 60.0 if quick else 100.0,
                    'initial': {'depth': 0.0, 'speed': 1.5}, 'noise': _DIST['noise'],
                    'seed': k + 1, 'mismatch': {'spread': 0.3, 'seed': k + 1},
                    'current': {'north': spd * math.cos(ang), 'east': spd * math.sin(ang)},
                    'setpoints': [{'t': 0.0, 'depth': 10.0, 'speed': 1.5,
                                   'heading_deg': 0.0}]})
    return out


def bench_monte_carlo(n, quick=False, tuned=None):
    """Every controller on the same :func:`monte_carlo_scenarios` (compiled closed loop, with
    noise): stable fraction, p95 of depth IAE and overshoot, fin travel median."""
    from auv_bringup_scripts import sim
    scns = [sim.scenario_from_dict(d) for d in monte_carlo_scenarios(n, quick)]
    out = {'runs': n, 'scenario': 'mc_step_10m', 'duration_s': scns[0].duration,
           'backend': 'compiled closed loop (sim.run), sensor noise on'}
    t_all = time.perf_counter()
    for fam in CONTROLLERS:
        t0 = time.perf_counter()
        ov = family_overrides(fam, tuned)
        stab, os_, iae, tv = [], [], [], []
        for scn in scns:
            c = cell(sim.run(scn, overrides=ov, backend='compiled'), 'depth')
            stab.append(c['stable'])
            os_.append(c['overshoot_pct'] if c['stable'] else np.nan)
            iae.append(c['iae'] if c['stable'] else np.nan)
            tv.append(c['fin_tv_rad'] if c['stable'] else np.nan)
        out[fam] = {'stable_frac': float(np.mean(stab)),
                    'overshoot_pct_p95': _p95(os_), 'iae_p95': _p95(iae),
                    'fin_tv_median': float(np.nanmedian(tv)) if np.isfinite(tv).any()
                    else float('nan'),
                    'wall_s': time.perf_counter() - t0}
    out['wall_s'] = time.perf_counter() - t_all
    return out


def _p95(values):
    v = np.asarray(values, dtype=float)
    return float(np.nanpercentile(v, 95)) if np.isfinite(v).any() else float('nan')


def bench_rtf_noise(quick=False, tuned=None):
    """Closed-loop real-time factor with the sensor noise on: the disturbed 10 m step on the
    compiled loop (``sim.run``), median of 5 runs after one that compiles."""
    from auv_bringup_scripts import sim
    scn = sim.scenario_from_dict(depth_scenarios(quick)['step_10m'])
    ov = family_overrides('adrc_improved', tuned)
    sim.run(scn, overrides=ov, backend='compiled')
    return float(np.median([sim.run(scn, overrides=ov, backend='compiled').rtf
                            for _ in range(5)]))


# ---- targets ----------------------------------------------------------------------------------
def _ratio(a, b):
    return float(a / b) if b not in (0.0,) and math.isfinite(a) and math.isfinite(b) else \
        float('nan')


def _fin_travel(R, fam):
    """Fin travel [rad] of ``fam`` on the disturbed depth step (stern plane) and heading step
    (rudder): the scoreboard's actuator activity."""
    return R['depth']['step_10m'][fam]['fin_tv_rad'] + R['heading']['step'][fam]['fin_tv_rad']


def targets(R):
    """The scoreboard of issue 13 as :mod:`targets` rows (ids ``control_quality.*``; the paper's
    family ``adrc_improved`` unprefixed, ``adrc_rate`` as ``control_quality.adrc_rate.*``)."""
    rows = []

    def add(fam, key, text, measured, limit, op='<=', baseline=None):
        tid = 'control_quality.' + ('' if fam == 'adrc_improved' else f'{fam}.') + key
        rows.append(T.target(tid, f'{fam}: {text}', measured, op, limit, baseline=baseline))

    dp, hd, mc = R.get('depth'), R.get('heading'), R.get('monte_carlo')
    for fam in SCORED:
        if dp and 'step_10m' in dp:
            step = dp['step_10m']
            add(fam, 'depth_iae_ratio', 'depth IAE ADRC/PID, disturbed 10 m step',
                _ratio(step[fam]['iae'], step['pid']['iae']), 0.8)
            add(fam, 'step_overshoot', 'overshoot on the disturbed 10 m step [%]',
                step[fam]['overshoot_pct'], 2.0)
        if hd:
            add(fam, 'heading_iae_ratio', 'heading IAE ADRC/PID, disturbed 45 deg step',
                _ratio(hd['step'][fam]['iae'], hd['step']['pid']['iae']), 0.8)
        if dp and hd and 'step_10m' in dp:
            add(fam, 'fin_budget_ratio', 'fin travel ADRC/PID on the same two runs',
                _ratio(_fin_travel(R, fam), _fin_travel(R, 'pid')), 1.05)
        if mc:
            add(fam, 'mc_iae_p95_ratio', f'p95 depth IAE ADRC/PID over the {mc["runs"]}-run '
                'Monte Carlo', _ratio(mc[fam]['iae_p95'], mc['pid']['iae_p95']), 0.8)
            add(fam, 'mc_stable_frac', 'stable fraction of the Monte Carlo',
                mc[fam]['stable_frac'], 1.0, '==')
    if R.get('rtf_noise') is not None:
        add('adrc_improved', 'rtf_noise', 'closed-loop real-time factor with noise on '
            '(compiled loop, 3 ADRC loops)', R['rtf_noise'], 3000.0, '>=')
    return rows


def comparisons(R):
    """Information, not targets: improved TD against fhan at Han's classical h0 = 5 dt (a faster,
    noisier design than the equal-bandwidth fhan the targets compare with)."""
    td = R.get('td')
    if not td:
        return []
    out = []
    for sig in ('step', 'sine'):
        i, f = td[sig]['improved'], td[sig]['fhan_classic']
        for key in ('deriv_rms_error', 'steady_tv', 'tracking_lag_s'):
            out.append({'comparison': f'td[{sig}] {key} improved/fhan_classic',
                        'ratio': _ratio(i[key], f[key])})
    return out


# ---- printing ---------------------------------------------------------------------------------
def _f(v, w=9, p=3):
    if isinstance(v, bool):
        return f'{str(v):>{w}}'
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return f'{"n/a":>{w}}'
    return f'{v:>{w}.{p}f}' if abs(v) < 1e5 else f'{v:>{w}.3g}'


def print_td(td):
    print('\n== td (noise sigma %.3g, omega %.3g rad/s, r %.3g) ==' % (
        TD_SIGMA, TD_OMEGA, TD_R))
    print(f'{"signal":<6} {"td":<13} {"deriv_rms":>10} {"lag_s":>8} {"steady_tv":>10} '
          f'{"peak_x2":>8}')
    for sig in ('step', 'sine'):
        for name, m in td[sig].items():
            print(f'{sig:<6} {name:<13} {_f(m["deriv_rms_error"], 10, 4)} '
                  f'{_f(m["tracking_lag_s"], 8)} {_f(m["steady_tv"], 10)} {_f(m["peak_x2"], 8)}')


def print_cells(title, table):
    print(f'\n== {title} ==')
    print(f'{"scenario":<10} {"controller":<14} {"iae":>9} {"itae":>10} {"os_%":>7} '
          f'{"settle_s":>8} {"act_tv":>8} {"rate_rms":>8} {"sat_%":>6} {"stable":>6}')
    for sname, cells in table.items():
        for fam, c in cells.items():
            print(f'{sname:<10} {fam:<14} {_f(c["iae"])} {_f(c["itae"], 10, 1)} '
                  f'{_f(c["overshoot_pct"], 7, 2)} {_f(c["settling_s"], 8, 1)} '
                  f'{_f(c["fin_tv_rad"], 8)} {_f(c["fin_rate_rms"], 8)} '
                  f'{_f(c["saturated_pct"], 6, 1)} {_f(c["stable"], 6)}')


def print_mc(mc):
    print(f'\n== monte_carlo ({mc["runs"]} runs per controller, {mc["duration_s"]:.0f} s step, '
          f'{mc["wall_s"]:.0f} s wall) ==')
    print(f'{"controller":<14} {"stable_frac":>11} {"os_p95_%":>9} {"iae_p95":>9}')
    for fam in CONTROLLERS:
        m = mc[fam]
        print(f'{fam:<14} {_f(m["stable_frac"], 11)} {_f(m["overshoot_pct_p95"], 9, 2)} '
              f'{_f(m["iae_p95"], 9, 1)}')


def print_comparisons(rows):
    print('\n== comparisons (information, not targets) ==')
    for r in rows:
        print(f'{r["comparison"]:<52} {_f(r["ratio"], 10, 3)}')


def _json_default(o):
    if isinstance(o, (np.floating, np.integer)):
        return o.item()
    if isinstance(o, np.bool_):
        return bool(o)
    raise TypeError(type(o))


def _clean(o):
    if isinstance(o, dict):
        return {k: _clean(v) for k, v in o.items()}
    if isinstance(o, (list, tuple)):
        return [_clean(v) for v in o]
    if isinstance(o, (float, np.floating)) and not math.isfinite(float(o)):
        return None
    return o


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    ap.add_argument('--quick', action='store_true', help='short smoke run')
    ap.add_argument('--out', help='write the results as JSON')
    ap.add_argument('--runs', type=int, help='Monte Carlo runs per controller (default 500, '
                    'quick 20)')
    ap.add_argument('--untuned', action='store_true', help='model-derived defaults instead of '
                    'the tuned gains file')
    ap.add_argument('--tuned-gains', metavar='FILE', help='tuned gains file (default: the shipped '
                    'auv_adrc_controller/config/tuned_gains.yaml); if it cannot be loaded the '
                    'run fails (no fallback to other gains)')
    ap.add_argument('--no-plots', action='store_true')
    ap.add_argument('--sections', nargs='+', default=('td', 'depth', 'speed_heading', 'rtf',
                                                     'monte_carlo'))
    args = ap.parse_args(argv)
    n_mc = args.runs if args.runs else (20 if args.quick else 500)
    R = {'quick': args.quick, 'tuned_gains': not args.untuned}
    t_start = time.perf_counter()
    os.makedirs(RESULTS, exist_ok=True)
    tuned = None
    if not args.untuned:
        try:
            tuned = load_tuned_gains(args.tuned_gains)
        except TunedGainsError as exc:
            print(f'control_quality: cannot load the tuned gains: {exc}', file=sys.stderr)
            R['targets'] = [T.failed('control_quality.tuned_gains',
                                     'the tuned gains the benchmark is defined with load',
                                     '==', 1, f'tuned gains not loaded: {exc}')]
            return finish(R, args.out, t_start)
    if 'td' in args.sections:
        R['td'], signals = bench_td(args.quick)
        print_td(R['td'])
        if not args.no_plots:
            from auv_bringup_scripts.sim.plots import plot_td_comparison
            p = plot_td_comparison(signals, os.path.join(RESULTS, 'td_comparison.png'))
            print(f'wrote {p}')
    if 'depth' in args.sections:
        keep = {}
        R['depth'] = bench_loops(depth_scenarios(args.quick), 'depth', tuned, keep)
        print_cells('depth (disturbed: 0.3 m/s current, depth noise 0.02 m, +30 % mismatch)',
                    R['depth'])
        if not args.no_plots and 'step_10m' in keep:
            from auv_bringup_scripts.sim.plots import plot_runs
            p = plot_runs(keep['step_10m'], os.path.join(RESULTS, 'depth_comparison.png'),
                          title='10 m depth step: current 0.3 m/s, depth noise 0.02 m, '
                                '+30 % mismatch')
            print(f'wrote {p}')
    if 'speed_heading' in args.sections:
        sh = speed_heading_scenarios(args.quick)
        R['speed'] = bench_loops({'step': sh['speed']}, 'speed', tuned)
        R['heading'] = bench_loops({'step': sh['heading']}, 'heading', tuned)
        print_cells('speed (act_tv in rad/s of shaft speed)', R['speed'])
        print_cells('heading', R['heading'])
    if 'rtf' in args.sections:
        R['rtf_noise'] = bench_rtf_noise(args.quick, tuned)
        print(f'\n== rtf_noise == disturbed step, sensor noise on, compiled: '
              f'{R["rtf_noise"]:.0f}x')
        rt = bench_rtf(args.quick, tuned)
        R['closed_loop_rtf'] = rt['closed_loop_rtf']
        R['closed_loop_rtf_fast'] = rt['closed_loop_rtf_fast']
        R['rtf_detail'] = rt
        R['closed_loop_rtf_readable'] = rt['closed_loop_rtf_readable']
        print(f'\n== closed_loop_rtf == auv sim loop (compiled): {rt["closed_loop_rtf"]:.0f}x   '
              f'readable classes: {rt["closed_loop_rtf_readable"]:.1f}x')
    if 'monte_carlo' in args.sections:
        R['monte_carlo'] = bench_monte_carlo(n_mc, args.quick, tuned)
        print_mc(R['monte_carlo'])
    R['targets'] = targets(R)
    R['comparisons'] = comparisons(R)
    if R['comparisons']:
        print_comparisons(R['comparisons'])
    return finish(R, args.out, t_start)


def finish(R, out, t_start):
    """Print the targets, write the JSON; the exit code (1 if a target failed)."""
    T.print_targets(R['targets'])
    R['wall_s'] = time.perf_counter() - t_start
    print(f'\ntotal wall time {R["wall_s"]:.0f} s')
    if out:
        with open(out, 'w') as f:
            json.dump(_clean(R), f, indent=2, default=_json_default)
        print(f'wrote {out}')
    return T.exit_code(R['targets'])


if __name__ == '__main__':
    sys.exit(main())
