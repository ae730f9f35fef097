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
Fair, noise-aware automated tuning of every controller family (issue 13, part 1).

One procedure for all families, so a comparison between them measures the controllers, not the
effort spent tuning each one:

* **Families** (:data:`FAMILIES`): ``adrc_improved`` (ADRC with the improved/PTOS TD),
  ``adrc_fhan`` (ADRC with Han's fhan TD), ``ladrc`` (linear ADRC: linear ESO, linear law and the
  *linear* second-order TD ``LinearTD(r = td_omega)``; i.e. "LADRC" here means the fully linear
  ADRC, with a linear reference shaper rather than none, so that all three ADRC families shape the
  reference and differ only in the TD) and ``pid`` (the PID baselines of :mod:`.pid`: the cascaded
  REMUS depth autopilot, pole-placement heading PID, speed PI), and ``adrc_rate``: the improved
  TD with the rate-aided ESO (``eso: rate_aided``, the gyro rate q / r beside the angle in the
  pitch and heading loops, as PID's derivative uses it). All ADRC families use linear
  state-error feedback with the model-derived ``b0``, the others the linear ESO.
* **Tuned parameters** (:data:`SEARCH_SPACE`): the bandwidths (and TD parameters) of the ADRC
  loops, the gains of the PID loops, searched in log space inside fixed bounds around the
  model-derived default design (:func:`auv_adrc_controller.loops.default_design`), which is also
  the start point. Observer bandwidths are searched as a ratio ``omega_o / omega_c`` in
  :data:`OBSERVER_RATIO` = [1.1, 100]: no ratio bound limits them; the sensor noise does,
  through the actuator budget.
* **Conditions** (:data:`TUNING_CONDITIONS`): every candidate runs under each, costs summed:
  the plant's sensor noise (the disturbed scenarios' levels, :data:`SENSOR_NOISE`), every model
  coefficient scaled by 0.75 and by 1.25, a 0.22 m/s current from two directions with a
  Gauss-Markov part. The benchmark's evaluation conditions (x1.3, 0.3 m/s from the north-east,
  seed 7) and its scenarios are never used here.
* **Scenarios** (:data:`TUNING_SCENARIOS`): one short run per loop: a speed change, a heading
  change (two steps each), and a depth staircase 2 -> 8 -> 4 m.
* **Actuator budget**, the same for every family: first a reference PID is tuned under the same
  conditions with the travel-charging weights :data:`WEIGHTS`; its actuator travel per loop
  (fin travel [rad] for depth and heading, shaft-speed travel [rad/s] for speed) is the budget.
* **Cost** (:func:`cost`), the same for every family, PID included::

      J = IAE + w_os * overshoot_pct                      (unstable run: J = 1e6)
      J * (1 + 20 (TV / budget - 1))                      above the budget

  IAE of the loop's ground-truth tracking error over the runs, TV the total variation of the
  loop's actual actuator, overshoot of the largest step [%] (:mod:`auv_adrc_controller.metrics`);
  weights :data:`TRACKING_WEIGHTS`, penalty :data:`BUDGET_PENALTY`.
