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
Paper-style figures of simulated runs (matplotlib, Agg backend; no display needed).

* :func:`plot_runs` -- depth, pitch and stern plane of several runs (one per controller) on one
  figure, the layout of the depth-control comparisons in the ADRC-for-AUV literature; used by
  ``auv sim --plot`` and ``benchmarks/control_quality.py``.
* :func:`plot_td_comparison` -- tracking differentiators on the same noisy reference: tracked
  signal ``x1`` and derivative estimate ``x2`` against the truth.
* :func:`plot_distributions` -- Monte Carlo runs per controller family: box plots (and every
  run as a dot) of IAE, overshoot and settling time per loop, and of fin travel; used by
  ``auv sim --monte-carlo N --plot F``.

Angles are plotted in degrees (display only); the data stay SI.
"""
import math

import numpy as np

__all__ = ['plot_runs', 'plot_td_comparison', 'plot_distributions']

_STYLES = ('-', '--', '-.', ':')


def _pyplot():
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    return plt


def plot_runs(results, png_path, title=None):
    """
    Depth, pitch and stern plane of ``results`` (``{name: SimResult}``) on one figure.

    Parameters
    ----------
    results : dict
        Run name (e.g. controller) -> :class:`auv_bringup_scripts.sim.SimResult`.
    png_path : str
        Output PNG file.
    title : str, optional
        Figure title (default: the first run's scenario name).

    Returns
    -------
    str
        ``png_path``.

    """
    plt = _pyplot()
    fig, axes = plt.subplots(3, 1, figsize=(8.0, 8.0), sharex=True)
    first = None
    for i, (name, res) in enumerate(results.items()):
        first = first or res
        ls = _STYLES[i % len(_STYLES)]
        axes[0].plot(res.t, res.position[:, 2], ls, lw=1.3, label=name)
        axes[1].plot(res.t, np.degrees(res.euler[:, 1]), ls, lw=1.1, label=name)
        axes[2].plot(res.t, np.degrees(res.actuator['stern_plane']), ls, lw=0.9, label=name)
    if first is not None:
        sp = first.setpoint['depth']
        axes[0].plot(first.t, sp, color='k', lw=0.8, alpha=0.6, label='setpoint')
    axes[0].invert_yaxis()
    axes[0].set_ylabel('depth z [m]')
    axes[1].set_ylabel('pitch θ [deg]')
    axes[2].set_ylabel('stern plane δs [deg]')
    axes[2].set_xlabel('time [s]')
    try:
        from auv_model.params import Remus100Params
        lim = math.degrees(Remus100Params().fin_max)
        for s in (1, -1):
            axes[2].axhline(s * lim, color='grey', lw=0.6, ls=':')
    except ImportError:   # pragma: no cover - the model package is always installed here
        pass
    for ax in axes:
        ax.grid(True, alpha=0.3)
    axes[0].legend(loc='best', fontsize=8)
    fig.suptitle(title or (first.scenario.name if first is not None else ''))
    fig.tight_layout()
    fig.savefig(png_path, dpi=120)
    plt.close(fig)
    return png_path


def plot_td_comparison(signals, png_path, title='Tracking differentiators'):
    """
    TD comparison figure.

    Parameters
    ----------
    signals : dict
        Signal name (e.g. ``'step'``, ``'sine'``) -> dict with ``t``, ``v`` (noisy input),
        ``v_true``, ``dv_true`` and ``td``: ``{td name: (x1, x2)}``.
    png_path : str
        Output PNG file.
    title : str
        Figure title.

    Returns
    -------
    str
        ``png_path``.

    """
    plt = _pyplot()
    names = list(signals)
    fig, axes = plt.subplots(2, len(names), figsize=(5.0 * len(names), 6.5), squeeze=False)
    for c, sig in enumerate(names):
        d = signals[sig]
        t = np.asarray(d['t'])
        ax1, ax2 = axes[0, c], axes[1, c]
        ax1.plot(t, d['v'], color='0.7', lw=0.6, label='input (noisy)')
        ax1.plot(t, d['v_true'], 'k', lw=0.8, label='true')
        ax2.plot(t, d['dv_true'], 'k', lw=0.8, label='true derivative')
        for i, (name, (x1, x2)) in enumerate(d['td'].items()):
            ls = _STYLES[i % len(_STYLES)]
            ax1.plot(t, x1, ls, lw=1.1, label=name)
            ax2.plot(t, x2, ls, lw=0.9, label=name)
        ax1.set_title(sig)
        ax1.set_ylabel('x1')
        ax2.set_ylabel('x2 (derivative estimate)')
        ax2.set_xlabel('time [s]')
        lo, hi = np.percentile(np.concatenate([np.asarray(v[1]) for v in d['td'].values()]),
                               [0.5, 99.5])
        pad = 0.2 * (hi - lo + 1e-9)
        ax2.set_ylim(lo - pad, hi + pad)
        for ax in (ax1, ax2):
            ax.grid(True, alpha=0.3)
            ax.legend(fontsize=7, loc='best')
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(png_path, dpi=120)
    plt.close(fig)
    return png_path


#: Columns of :func:`plot_distributions`: (metric key, title, unit per loop).
_DIST_COLUMNS = (('iae', 'IAE', {'depth': 'm s', 'speed': 'm', 'heading': 'rad s'}),
                 ('overshoot_pct', 'overshoot', {'depth': '%', 'speed': '%', 'heading': '%'}),
                 ('settling_s', 'settling time', {'depth': 's', 'speed': 's', 'heading': 's'}))


def _box_panel(ax, names, samples):
    """
    Box plot (whiskers 1.5 IQR) of each family's finite values, every value as a dot; the
    tick label counts the values that are not finite (a run that never settled).
    """
    rng = np.random.default_rng(0)  # dot jitter only
    ticks = []
    for i, (name, vals) in enumerate(zip(names, samples), start=1):
        vals = np.asarray(vals, dtype=float)
        ok = vals[np.isfinite(vals)]
        if ok.size:
            ax.boxplot([ok], positions=[i], widths=0.5, showfliers=False)
            ax.plot(i + rng.uniform(-0.15, 0.15, ok.size), ok, '.', ms=4, alpha=0.6)
        missing = vals.size - ok.size
        ticks.append(f'{name}\n({missing} n/a)' if missing else name)
    ax.set_xticks(range(1, len(names) + 1))
    ax.set_xticklabels(ticks)
    ax.set_xlim(0.4, len(names) + 0.6)
    ax.grid(True, axis='y', alpha=0.3)


def plot_distributions(runs, png_path, title=None):
    """
    Distributions of Monte Carlo metrics per controller family, one box per family.

    Parameters
    ----------
    runs : dict
        Family name -> list of :meth:`auv_bringup_scripts.sim.SimResult.metrics` dicts.
        Unstable runs are left out (and counted in the title).
    png_path : str
        Output PNG file.
    title : str, optional
        Figure title (default ``'Monte Carlo'``); a second line gives the runs per family.

    A row per loop with a setpoint (IAE, overshoot [%], settling time [s]; of the largest
    setpoint step, :func:`auv_adrc_controller.metrics.tracking_metrics`) and a row of fin
    travel: the total variation of the applied stern plane and rudder angles [deg] (the sum of
    their absolute changes over the run).

    Returns
    -------
    str
        ``png_path``.

    """
    plt = _pyplot()
    names = list(runs)
    stable = {n: [m for m in rows if m.get('stable', True)] for n, rows in runs.items()}
    loops = [k for k in ('depth', 'speed', 'heading')
             if any(m.get(k) for rows in stable.values() for m in rows)]
    fig, axes = plt.subplots(len(loops) + 1, 3, figsize=(12.0, 3.0 * (len(loops) + 1)),
                             squeeze=False)
    for r, loop in enumerate(loops):
        for c, (key, label, units) in enumerate(_DIST_COLUMNS):
            _box_panel(axes[r, c], names, [[m[loop][key] for m in stable[n] if m.get(loop)]
                                           for n in names])
            axes[r, c].set_title(f'{loop} {label}', fontsize=10)
            axes[r, c].set_ylabel(f'{label} [{units[loop]}]')
    fins = (('stern_plane', 'stern plane δs'), ('rudder', 'rudder δr'))
    for c, (joint, label) in enumerate(fins):
        _box_panel(axes[-1, c], names, [[math.degrees(m[joint]['total_variation'])
                                         for m in stable[n]] for n in names])
        axes[-1, c].set_title(f'fin travel: {label}', fontsize=10)
        axes[-1, c].set_ylabel('total variation [deg]')
    _box_panel(axes[-1, 2], names, [[math.degrees(sum(m[j]['total_variation'] for j, _l in fins))
                                     for m in stable[n]] for n in names])
    axes[-1, 2].set_title('fin travel: stern plane + rudder', fontsize=10)
    axes[-1, 2].set_ylabel('total variation [deg]')
    dropped = {n: len(runs[n]) - len(stable[n]) for n in names}
    note = ', '.join(f'{n}: {k}' for n, k in dropped.items() if k)
    counts = ', '.join(f'{n} {len(runs[n])}' for n in names)
    fig.suptitle((title or 'Monte Carlo') + f'\nruns per family: {counts}'
                 + (f'; unstable, left out: {note}' if note else ''), fontsize=11)
    fig.tight_layout()
    fig.savefig(png_path, dpi=100)
    plt.close(fig)
    return png_path
