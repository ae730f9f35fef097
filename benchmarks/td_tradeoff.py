"""Tracking-differentiator trade-off benchmark: every TD over its parameter space, at equal lag.

Usage::

    python benchmarks/td_tradeoff.py [--quick] [--out r.json] [--png docs/img/td_tradeoff.png]
                                     [--no-plots]

Full run: about 140 s wall on the loaded 2-core machine; ``--quick`` (3
lags, 1 seed, 7 families): about 20 s.

The TDs are the readable classes of :mod:`auv_adrc_controller.td`, run at the loops' step
``h = dt = 0.01 s``. Each *family* has one free parameter ``p`` (the others fixed and named):

============  ========================================  ==========================================
family        TD                                        free parameter
============  ========================================  ==========================================
linear        ``LinearTD(r)``                           ``r`` (both poles at ``-r``)
improved      ``ImprovedTD(r=R, omega)`` (PTOS hybrid)   ``omega``; ``R = 10`` (also 2.5 and 40)
fhan          ``FhanTD(r=R, h0)``                        ``h0``; ``R = 10`` (equal-bandwidth fhan)
fhan_h/2h/5h  ``FhanTD(r, h0 = h, 2h, 5h)``              ``r`` (Han's usual small ``h0``)
sign          ``SignTD(r)`` (Han & Wang 1994)            ``r``
============  ========================================  ==========================================

**Lag, and "equal lag".** The lag ``L`` of a TD is the time from a noise-free step of amplitude
``A_LAG = 1e-3`` (0.1 % of the unit test step; inside the linear zone of linear, improved and
fhan at every point of the grid: ``y_l = R/omega**2 >= 2e-3`` and ``r h0**2 >= 1e-3`` there) until
``x1`` first reaches 50 % of it, the TD starting at rest on the old value. For a linear zone this
is the small-signal time constant, ``L = 1.678/omega`` for a critically damped pair at
``omega``; the bang-bang TDs (sign, fhan at small ``h0``) have no linear zone, so theirs depends on
the amplitude (``~ sqrt(A/r)``) and is taken at the same ``A_LAG``. "At equal lag ``L``" means
each family's parameter was found by a root search (Brent on ``log p``, relative tolerance
1e-6 in ``p``; ``L`` is monotone in ``p``) so that its lag is ``L``; the grid is
``L = 0.05 ... 2 s``.

**Measures** (at each equal-lag point; 3 seeds of white noise ``sigma`` per sample added to
the reference, sigma in {0, 0.001, 0.01}):

* ``noise_std`` -- steady derivative noise: std of ``x2`` over the last ``W = 4 s`` of a unit
  step plus noise (the run lasts until every TD has settled, then ``W``);
* ``settle_s`` -- 2 % settling time of the noise-free unit step; ``peak_rate`` -- max ``|x2|``
  on noise-free steps of A = 0.1, 1, 10 (given also as ``A / y_l`` of the improved TD, i.e.
  relative to its linear zone);
* chattering over the same window: ``tv_per_s`` (total variation of ``x2`` per second),
  ``sign_changes_per_s`` (sign changes of the increment of ``x2`` per second) and ``hf_rms``
  (RMS of the part of ``x2`` above 10 Hz, by FFT of the window; Nyquist is 50 Hz);
* ``rate_limit`` -- settling under the vehicle's depth-rate limit: a 10 m depth step where every
  TD's parameter is root-searched so that its peak rate equals ``w_max = u0 sin(theta_max)``
  (0.26 m/s at u0 = 1.5 m/s, theta_max = 10 deg: :func:`auv_adrc_controller.loops.default_design`),
  i.e. the fastest reference the vehicle can follow; then its 2 % settling time. The improved TD
  has two parameters: its ``r`` is searched for each ``omega`` of a grid and the best is kept;
* ``measured`` -- the TD on a measured signal: depth rate from depth with the disturbed
  scenarios' sensor noise (sigma 0.02 m, 100 Hz, 2 seeds) on a 10 m minimum-jerk dive in 60 s;
  RMS of ``x2`` minus the true depth rate over t = 5 ... 70 s. Every family is swept over its
  own parameter on a log grid (bandwidths 0.1 ... 31 rad/s; the nonlinear ones also over
  ``r`` in {td_r, 10 td_r, 100 td_r}, ``td_r = 0.04 m/s**2`` the depth loop's; the bang-bang
  ones over ``r = 1e-3 ... 10``) and its best RMS error is reported.

Targets (:mod:`targets` rows, ids ``td_tradeoff.*``), at equal lag ``L = 0.1 s`` on the unit
step with ``R = 10`` (the point where the review of issue 13 compared them):
``td_peak_equal_lag`` improved/linear peak rate <= 0.5; ``td_noise_equal_lag`` improved/linear
derivative noise (sigma 0.01, mean of the seeds) <= 1.1; ``td_chatter`` improved/linear TV/s at
sigma 0.001 <= 1.2. The whole grid is in the JSON and the figure; it shows where those ratios
hold and where they do not (the peak ratio depends on how far the step is outside the linear
zone; see ``peak_ratio_vs_zone``).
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

RESULTS = os.path.join(HERE, 'results')
H = 0.01                    # step of the loops [s]
A_LAG = 1e-3                # amplitude of the small step that defines the lag
R_IMPROVED = 10.0           # acceleration bound of improved and equal-bandwidth fhan
R_IMPROVED_ALT = (2.5, 40.0)
WINDOW = 4.0                # steady window [s]
T_SETTLE_MAX = 40.0         # longest unit-step run [s]
HF_HZ = 10.0
SIGMAS = (0.0, 0.001, 0.01)
TARGET_LAG = 0.1
PEAK_STEPS = (0.1, 1.0, 10.0)
DEPTH_STEP = 10.0           # rate-limit case [m]
MEAS_SIGMA = 0.02           # depth sensor noise of the disturbed scenarios [m]
MEAS_R = 0.04               # the depth loop's td_r [m/s^2]


def _td_classes():
    from auv_adrc_controller.td import FhanTD, ImprovedTD, LinearTD, SignTD
    return FhanTD, ImprovedTD, LinearTD, SignTD


def families(r_nl=R_IMPROVED, with_alt=True):
    """``{name: (builder(p) -> TD, parameter name, lag increases with p)}``."""
    FhanTD, ImprovedTD, LinearTD, SignTD = _td_classes()
    fam = {
        'linear': (lambda p: LinearTD(p), 'r', False),
        'improved': (lambda p: ImprovedTD(r_nl, p), 'omega', False),
        'fhan': (lambda p: FhanTD(r_nl, p), 'h0', True),
        'fhan_h': (lambda p: FhanTD(p, H), 'r', False),
        'fhan_2h': (lambda p: FhanTD(p, 2 * H), 'r', False),
        'fhan_5h': (lambda p: FhanTD(p, 5 * H), 'r', False),
        'sign': (lambda p: SignTD(p), 'r', False),
    }
    if with_alt:
        for r in R_IMPROVED_ALT:
            fam[f'improved_r{r:g}'] = ((lambda rr: (lambda p: ImprovedTD(rr, p)))(r), 'omega',
                                       False)
    return fam


def run(td, v, x0=0.0):
    """Run ``td`` from rest at ``x0`` over the samples ``v``; returns (x1, x2) arrays."""
    td.reset(x0, 0.0)
    n = len(v)
    x1, x2 = np.empty(n), np.empty(n)
    upd = td.update
    for k in range(n):
        x1[k], x2[k] = upd(v[k], H)
    return x1, x2


def lag_of(td, amp=A_LAG, t_max=60.0):
    """Time [s] for ``x1`` to first reach 50 % of a step of ``amp`` (inf if not within t_max)."""
    td.reset(0.0, 0.0)
    half = 0.5 * amp
    for k in range(int(t_max / H)):
        x1, _ = td.update(amp, H)
        if x1 >= half:
            return (k + 1) * H
    return math.inf


def _lag_continuous(td_builder, p):
    """Lag with sub-sample resolution (linear interpolation of the crossing)."""
    td = td_builder(p)
    td.reset(0.0, 0.0)
    half, prev = 0.5 * A_LAG, 0.0
    for k in range(int(60.0 / H)):
        x1, _ = td.update(A_LAG, H)
        if x1 >= half:
            return (k + (half - prev) / (x1 - prev)) * H
        prev = x1
    return math.inf


def param_for_lag(name, fam, lag, lo=1e-4, hi=1e4):
    """Parameter of family ``name`` whose lag is ``lag`` (root search); None if out of reach."""
    from scipy.optimize import brentq
    build = fam[name][0]

    def g(lp):
        L = _lag_continuous(build, math.exp(lp))
        return (math.log(L) if math.isfinite(L) else 50.0) - math.log(lag)

    a, b = math.log(lo), math.log(hi)
    ga, gb = g(a), g(b)
    if ga * gb > 0:
        return None
    return math.exp(brentq(g, a, b, xtol=1e-6))


def _chatter(x2):
    d = np.diff(x2)
    nz = d[d != 0.0]
    spec = np.fft.rfft(x2 - x2.mean())
    f = np.fft.rfftfreq(x2.size, H)
    hf = spec.copy()
    hf[f < HF_HZ] = 0.0
    hf_sig = np.fft.irfft(hf, x2.size)
    T_w = x2.size * H
    return dict(tv_per_s=float(np.sum(np.abs(d)) / T_w),
                sign_changes_per_s=float(np.count_nonzero(np.diff(np.sign(nz))) / T_w),
                hf_rms=float(np.sqrt(np.mean(hf_sig ** 2))))


def step_settle(x1, amp):
    """2 % settling time [s] of ``x1`` (sampled from t = h) to a step of ``amp`` at t = 0."""
    from auv_adrc_controller.metrics import step_metrics
    t = np.arange(1, x1.size + 1) * H
    ref = np.full(x1.size, amp)
    return step_metrics(t, x1, ref, t_step=0.0, y0=0.0)['settling_s']


def bench_point(name, fam, p, seeds):
    """All measures of family ``name`` at parameter ``p`` (noise measures None if the unit step
    has not settled within ``T_SETTLE_MAX``)."""
    build = fam[name][0]
    out = {'param': p}
    x1, _ = run(build(p), np.ones(int(round(T_SETTLE_MAX / H))))
    settle = step_settle(x1, 1.0)
    out['settle_s'] = settle
    out['peak_rate'] = {f'{a:g}': _peak(build(p), a, T_SETTLE_MAX) for a in PEAK_STEPS}
    out['noise'] = {f'{s:g}': None for s in SIGMAS}
    if not math.isfinite(settle):
        return out
    n = int(round((settle + 1.0 + WINDOW) / H))
    w = slice(n - int(round(WINDOW / H)), n)
    for sigma in SIGMAS:
        rows = []
        for seed in (seeds if sigma > 0 else seeds[:1]):
            rng = np.random.default_rng(seed)
            v = 1.0 + sigma * rng.standard_normal(n)
            _, y2 = run(build(p), v)
            c = _chatter(y2[w])
            c['noise_std'] = float(np.std(y2[w]))
            rows.append(c)
        out['noise'][f'{sigma:g}'] = {k: float(np.mean([r[k] for r in rows])) for k in rows[0]}
    return out


def bench_grid(lags, seeds, quick):
    fam = families(with_alt=not quick)   # quick: without improved at r = 2.5 and 40
    grid = {}
    for name in fam:
        grid[name] = {}
        for L in lags:
            p = param_for_lag(name, fam, L)
            grid[name][f'{L:g}'] = None if p is None else bench_point(name, fam, p, seeds)
    return grid


def peak_ratio_vs_zone(grid):
    """Points (A / y_l, improved peak / linear peak) over every lag, step and improved r."""
    pts = []
    for name, r in [('improved', R_IMPROVED)] + [(f'improved_r{x:g}', x) for x in R_IMPROVED_ALT]:
        for L, cell in grid.get(name, {}).items():
            lin = grid['linear'].get(L)
            if cell is None or lin is None:
                continue
            y_l = r / cell['param'] ** 2
            for a in PEAK_STEPS:
                k = f'{a:g}'
                pts.append({'lag_s': float(L), 'r': r, 'step': a, 'step_over_zone': a / y_l,
                            'ratio': cell['peak_rate'][k] / lin['peak_rate'][k]})
    return sorted(pts, key=lambda d: d['step_over_zone'])


# ---- settling under the depth-rate limit ------------------------------------------------------
def _peak(td, amp, t_max):
    """Peak |x2| of a noise-free step (stops once x1 passed 90 % of the step)."""
    td.reset(0.0, 0.0)
    pk = 0.0
    for _ in range(int(t_max / H)):
        x1, x2 = td.update(amp, H)
        pk = max(pk, abs(x2))
        if x1 >= 0.9 * amp:
            break
    return pk


def _param_for_peak(build, w_max, amp, t_max, lo=1e-5, hi=1e3):
    from scipy.optimize import brentq

    def g(lp):
        return math.log(_peak(build(math.exp(lp)), amp, t_max) + 1e-300) - math.log(w_max)
    a, b = math.log(lo), math.log(hi)
    if g(a) * g(b) > 0:
        return None
    return math.exp(brentq(g, a, b, xtol=1e-5))


def bench_rate_limit(quick):
    from auv_adrc_controller.loops import default_design
    FhanTD, ImprovedTD, LinearTD, SignTD = _td_classes()
    d = default_design('depth', 1.5)
    w_max = 1.5 * math.sin(d['theta_max'])
    amp = DEPTH_STEP
    t_max = 8.0 * amp / w_max
    builders = {
        'linear': lambda p: LinearTD(p),
        'fhan_h': lambda p: FhanTD(p, H),
        'fhan_5h': lambda p: FhanTD(p, 5 * H),
        'sign': lambda p: SignTD(p),
    }
    out = {'w_max': w_max, 'step_m': amp, 'families': {}}

    def settle_of(build, p):
        x1, x2 = run(build(p), np.full(int(t_max / H), amp))
        return step_settle(x1, amp), float(np.max(np.abs(x2)))

    for name, build in builders.items():
        p = _param_for_peak(build, w_max, amp, t_max)
        s, pk = settle_of(build, p) if p is not None else (math.nan, math.nan)
        out['families'][name] = {'param': p, 'settle_s': s, 'peak_rate': pk}
    omegas = (0.1, 0.2, 0.4, 0.8) if quick else (0.05, 0.1, 0.15, 0.2, 0.3, 0.4, 0.6, 0.8, 1.2)
    best = None
    scan = []
    for om in omegas:
        build = (lambda o: (lambda p: ImprovedTD(p, o)))(om)
        p = _param_for_peak(build, w_max, amp, t_max)
        if p is None:
            continue
        s, pk = settle_of(build, p)
        scan.append({'omega': om, 'r': p, 'settle_s': s, 'peak_rate': pk})
        if math.isfinite(s) and (best is None or s < best['settle_s']):
            best = scan[-1]
    out['families']['improved'] = dict(best or {'settle_s': math.nan}, scan=scan)
    lin = out['families']['linear']['settle_s']
    out['settle_ratio_improved_linear'] = (best['settle_s'] / lin) if best else math.nan
    return out


# ---- the TD on a measured signal --------------------------------------------------------------
def bench_measured(seeds, quick):
    """Depth rate from noisy depth: minimum-jerk 10 m dive in 60 s, sigma 0.02 m.

    Every family is swept over its own parameter (log grid; the nonlinear ones also over ``r``
    in {td_r, 10 td_r, 100 td_r}); the figure of merit is the best RMS rate error it reaches.
    """
    FhanTD, ImprovedTD, LinearTD, SignTD = _td_classes()
    T_d, Z = 60.0, 10.0
    t = np.arange(1, int(round(75.0 / H)) + 1) * H
    tau = np.clip(t / T_d, 0.0, 1.0)
    z = Z * (10 * tau ** 3 - 15 * tau ** 4 + 6 * tau ** 5)
    zdot = Z / T_d * (30 * tau ** 2 - 60 * tau ** 3 + 30 * tau ** 4)
    m = (t >= 5.0) & (t <= 70.0)
    k = 5 if quick else 9
    bw = np.logspace(-1.0, 1.5, k)          # bandwidths [rad/s]
    rs = (MEAS_R,) if quick else (MEAS_R, 10 * MEAS_R, 100 * MEAS_R)
    acc = np.logspace(-3.0, 1.0, k)         # acceleration bounds of the bang-bang TDs
    cases = {'linear': [(f'r={p:.3g}', LinearTD, (p,)) for p in bw],
             'improved': [(f'r={r:g},omega={p:.3g}', ImprovedTD, (r, p)) for r in rs for p in bw],
             'fhan': [(f'r={r:g},h0={1 / p:.3g}', FhanTD, (r, 1 / p)) for r in rs for p in bw],
             'fhan_5h': [(f'r={p:.3g}', FhanTD, (p, 5 * H)) for p in acc],
             'sign': [(f'r={p:.3g}', SignTD, (p,)) for p in acc]}
    noisy = [z + MEAS_SIGMA * np.random.default_rng(100 + s).standard_normal(t.size)
             for s in seeds]
    out = {'sigma_m': MEAS_SIGMA, 'td_r': MEAS_R, 'families': {}}
    for name, items in cases.items():
        rows = {}
        for label, cls, args in items:
            errs = []
            for zn in noisy:
                _, x2 = run(cls(*args), zn)
                errs.append(float(np.sqrt(np.mean((x2[m] - zdot[m]) ** 2))))
            rows[label] = float(np.mean(errs))
        best = min(rows, key=rows.get)
        out['families'][name] = {'rate_rms_error': rows, 'best': best,
                                 'best_rms_error': rows[best]}
    return out


# ---- targets, printing, figure ------------------------------------------------------------------
def _ratio(a, b):
    try:
        return float(a) / float(b) if float(b) != 0.0 else math.nan
    except (TypeError, ValueError):
        return math.nan


def targets(R):
    grid = R['grid']
    k = f'{TARGET_LAG:g}'
    imp, lin = grid['improved'].get(k), grid['linear'].get(k)
    rows = []
    why = None if (imp and lin) else f'no equal-lag point at L = {TARGET_LAG} s'

    def get(c, *path):
        for p in path:
            c = c[p] if c is not None else None
        return c
    rows.append(T.target('td_tradeoff.td_peak_equal_lag',
                         f'improved/linear peak rate, unit step, equal lag {TARGET_LAG} s',
                         _ratio(get(imp, 'peak_rate', '1'), get(lin, 'peak_rate', '1')), '<=',
                         0.5, reason=why))
    rows.append(T.target('td_tradeoff.td_noise_equal_lag',
                         f'improved/linear derivative noise std, sigma 0.01, equal lag '
                         f'{TARGET_LAG} s', _ratio(get(imp, 'noise', '0.01', 'noise_std'),
                                                   get(lin, 'noise', '0.01', 'noise_std')),
                         '<=', 1.1, reason=why))
    rows.append(T.target('td_tradeoff.td_chatter',
                         f'improved/linear TV/s of x2, sigma 0.001, equal lag {TARGET_LAG} s',
                         _ratio(get(imp, 'noise', '0.001', 'tv_per_s'),
                                get(lin, 'noise', '0.001', 'tv_per_s')), '<=', 1.2, reason=why))
    return rows


def _f(v, w=9, p=3):
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return f'{"n/a":>{w}}'
    return f'{v:>{w}.{p}g}'


def print_grid(grid):
    print('\n== equal-lag grid (unit step; noise sigma 0.01 / chatter at sigma 0.001) ==')
    print(f'{"family":<14} {"lag_s":>6} {"param":>9} {"settle_s":>9} {"peak@1":>9} '
          f'{"noise.01":>9} {"tv/s.001":>9} {"sgn/s.001":>9} {"hf.001":>9} {"tv/s 0":>9}')
    for name, cells in grid.items():
        for L, c in cells.items():
            if c is None:
                print(f'{name:<14} {L:>6}  (lag out of reach)')
                continue
            if c['noise']['0.01'] is None:
                print(f'{name:<14} {L:>6} {_f(c["param"])}  (unit step not settled in '
                      f'{T_SETTLE_MAX:g} s)')
                continue
            n1, n2, n0 = c['noise']['0.01'], c['noise']['0.001'], c['noise']['0']
            print(f'{name:<14} {L:>6} {_f(c["param"])} {_f(c["settle_s"])} '
                  f'{_f(c["peak_rate"]["1"])} {_f(n1["noise_std"])} {_f(n2["tv_per_s"])} '
                  f'{_f(n2["sign_changes_per_s"])} {_f(n2["hf_rms"])} {_f(n0["tv_per_s"])}')


def plot(R, png):
    from auv_bringup_scripts.sim.plots import _pyplot
    plt = _pyplot()
    grid = R['grid']
    fig, ax = plt.subplots(2, 3, figsize=(15, 8.5))
    style = {'linear': ('k', 'o-'), 'improved': ('tab:red', 's-'), 'fhan': ('tab:blue', '^-'),
             'fhan_h': ('tab:cyan', 'v--'), 'fhan_2h': ('tab:green', '<--'),
             'fhan_5h': ('tab:olive', '>--'), 'sign': ('tab:purple', 'x:'),
             'improved_r2.5': ('salmon', 's:'), 'improved_r40': ('darkred', 's:')}

    def series(name, fn):
        xs, ys = [], []
        for L, c in grid[name].items():
            if c is not None and c['noise']['0.01'] is not None:
                x, y = fn(float(L), c)
                if x is not None and y is not None and math.isfinite(x) and math.isfinite(y):
                    xs.append(x)
                    ys.append(y)
        return xs, ys
    panels = [
        (ax[0, 0], lambda L, c: (L, c['noise']['0.01']['noise_std']), 'small-signal lag L [s]',
         'derivative noise std (sigma 0.01)', 'noise vs lag'),
        (ax[0, 1], lambda L, c: (c['settle_s'], c['noise']['0.01']['noise_std']),
         'unit-step 2 % settling [s]', 'derivative noise std (sigma 0.01)', 'noise vs settling'),
        (ax[0, 2], lambda L, c: (L, c['peak_rate']['1']), 'small-signal lag L [s]',
         'peak |x2|, unit step', 'peak rate at equal lag'),
        (ax[1, 0], lambda L, c: (L, c['noise']['0.001']['tv_per_s']), 'small-signal lag L [s]',
         'TV of x2 per s (sigma 0.001)', 'chattering'),
    ]
    for a, fn, xl, yl, title in panels:
        for name in grid:
            col, mk = style.get(name, ('gray', '.-'))
            xs, ys = series(name, fn)
            if xs:
                a.loglog(xs, ys, mk, color=col, label=name, ms=4)
        a.set_xlabel(xl)
        a.set_ylabel(yl)
        a.set_title(title)
        a.grid(True, which='both', alpha=0.3)
    ax[0, 0].legend(fontsize=7, ncol=2)
    a = ax[1, 0]                                  # noise-free steady chattering (limit cycles)
    for name in ('sign', 'fhan_h', 'fhan_2h', 'fhan_5h', 'improved', 'linear'):
        col, _ = style[name]
        xs, ys = series(name, lambda L, c: (L, max(c['noise']['0']['tv_per_s'], 1e-6)))
        if xs:
            a.loglog(xs, ys, 'o', mfc='none', color=col, ms=6, label=f'{name}, sigma 0')
    a.set_title('chattering (lines: sigma 0.001; open: noise-free, floor 1e-6)')
    a.legend(fontsize=6)
    pts = R['peak_ratio_vs_zone']
    a = ax[1, 1]
    for r, mk in ((R_IMPROVED, 's'),) + tuple(zip(R_IMPROVED_ALT, ('o', '^'))):
        sel = [p for p in pts if p['r'] == r]
        if sel:
            a.loglog([p['step_over_zone'] for p in sel], [p['ratio'] for p in sel], mk, ms=4,
                     label=f'improved r={r:g}')
    a.axhline(0.5, color='gray', ls='--', lw=0.8)
    a.set_xlabel('step / linear zone y_l')
    a.set_ylabel('peak rate improved / linear')
    a.set_title('peak-rate ratio at equal lag')
    a.legend(fontsize=7)
    a.grid(True, which='both', alpha=0.3)
    a = ax[1, 2]
    rl, ms = R.get('rate_limit'), R.get('measured')
    names = [n for n in ('linear', 'improved', 'fhan', 'fhan_h', 'fhan_5h', 'sign')
             if (rl and n in rl['families']) or (ms and n in ms['families'])]
    x = np.arange(len(names))
    if rl:
        lin = rl['families']['linear']['settle_s']
        a.bar(x - 0.2, [rl['families'].get(n, {}).get('settle_s', math.nan) / lin for n in names],
              0.4, label='10 m step settling at peak rate = w_max (/ linear)', color='tab:blue')
    if ms:
        lin = ms['families']['linear']['best_rms_error']
        a.bar(x + 0.2, [ms['families'].get(n, {}).get('best_rms_error', math.nan) / lin
                        for n in names], 0.4, color='tab:orange',
              label='best depth-rate RMS error from noisy depth (/ linear)')
    a.axhline(1.0, color='k', lw=0.8)
    a.set_xticks(x)
    a.set_xticklabels(names, fontsize=8)
    a.set_title('rate-limited settling; TD on a measured signal')
    a.legend(fontsize=7)
    fig.suptitle(f'Tracking differentiators at equal lag (h = {H} s; lag = 50 % time of a '
                 f'{A_LAG:g} step)')
    fig.tight_layout()
    fig.savefig(png, dpi=90)
    plt.close(fig)
    return png


def _clean(o):
    if isinstance(o, dict):
        return {k: _clean(v) for k, v in o.items()}
    if isinstance(o, (list, tuple)):
        return [_clean(v) for v in o]
    if isinstance(o, (float, np.floating)):
        return float(o) if math.isfinite(float(o)) else None
    return o


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    ap.add_argument('--quick', action='store_true',
                    help='3 lags, 1 seed, fewer families (a check of the structure, not figures)')
    ap.add_argument('--out', help='write the results as JSON')
    ap.add_argument('--png', default=os.path.join(RESULTS, 'td_tradeoff.png'),
                    help='where to write the figure (default benchmarks/results/td_tradeoff.png; '
                    'the README shows docs/img/td_tradeoff.png)')
    ap.add_argument('--no-plots', action='store_true', help='do not write the figure')
    args = ap.parse_args(argv)
    t0 = time.perf_counter()
    lags = (0.05, 0.1, 0.3) if args.quick else (0.05, 0.1, 0.2, 0.35, 0.6, 1.0, 2.0)
    seeds = (1,) if args.quick else (1, 2, 3)
    R = {'quick': args.quick, 'dt': H, 'lag_step': A_LAG, 'r_improved': R_IMPROVED,
         'lags': list(lags), 'sigmas': list(SIGMAS), 'seeds': list(seeds)}
    R['grid'] = bench_grid(lags, seeds, args.quick)
    R['peak_ratio_vs_zone'] = peak_ratio_vs_zone(R['grid'])
    print_grid(R['grid'])
    R['rate_limit'] = bench_rate_limit(args.quick)
    rl = R['rate_limit']
    print(f'\n== 10 m depth step, peak rate = w_max {rl["w_max"]:.3f} m/s: 2 % settling ==')
    for name, v in rl['families'].items():
        print(f'{name:<10} settle {_f(v.get("settle_s"))} s  peak {_f(v.get("peak_rate"))}')
    R['measured'] = bench_measured(seeds[:2], args.quick)
    print('\n== depth rate from noisy depth (sigma 0.02 m): best RMS rate error [m/s] ==')
    for name, d in R['measured']['families'].items():
        print(f'{name:<10} {_f(d["best_rms_error"])}  at {d["best"]}')
    R['targets'] = targets(R)
    if not args.no_plots:
        os.makedirs(os.path.dirname(os.path.abspath(args.png)), exist_ok=True)
        print(f'wrote {plot(R, args.png)}')
    T.print_targets(R['targets'])
    R['wall_s'] = time.perf_counter() - t0
    print(f'\ntotal wall time {R["wall_s"]:.0f} s')
    if args.out:
        with open(args.out, 'w') as f:
            json.dump(_clean(R), f, indent=2)
        print(f'wrote {args.out}')
    return T.exit_code(R['targets'])


if __name__ == '__main__':
    sys.exit(main())