* **Start check**: an ADRC depth candidate must also start the nominal vehicle from rest at the
  surface with the sensor noise on (:data:`START_SCENARIO`, seeds :data:`START_SEEDS`, pitch
  within :data:`START_PITCH_DEG`; :func:`starts_level`), or it costs 1e6: a pitch observer slow
  enough to keep the noise off the fins can pitch the vehicle up out of control at the surface
  (``auv_adrc_controller.loops``, "Surface rule"), which no tuning scenario under way shows.
  PID is tuned without it: its cascade fails that start at its derived default and at its tuned
  gains (``test_everyday_start.py``'s strict xfail), so the check would leave it no start
  point.
* **Optimiser**: Nelder-Mead (scipy) with bounds, the same evaluation budget for every family and
  loop (``--budget``, default :data:`DEFAULT_BUDGET` candidates), an initial simplex of factor
  ``e**0.5`` steps around the default; deterministic. Loops are tuned in the order speed,
  heading, depth, each with the family's already tuned loops in place.

``--nominal`` runs the earlier procedure instead: the nominal model, noise-free, no current, the
travel-charging :data:`WEIGHTS` as the cost, observer ratios in :data:`NOMINAL_RATIO` = [2, 20],
no budget and no start check.

Runs go through ``auv sim``'s engine (:func:`auv_bringup_scripts.sim.run`) with an explicit
``--backend`` (:data:`auv_bringup_scripts.sim.BACKENDS`): ``compiled`` (default; the compiled
closed loop, which fails instead of falling back), ``python`` (the readable classes step by step)
or ``auto``. The two agree to 1e-9, noise included (``tests/.../test_sim_backends.py``).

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
import textwrap
import time

from auv_adrc_controller.runtime import (  # noqa: F401 (re-exported for the CLI and tests)
    CONDITIONS, default_tuned_path, DEFAULT_U0, FAMILIES, load_tuned, tuned_overrides)

import numpy as np
import yaml

__all__ = ['FAMILIES', 'SEARCH_SPACE', 'TUNING_SCENARIOS', 'TUNING_CONDITIONS', 'WEIGHTS',
           'TRACKING_WEIGHTS', 'SENSOR_NOISE', 'START_SCENARIO', 'START_SEEDS', 'START_PITCH_DEG',
           'OBSERVER_RATIO', 'NOMINAL_RATIO', 'BUDGET_PENALTY', 'DEFAULT_BUDGET',
           'DEFAULT_BACKEND', 'cost', 'derived_values', 'starts_level', 'tuning_scenario',
           'tune_loop', 'tune_all', 'conditions_of', 'write_yaml']

#: Controller families: the loop parameters that select each one.
LOOP_KINDS = ('speed', 'heading', 'depth')

#: Evaluation budget (closed-loop runs) per family and loop.
DEFAULT_BUDGET = 120

_TD_KEYS = {'improved': (('td_r', 0.2, 5.0), ('td_omega', 0.25, 4.0)),
            'fhan': (('td_r', 0.2, 5.0), ('td_h0', 0.25, 4.0)),
            'linear': (('td_omega', 0.25, 4.0),)}
#: Observer bandwidths searched as ``omega_o / omega_c`` in this range: ``NOMINAL_RATIO`` without
#: noise (where the observer would run to any upper bound), ``OBSERVER_RATIO`` under the tuning
#: conditions' sensor noise, where the actuator budget bounds it: no ratio bound binds by design
#: (the lower end is just above the ADRC rule omega_o > omega_c).
NOMINAL_RATIO = (2.0, 20.0)
OBSERVER_RATIO = (1.1, 100.0)
_RATIO = NOMINAL_RATIO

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

#: Cost weights per loop: w_tv [IAE unit per actuator unit], w_os [IAE unit per %]. They charge
#: actuator travel: the ``--nominal`` procedure's cost, and the reference PID's that sets the
#: actuator budget of the noise-aware one.
WEIGHTS = {'speed': {'w_tv': 0.002, 'w_os': 0.05},
           'heading': {'w_tv': 2.0, 'w_os': 0.1},
           'depth': {'w_tv': 20.0, 'w_os': 2.0}}
#: The noise-aware procedure's cost within the budget: tracking only (no travel term).
TRACKING_WEIGHTS = {k: {'w_tv': 0.0, 'w_os': w['w_os']} for k, w in WEIGHTS.items()}
#: Above the budget ``J * (1 + BUDGET_PENALTY * (TV / budget - 1))``.
BUDGET_PENALTY = 20.0

#: The sensor noise of the disturbed scenarios (``disturbed_step_10m.yaml``), 1 sigma, SI.
SENSOR_NOISE = {'depth': 0.02, 'attitude': 0.002, 'rate': 0.002, 'velocity': 0.01}
#: The noise-aware tuning conditions: every candidate runs under each, costs summed. Sensor
#: noise, the model's coefficients scaled by 0.75 and 1.25, a 0.22 m/s current from two
#: directions with a Gauss-Markov part. The benchmark's evaluation conditions (x1.3, 0.3 m/s
#: from the north-east, seed 7) are never used here.
TUNING_CONDITIONS = (
    {'noise': SENSOR_NOISE, 'seed': 3, 'mismatch': 0.75,
     'current': {'north': -0.2, 'east': 0.1, 'gm_sigma': 0.03, 'gm_tau': 30.0}},
    {'noise': SENSOR_NOISE, 'seed': 4, 'mismatch': 1.25,
     'current': {'north': 0.1, 'east': -0.2, 'gm_sigma': 0.03, 'gm_tau': 30.0}},
)
#: A depth candidate must also start the nominal vehicle from rest at the surface with the
#: sensor noise on, for each of these seeds, within :data:`START_PITCH_DEG` (:func:`starts_level`),
#: or it costs 1e6. Not the everyday test's seeds (0-9), and with a margin: the tuned gains sit
#: on the edge the check draws, and at the surface the vehicle either stays within a few degrees
#: or runs away to 20 deg. Seen: checked on 2 seeds at 10 deg, the tuned gains failed 5 of the
#: test's 10 seeds; on 4 seeds at 5 deg, adrc_rate's failed 3 (they pitched 4.4 deg where they
#: held); on 8 seeds at 5 deg, 1.
START_SEEDS = tuple(range(101, 109))
#: The start check's pitch bound at the surface [deg]; the everyday test allows 10.
START_PITCH_DEG = 3.0
#: That start: speed 1.5 m/s set at rest at the surface, depth held there 60 s, then 5 m.
START_SCENARIO = {'name': 'tune_start', 'duration': 150.0, 'dt': 0.005, 'period': 0.01,
                  'initial': {'depth': 0.0, 'speed': 0.0}, 'noise': SENSOR_NOISE,
                  'setpoints': [{'t': 0.0, 'speed': 1.5, 'heading_deg': 0.0},
                                {'t': 60.0, 'depth': 5.0}]}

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


def tuning_scenario(kind, scenario=None, environment=None):
    """
    The validated tuning scenario of loop ``kind`` (or ``scenario``, a scenario dict) under
    ``environment``, an entry of :data:`TUNING_CONDITIONS` (its noise, seed, mismatch and
    current replace the scenario's); None: as written.
    """
    from auv_bringup_scripts import sim
    d = dict(TUNING_SCENARIOS[kind] if scenario is None else scenario)
    d.update(environment or {})
    return sim.scenario_from_dict(d)


def starts_level(result, max_pitch_deg=10.0):
    """
    Whether a run of :data:`START_SCENARIO` went as a user expects: pitch within
    ``max_pitch_deg`` while at the surface, under way at 1.5 +- 0.15 m/s after 40 s, at 5 +- 0.5 m
    after 120 s.
    """
    if not result.stable:
        return False
    t, u = result.t, result.nu[:, 0]
    pitch = np.degrees(result.euler[:, 1])
    under_way = (t > 40.0) & (t < 60.0)
    return bool(np.all(np.abs(u[under_way] - 1.5) < 0.15)
                and np.max(np.abs(pitch[t < 60.0])) < max_pitch_deg
                and np.all(np.abs(result.position[t > 120.0, 2] - 5.0) < 0.5))


def cost(result, kind, weights=None):
    """
    Tuning cost of loop ``kind`` in a run (see the module docstring) with ``weights`` (loop ->
    ``{w_tv, w_os}``; default :data:`WEIGHTS`); returns (J, parts).
    """
    from auv_adrc_controller import metrics as M
    from auv_bringup_scripts import sim
    w = (WEIGHTS if weights is None else weights)[kind]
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


def _space(family, kind, ratio=NOMINAL_RATIO):
    """The searched parameters of one loop, observer ratios within ``ratio``."""
    ctl = FAMILIES[family]['controller']
    space = [(name, *ratio) if name.startswith('omega_o') else (name, lo, hi)
             for name, lo, hi in SEARCH_SPACE[(ctl, kind)]]
    if ctl == 'adrc':
        space += list(_TD_KEYS[FAMILIES[family]['td']])
    return space


def _defaults(kind):
    from auv_adrc_controller.loops import default_design
    from auv_msgs_py.param_table import flatten
    return flatten(default_design(kind))


def derived_values(family, kind):
    """
    The loop parameters of ``family`` with every design value given as the model-derived number,
    so that nothing resolves from the committed ``tuned_gains.yaml`` (``build_loop`` takes a value
    left ``auto`` from it): the tuning's results, and the benchmark's ``--untuned`` runs, do not
    depend on the file the tuning writes.
    """
    from auv_adrc_controller.runtime import MODEL_ONLY
    nums = {k: v for k, v in _defaults(kind).items()
            if k not in MODEL_ONLY and isinstance(v, (int, float)) and not isinstance(v, bool)}
    return {**FAMILIES[family], **nums}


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
              scenario=None, log=None, environments=(None,), weights=None, travel_budget=None,
              ratio=NOMINAL_RATIO, start_check=False):
    """
    Tune one loop of one family; returns a dict with the values, costs and evaluations.

    ``fixed`` maps other loops to the overrides held during the runs (e.g. already tuned
    loops); ``scenario`` replaces the default tuning scenario (a scenario dict). Each candidate
    runs once per entry of ``environments`` (:data:`TUNING_CONDITIONS` entries; None: the
    scenario as written) and its costs (:func:`cost` with ``weights``) are summed; above
    ``travel_budget`` (the summed actuator travel allowed) the sum is charged
    :data:`BUDGET_PENALTY`; with ``start_check`` a candidate that fails :func:`starts_level` for
    one of :data:`START_SEEDS` costs 1e6. Observer ratios are searched within ``ratio``.
    """
    from scipy.optimize import minimize

    from auv_bringup_scripts import sim
    scns = [tuning_scenario(kind, scenario, env) for env in environments]
    starts = ([sim.scenario_from_dict({**START_SCENARIO, 'seed': seed}) for seed in START_SEEDS]
              if start_check else [])
    space = _space(family, kind, ratio)
    d0 = _defaults(kind)
    bounds = _bounds(space, d0)
    base = {k: {**derived_values(family, k), **(fixed or {}).get(k, {})}
            for k in ('speed', 'depth', 'heading')}
    history = []

    def evaluate(ov):
        runs = [cost(run_scenario(scn, ov, backend), kind, weights) for scn in scns]
        parts = {'iae': sum(p.get('iae', math.nan) for _, p in runs),
                 'tv': sum(p.get('tv', math.nan) for _, p in runs),
                 'overshoot_pct': max(p.get('overshoot_pct', math.nan) for _, p in runs),
                 'stable': all(p['stable'] for _, p in runs)}
        J = sum(j for j, _ in runs)
        if not parts['stable'] or J >= 1e6:
            return 1e6, parts
        if travel_budget and parts['tv'] > travel_budget:
            J *= 1.0 + BUDGET_PENALTY * (parts['tv'] / travel_budget - 1.0)
        for scn in starts:
            if not starts_level(run_scenario(scn, ov, backend), START_PITCH_DEG):
                return 1e6, {**parts, 'starts_level': False}
        return float(J), parts

    def f(x):
        x = np.clip(x, [b[0] for b in bounds], [b[1] for b in bounds])
        vals = _decode(x, space, d0)
        ov = {k: dict(v) for k, v in base.items()}
        ov[kind].update(vals)
        try:
            J, parts = evaluate(ov)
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
            'evaluations': len(history), 'wall_s': time.perf_counter() - t0,
            'travel_budget': travel_budget}


