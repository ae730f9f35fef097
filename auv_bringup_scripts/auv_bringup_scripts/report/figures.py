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
The report's figure (matplotlib's Agg backend: no display needed): depth, pitch, fins, heading,
speed, the track and the metrics table, for one run or several overlaid.
"""
import math

from auv_bringup_scripts.report.tables import (_header_rows, metrics_rows, multi_metrics_rows,
                                               track_distance)
from auv_msgs_py import frames

import numpy as np

__all__ = ['plot_report', 'plot_runs', 'report_figure']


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
