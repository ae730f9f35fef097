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
Fair automated tuning of every controller family on the nominal model.

One procedure for all families, so a comparison between them measures the controllers, not the
effort spent tuning each one:

* **Families** (:data:`FAMILIES`): ``adrc_improved`` (ADRC with the improved/PTOS TD),
  ``adrc_fhan`` (ADRC with Han's fhan TD), ``ladrc`` (linear ADRC: linear ESO, linear law and the
  *linear* second-order TD ``LinearTD(r = td_omega)``; i.e. "LADRC" here means the fully linear
  ADRC, with a linear reference shaper rather than none, so that all three ADRC families shape the
  reference and differ only in the TD) and ``pid`` (the PID baselines of :mod:`.pid`: the cascaded
  REMUS depth autopilot, pole-placement heading PID, speed PI). All ADRC families use the linear
  ESO and linear state-error feedback with the model-derived ``b0``.
* **Tuned parameters** (:data:`SEARCH_SPACE`): the bandwidths (and TD parameters) of the ADRC
  loops, the gains of the PID loops, searched in log space inside fixed bounds around the
  model-derived default design (:func:`auv_adrc_controller.loops.default_design`), which is also
  the start point. Observer bandwidths are searched as a ratio ``omega_o / omega_c`` in [2, 20],
  so every candidate satisfies the ``omega_o > omega_c`` rule.
* **Scenarios** (:data:`TUNING_SCENARIOS`): one short run per loop on the *nominal* model,
  noise-free (unless ``--noise-from``), without current or mismatch: a speed change, a heading
  change (two steps each), and a depth staircase 2 -> 8 -> 4 m. The benchmark's evaluation
  scenarios (disturbed: current, depth noise, +-30 % mismatch; other step sizes, a sine) are
  never used here.
* **Cost** (:func:`cost`), the same for every family::

      J = IAE + w_tv * TV(actuator) + w_os * overshoot_pct      (unstable run: J = 1e6)

  IAE of the loop's tracking error over the run, TV the total variation of the loop's actual
  actuator (fin travel [rad]; shaft speed [rad/s] for speed), overshoot of the largest step [%]
  (:mod:`auv_adrc_controller.metrics`); weights in :data:`WEIGHTS`.
* **Optimiser**: Nelder-Mead (scipy) with bounds, the same evaluation budget for every family and
  loop (``--budget``, default :data:`DEFAULT_BUDGET`), an initial simplex of factor ``e**0.5``
  steps around the default; deterministic. Loops are tuned in the order speed, heading, depth,
  each with the family's already tuned loops in place.

Runs go through ``auv sim``'s engine (:func:`auv_bringup_scripts.sim.run`) with an explicit
``--backend`` (:data:`auv_bringup_scripts.sim.BACKENDS`): ``compiled`` (default; the compiled
closed loop, which fails instead of falling back), ``python`` (the readable classes step by step)
or ``auto``. The two agree to 1e-9, noise included (``tests/.../test_sim_backends.py``).
``--noise-from SCENARIO`` tunes with the sensor noise, seed and Gauss-Markov current of a
scenario (e.g. the shipped ``disturbed_step_10m``) added to every tuning scenario; the compiled
loop draws them from the same random stream as the readable plant.

Regenerate the committed defaults with::

    python -m auv_bringup_scripts.sim.tuning --out auv_adrc_controller/config/tuned_gains.yaml