def _tune_family(fam, kinds, budget, backend, log, **kw):
    """
    Tune every loop of ``kinds`` of one family in turn (speed, heading, depth), each with the
    family's already tuned loops in place; ``kw`` as :func:`tune_loop` (``travel_budget`` a
    mapping loop -> budget, ``start_check`` a set of loops).
    """
    tuned = {k: dict(FAMILIES[fam]) for k in ('speed', 'depth', 'heading')}
    budgets, checks = kw.pop('travel_budget', {}), kw.pop('start_check', ())
    out = {}
    for kind in (k for k in LOOP_KINDS if k in kinds):
        r = tune_loop(fam, kind, budget, fixed=tuned, backend=backend, log=log,
                      travel_budget=budgets.get(kind), start_check=kind in checks, **kw)
        tuned[kind].update(r['values'])
        out[kind] = r
        if log is not None:
            log(f'{fam:<14} {kind:<8} J {r["start_cost"]:10.4g} -> {r["cost"]:10.4g}  '
                f'({r["evaluations"]} runs, {r["wall_s"]:.1f} s)')
    return out


def tune_all(families=tuple(FAMILIES), kinds=LOOP_KINDS, budget=DEFAULT_BUDGET,
             backend=DEFAULT_BACKEND, log=print, nominal=False):
    """
    Tune every loop of every family. Noise-aware (the default; module docstring): a reference
    PID tuned with :data:`WEIGHTS` under :data:`TUNING_CONDITIONS` sets each loop's actuator
    budget, then every family, PID included, is tuned for tracking (:data:`TRACKING_WEIGHTS`)
    within it, observer ratios in :data:`OBSERVER_RATIO`, the ADRC depth loops with the start
    check. ``nominal``: the earlier procedure, noise-free nominal runs with :data:`WEIGHTS`.
    Returns ``(results, reference)``: family -> loop -> :func:`tune_loop` result, and the
    reference PID's (None when nominal).
    """
    if nominal:
        return {fam: _tune_family(fam, kinds, budget, backend, log, weights=WEIGHTS)
                for fam in families}, None
    cond = {'environments': TUNING_CONDITIONS, 'ratio': OBSERVER_RATIO}
    if log is not None:
        log('reference PID (travel-charging weights): the actuator budget')
    reference = _tune_family('pid', kinds, budget, backend, log, weights=WEIGHTS, **cond)
    budgets = {kind: r['parts']['tv'] for kind, r in reference.items()}
    out = {}
    for fam in families:
        adrc = FAMILIES[fam]['controller'] == 'adrc'
        out[fam] = _tune_family(fam, kinds, budget, backend, log, weights=TRACKING_WEIGHTS,
                                travel_budget=budgets,
                                start_check={'depth'} if adrc else set(), **cond)
    return out, reference


def _fmt(v):
    return repr(float(v))


def _unit(kind):
    return 'rad/s of shaft speed' if kind == 'speed' else 'rad of fin'


def conditions_of(budget, backend, reference=None):
    """
    Return the ``conditions`` block of ``tuned_gains.yaml``: what the gains were tuned in, as
    data (``reference``: the reference PID of :func:`tune_all`; None: the nominal procedure).
    """
    cond = {'u0': DEFAULT_U0, 'backend': backend, 'budget': budget,
            'scenarios': {k: v['name'] for k, v in TUNING_SCENARIOS.items()}}
    if reference is None:
        return {**cond, 'model': 'nominal', 'weights': WEIGHTS,
                'environment': 'noise-free, no current'}
    minutes = {k: len(TUNING_CONDITIONS) * TUNING_SCENARIOS[k]['duration'] / 60.0
               for k in reference}
    return {**cond, 'model': 'mismatched: every coefficient x0.75 and x1.25',
            'weights': TRACKING_WEIGHTS,
            'environment': [{**c, 'noise': dict(c['noise'])} for c in TUNING_CONDITIONS],
            'observer_ratio': list(OBSERVER_RATIO),
            'actuator_budget': {k: {'travel': round(float(r['parts']['tv']), 4),
                                    'per_minute': round(float(r['parts']['tv'] / minutes[k]), 4),
                                    'unit': _unit(k)} for k, r in reference.items()},
            'budget_from': {'family': 'pid', 'weights': WEIGHTS},
            'budget_penalty': BUDGET_PENALTY,
            'start_check': {'scenario': START_SCENARIO['name'], 'seeds': list(START_SEEDS),
                            'max_pitch_deg': START_PITCH_DEG, 'loops': ['depth'],
                            'families': sorted(f for f, v in FAMILIES.items()
                                               if v['controller'] == 'adrc')}}