and load them with :func:`auv_adrc_controller.runtime.tuned_overrides` (plain numbers, which
``build_loop`` uses as given); ``build_loop`` takes them as the value of a parameter left at
``auto`` (the controller nodes' default), and a node reports it on ``/diagnostics`` as
``in_effect.<name>: <value> (tuned)``.
"""
from __future__ import annotations

import argparse
import math
import os
import sys
import time

from auv_adrc_controller.runtime import (  # noqa: F401 (re-exported for the CLI and tests)
    CONDITIONS, default_tuned_path, DEFAULT_U0, FAMILIES, load_tuned, tuned_overrides)

import numpy as np
import yaml

__all__ = ['FAMILIES', 'SEARCH_SPACE', 'TUNING_SCENARIOS', 'WEIGHTS', 'DEFAULT_BUDGET',
           'DEFAULT_BACKEND', 'cost', 'environment_of', 'tuning_scenario', 'tune_loop', 'tune_all',
           'write_yaml']

#: Controller families: the loop parameters that select each one.
LOOP_KINDS = ('speed', 'heading', 'depth')

#: Evaluation budget (closed-loop runs) per family and loop.
DEFAULT_BUDGET = 120

_TD_KEYS = {'improved': (('td_r', 0.2, 5.0), ('td_omega', 0.25, 4.0)),
            'fhan': (('td_r', 0.2, 5.0), ('td_h0', 0.25, 4.0)),
            'linear': (('td_omega', 0.25, 4.0),)}
_RATIO = (2.0, 20.0)

#: Searched parameters per loop: (flat name, low factor, high factor) relative to the derived
#: default; ``omega_o*`` entries are ratios to the matching ``omega_c*``.
SEARCH_SPACE = {
    ('adrc', 'speed'): (('omega_c', 0.25, 8.0), ('omega_o', *_RATIO)),
    ('adrc', 'heading'): (('omega_c', 0.2, 3.0), ('omega_o', *_RATIO)),
    ('adrc', 'depth'): (('omega_c', 0.25, 4.0), ('omega_o', *_RATIO),
                        ('omega_c_pitch', 0.25, 4.0), ('omega_o_pitch', *_RATIO)),
    ('pid', 'speed'): (('b0', 0.25, 4.0), ('pid_omega', 0.25, 8.0)),
    ('pid', 'heading'): (('pid_m', 0.25, 4.0), ('pid_d', 0.1, 3.0), ('pid_omega', 0.2, 3.0)),
    ('pid', 'depth'): (('pid.kpz', 0.2, 5.0), ('pid.tz', 0.2, 5.0), ('pid.kp_theta', 0.2, 5.0),
                       ('pid.kd_theta', 0.2, 5.0), ('pid.ki_theta', 0.1, 10.0),
                       ('pid.w_dz', 0.25, 4.0)),
}

#: Cost weights per loop: w_tv [IAE unit per actuator unit], w_os [IAE unit per %].
WEIGHTS = {'speed': {'w_tv': 0.002, 'w_os': 0.05},
           'heading': {'w_tv': 2.0, 'w_os': 0.1},
           'depth': {'w_tv': 20.0, 'w_os': 2.0}}

_BASE = {'initial': {'depth': 5.0, 'speed': 1.5, 'heading_deg': 0.0}, 'dt': 0.005,
         'period': 0.01}

#: The nominal, noise-free tuning scenarios (scenario dicts for ``sim.scenario_from_dict``).
TUNING_SCENARIOS = {
    'speed': {**_BASE, 'name': 'tune_speed', 'duration': 60.0,
              'initial': {'depth': 5.0, 'speed': 1.0},
              'setpoints': [{'t': 0.0, 'speed': 1.5, 'depth': 5.0, 'heading_deg': 0.0},
                            {'t': 30.0, 'speed': 1.2}]},
    'heading': {**_BASE, 'name': 'tune_heading', 'duration': 60.0,
                'setpoints': [{'t': 0.0, 'speed': 1.5, 'depth': 5.0, 'heading_deg': 30.0},
                              {'t': 30.0, 'heading_deg': -15.0}]},
    'depth': {**_BASE, 'name': 'tune_depth', 'duration': 110.0,
              'initial': {'depth': 2.0, 'speed': 1.5},
              'setpoints': [{'t': 0.0, 'speed': 1.5, 'depth': 8.0, 'heading_deg': 0.0},
                            {'t': 60.0, 'depth': 4.0}]},
}


#: Backend of the tuning runs unless told otherwise (a backend of ``sim.BACKENDS``).
DEFAULT_BACKEND = 'compiled'


def run_scenario(scn, overrides, backend=DEFAULT_BACKEND):
    """One closed-loop run on ``backend`` (``'auto'``, ``'compiled'`` or ``'python'``)."""
    from auv_bringup_scripts import sim
    return sim.run(scn, overrides=overrides, backend=backend)


def environment_of(scenario):
    """
    The disturbance part of a scenario (a ``sim.Scenario``) that :func:`tune_loop` can add to
    its tuning scenarios: ``{'noise', 'seed', 'current'}`` with the Gauss-Markov current only.
    """
    gm = {k: v for k, v in scenario.current.items() if k in ('gm_sigma', 'gm_tau')}
    return {'noise': dict(scenario.noise), 'seed': scenario.seed, 'current': gm}


def tuning_scenario(kind, scenario=None, environment=None):
    """
    The validated tuning scenario of loop ``kind`` (or ``scenario``, a scenario dict), with the
    ``environment`` of :func:`environment_of` added.
    """
    from auv_bringup_scripts import sim
    d = dict(TUNING_SCENARIOS[kind] if scenario is None else scenario)
    if environment:
        d['noise'] = {**d.get('noise', {}), **environment.get('noise', {})}
        d['current'] = {**d.get('current', {}), **environment.get('current', {})}
        d['seed'] = environment.get('seed', d.get('seed', 0))
    return sim.scenario_from_dict(d)


def cost(result, kind, weights=None):
    """Tuning cost of loop ``kind`` in a run (see the module docstring); returns (J, parts)."""
    from auv_adrc_controller import metrics as M
    from auv_bringup_scripts import sim
    w = WEIGHTS[kind] if weights is None else weights
    if not result.stable:
        return 1e6, {'stable': False}
    y = sim.measured(result, kind)
    m = M.tracking_metrics(result.t, y, result.setpoint[kind], angle=sim.REGISTRY[kind].angle)
    tv = M.total_variation(result.actuator[sim.JOINT[kind]])
    os_pct = m['overshoot_pct'] if math.isfinite(m['overshoot_pct']) else 0.0
    J = m['iae'] + w['w_tv'] * tv + w['w_os'] * os_pct
    if not math.isfinite(J):
        return 1e6, {'stable': False}
    return float(J), {'iae': m['iae'], 'tv': tv, 'overshoot_pct': os_pct, 'stable': True}


def _space(family, kind):
    ctl = FAMILIES[family]['controller']
    space = list(SEARCH_SPACE[(ctl, kind)])
    if ctl == 'adrc':
        space += list(_TD_KEYS[FAMILIES[family]['td']])
    return space


def _defaults(kind):
    from auv_adrc_controller.loops import default_design
    from auv_msgs_py.param_table import flatten
    return flatten(default_design(kind))


def _decode(x, space, d0):
    """Parameter values from the normalised log vector ``x`` (``x`` = 0: the derived default)."""
    vals = {}
    for xi, (name, _lo, _hi) in zip(x, space):
        vals[name] = float(math.exp(xi))          # factor (or ratio for omega_o*)
    out = {}
    for name, f in vals.items():
        if name.startswith('omega_o'):
            wc_name = name.replace('omega_o', 'omega_c')
            ratio0 = d0[name] / d0[wc_name]
            out[name] = None, ratio0 * f      # resolved below
        else:
            out[name] = d0[name] * f
    for name, v in list(out.items()):
        if isinstance(v, tuple):
            wc_name = name.replace('omega_o', 'omega_c')
            out[name] = out.get(wc_name, d0[wc_name]) * v[1]
    return out


def _bounds(space, d0):
    b = []
    for name, lo, hi in space:
        if name.startswith('omega_o'):
            ratio0 = d0[name] / d0[name.replace('omega_o', 'omega_c')]
            b.append((math.log(lo / ratio0), math.log(hi / ratio0)))
        else:
            b.append((math.log(lo), math.log(hi)))
    return b


def tune_loop(family, kind, budget=DEFAULT_BUDGET, fixed=None, backend=DEFAULT_BACKEND,
              scenario=None, log=None, environment=None):
    """
    Tune one loop of one family; returns a dict with the values, costs and evaluations.

    ``fixed`` maps other loops to the overrides held during the runs (e.g. already tuned
    loops); ``scenario`` replaces the default tuning scenario (a scenario dict);
    ``environment`` (:func:`environment_of`) adds sensor noise and a Gauss-Markov current.
    """
    from scipy.optimize import minimize

    from auv_bringup_scripts import sim
    scn = tuning_scenario(kind, scenario, environment)
    space = _space(family, kind)
    d0 = _defaults(kind)
    bounds = _bounds(space, d0)
    base = {k: dict(v) for k, v in (fixed or {}).items()}
    for k in ('speed', 'depth', 'heading'):
        base.setdefault(k, dict(FAMILIES[family]))
    history = []

    def f(x):
        x = np.clip(x, [b[0] for b in bounds], [b[1] for b in bounds])
        vals = _decode(x, space, d0)
        ov = {k: dict(v) for k, v in base.items()}
        ov[kind].update(vals)
        try:
            res = run_scenario(scn, ov, backend)
            J, parts = cost(res, kind)
        except sim.BackendError:
            raise                                          # not the gains' fault: stop
        except (ValueError, FloatingPointError) as err:   # gains the blocks refuse
            J, parts = 1e6, {'error': str(err)}
        history.append((J, vals, parts))
        if log is not None and len(history) % 20 == 0:
            log(f'  {family}/{kind}: {len(history)} runs, best J = '
                f'{min(h[0] for h in history):.4g}')
        return J

    n = len(space)
    x0 = np.zeros(n)
    simplex = np.vstack([x0] + [x0 + 0.5 * np.eye(n)[i] for i in range(n)])
    t0 = time.perf_counter()
    J0 = f(x0)
    minimize(f, x0, method='Nelder-Mead', bounds=bounds,
             options={'maxfev': max(budget - 1, n + 1), 'initial_simplex': simplex,
                      'xatol': 1e-3, 'fatol': 1e-4})
    best = min(history, key=lambda h: h[0])
    return {'family': family, 'kind': kind, 'values': best[1], 'cost': best[0],
            'parts': best[2], 'start_cost': J0, 'start_parts': history[0][2],
            'evaluations': len(history), 'wall_s': time.perf_counter() - t0}


def tune_all(families=tuple(FAMILIES), kinds=LOOP_KINDS, budget=DEFAULT_BUDGET,
             backend=DEFAULT_BACKEND, log=print, environment=None):
    """Tune every loop of every family (speed, heading, depth in turn). Returns nested results."""
    out = {}
    for fam in families:
        tuned = {k: dict(FAMILIES[fam]) for k in ('speed', 'depth', 'heading')}
        out[fam] = {}
        for kind in (k for k in LOOP_KINDS if k in kinds):
            r = tune_loop(fam, kind, budget, fixed=tuned, backend=backend, log=log,
                          environment=environment)
            tuned[kind].update(r['values'])
            out[fam][kind] = r
            if log is not None:
                log(f'{fam:<14} {kind:<8} J {r["start_cost"]:10.4g} -> {r["cost"]:10.4g}  '
                    f'({r["evaluations"]} runs, {r["wall_s"]:.1f} s)')
    return out


def _fmt(v):
    return repr(float(v))


def write_yaml(results, path, command, budget, backend, wall_s, environment=None):
    """Write the tuned defaults (family -> loop -> flat parameters) with a provenance header."""
    lines = [
        '# Tuned controller defaults: controller family -> loop -> flat loop parameters',
        '# (the names of auv_adrc_controller.runtime.loop_parameters(kind); build with',
        '# build_loop(kind, tuned_overrides(family, kind))). GENERATED, do not edit by hand.',
        '# Regenerate with:',
        f'#   {command}',
        f'# Procedure: auv_bringup_scripts.sim.tuning (Nelder-Mead, {budget} closed-loop runs per',
        f'# family and loop, backend {backend!r}, nominal model, '
        + (f'with {environment};' if environment else 'noise-free, no current;') + ' cost',
        '# J = IAE + w_tv*TV(actuator) + w_os*overshoot_pct, weights per loop:',
        f'#   {WEIGHTS}',
        f'# Total tuning time {wall_s:.0f} s. Costs (start = derived default -> tuned) per entry.',
        '# conditions: what the gains were tuned in, as data (build_loop takes the tuned values',
        '# only at this u0; runtime.tuned_conditions reads it).',
    ]
    conditions = {'u0': DEFAULT_U0, 'model': 'nominal', 'backend': backend, 'budget': budget,
                  'weights': WEIGHTS,
                  'scenarios': {k: v['name'] for k, v in TUNING_SCENARIOS.items()},
                  'environment': environment or 'noise-free, no current'}
    lines += yaml.safe_dump({CONDITIONS: conditions}, sort_keys=False,
                            default_flow_style=None).rstrip().splitlines()
    for fam, loops in results.items():
        lines.append(f'{fam}:')
        for kind, r in loops.items():
            p = r['parts']
            lines.append(f'  # J {r["start_cost"]:.5g} -> {r["cost"]:.5g} '
                         f'(IAE {p.get("iae", 0):.4g}, TV {p.get("tv", 0):.4g}, '
                         f'overshoot {p.get("overshoot_pct", 0):.3g} %), {r["evaluations"]} runs')
            lines.append(f'  {kind}:')
            for k, v in FAMILIES[fam].items():
                lines.append(f'    {k}: {v}')
            for k, v in sorted(r['values'].items()):
                lines.append(f'    {k}: {_fmt(v)}')
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    with open(path, 'w') as f:
        f.write('\n'.join(lines) + '\n')


def main(argv=None):
    """``python -m auv_bringup_scripts.sim.tuning --out FILE``."""
    ap = argparse.ArgumentParser(prog='python -m auv_bringup_scripts.sim.tuning',
                                 description='fair automated tuning of every controller family')
    ap.add_argument('--out', required=True, help='YAML file to write')
    ap.add_argument('--budget', type=int, default=DEFAULT_BUDGET,
                    help=f'closed-loop runs per family and loop (default {DEFAULT_BUDGET})')
    ap.add_argument('--families', nargs='+', choices=tuple(FAMILIES), default=tuple(FAMILIES))
    ap.add_argument('--loops', nargs='+', choices=LOOP_KINDS, default=LOOP_KINDS)
    ap.add_argument('--backend', choices=('auto', 'compiled', 'python'), default=DEFAULT_BACKEND,
                    help='simulation backend of the runs, as auv sim --backend (default '
                         f'{DEFAULT_BACKEND}: the compiled loop, never a silent fallback)')
    ap.add_argument('--noise-from', metavar='SCENARIO',
                    help='add the sensor noise, seed and Gauss-Markov current of this scenario '
                         '(file or shipped name, e.g. disturbed_step_10m) to the tuning runs')
    args = ap.parse_args(argv)
    if args.budget < 3:
        ap.error('--budget must be >= 3')
    environment = None
    if args.noise_from:
        from auv_bringup_scripts import sim
        from auv_bringup_scripts.verbs.sim import resolve
        try:
            environment = environment_of(sim.load_scenario(resolve(args.noise_from)))
        except sim.ScenarioError as err:
            ap.error(str(err))
    t0 = time.perf_counter()
    try:
        res = tune_all(args.families, args.loops, args.budget, args.backend,
                       environment=environment)
    except ValueError as err:     # sim.BackendError: the backend cannot run the scenario
        print(f'tuning: {err}', file=sys.stderr)
        return 2
    wall = time.perf_counter() - t0
    cmd = 'python -m auv_bringup_scripts.sim.tuning ' + ' '.join(
        a if ' ' not in a else repr(a) for a in (sys.argv[1:] if argv is None else argv))
    write_yaml(res, args.out, cmd, args.budget, args.backend, wall, environment)
    print(f'wrote {args.out} ({wall:.0f} s)')
    return 0


if __name__ == '__main__':   # pragma: no cover
    sys.exit(main())