def write_yaml(results, path, command, budget, backend, wall_s, reference=None):
    """
    Write the tuned defaults (family -> loop -> flat parameters) with a provenance header and
    the :func:`conditions_of` block.
    """
    how = ('nominal model, noise-free, no current; cost J = IAE + w_tv*TV(actuator) + '
           'w_os*overshoot_pct' if reference is None else
           'noise-aware: each candidate under every entry of conditions.environment, costs '
           'summed; J = IAE + w_os*overshoot_pct within the actuator budget (the travel of a '
           'reference PID), charged above it; ADRC depth candidates must pass the start check')
    procedure = (f'Procedure: auv_bringup_scripts.sim.tuning (Nelder-Mead, {budget} candidates '
                 f'per family and loop, backend {backend!r}), {how}.')
    lines = [
        '# Tuned controller defaults: controller family -> loop -> flat loop parameters',
        '# (the names of auv_adrc_controller.runtime.loop_parameters(kind); build with',
        '# build_loop(kind, tuned_overrides(family, kind))). GENERATED, do not edit by hand.',
        '# Regenerate with:',
        f'#   {command}',
        *(f'# {w}' for w in textwrap.wrap(procedure, 93)),
        f'# Total tuning time {wall_s:.0f} s. Costs (start = derived default -> tuned) per entry.',
        '# conditions: what the gains were tuned in, as data (build_loop takes the tuned values',
        '# only at this u0; runtime.tuned_conditions reads it).',
    ]
    lines += yaml.safe_dump({CONDITIONS: conditions_of(budget, backend, reference)},
                            sort_keys=False, default_flow_style=None,
                            width=95).rstrip().splitlines()
    for fam, loops in results.items():
        lines.append(f'{fam}:')
        for kind, r in loops.items():
            p = r['parts']
            lines.append(f'  # J {r["start_cost"]:.5g} -> {r["cost"]:.5g} '
                         f'(IAE {p.get("iae", 0):.4g}, TV {p.get("tv", 0):.4g}, '
                         f'overshoot {p.get("overshoot_pct", 0):.3g} %), {r["evaluations"]} '
                         'candidates')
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
    ap.add_argument('--nominal', action='store_true',
                    help='the earlier procedure: noise-free runs of the nominal model with the '
                         'travel-charging weights, no actuator budget (default: noise-aware, '
                         'see the module docstring)')
    args = ap.parse_args(argv)
    if args.budget < 3:
        ap.error('--budget must be >= 3')
    t0 = time.perf_counter()
    try:
        res, reference = tune_all(args.families, args.loops, args.budget, args.backend,
                                  nominal=args.nominal)
    except ValueError as err:     # sim.BackendError: the backend cannot run the scenario
        print(f'tuning: {err}', file=sys.stderr)
        return 2
    wall = time.perf_counter() - t0
    cmd = 'python -m auv_bringup_scripts.sim.tuning ' + ' '.join(
        a if ' ' not in a else repr(a) for a in (sys.argv[1:] if argv is None else argv))
    write_yaml(res, args.out, cmd, args.budget, args.backend, wall, reference)
    print(f'wrote {args.out} ({wall:.0f} s)')
    return 0


if __name__ == '__main__':   # pragma: no cover
    sys.exit(main())
