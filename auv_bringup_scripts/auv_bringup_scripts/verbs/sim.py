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
"""``auv sim``: run a scenario headless, far faster than real time, and print its metrics."""
import argparse
import json
import math
import os
import sys

from auv_bringup_scripts.argtypes import assignment, did_you_mean, positive_int
from auv_msgs_py.frames import ALL_JOINTS

DESCRIPTION = ('run a scenario headless with the same cores as the ROS nodes (faster than real '
               'time)')
EPILOG = """examples:
  auv sim $(auv sim --list | head -1)                  # a shipped scenario
  auv sim demo                                         # a mission file, headless (see below)
  auv sim dive.yaml -o dive.mcap                       # also write the run as MCAP
  auv sim dive.yaml --controller pid                   # PID baseline on every loop
  auv sim dive.yaml --set depth.td:=fhan --set depth.omega_c:=0.4
  auv sim dive.yaml --monte-carlo 50                   # random +-30 % mismatch and currents
  auv sim dive.yaml --compare adrc,pid --plot cmp.png  # both families, one overlaid report
  auv sim dive.yaml --compare adrc,pid -o cmp.mcap     # ... also keeping cmp_adrc/cmp_pid.mcap
  auv sim dive.yaml --monte-carlo 50 --compare adrc,pid --plot mc.png   # distributions
  auv sim dive.yaml --backend python                   # the readable classes, step by step
  auv sim dive.yaml --check-backends                   # python vs compiled, max diff per signal

backends (--backend):
  auto      the compiled loop when it can run the scenario (not with -o), else python (default)
  compiled  the numba closed loop (sim/fast.py, auv_adrc_controller/fast.py, auv_model/fast.py);
            refuses with the reason what it cannot run (-o recording, state_timeout < period)
  python    the readable classes step by step: LoopRuntime and PlantRuntime, the code the ROS
            nodes run
  Both draw sensor noise and the Gauss-Markov current from the same seeded random stream, so
  they agree to 1e-9 with noise too (--check-backends shows it).

missions:
  A mission file (top-level "mission:", the format of auv bringup --mission) runs headless as
  auv bringup starts it: at rest at the surface, still water, perfect sensors; the mission
  player's own step logic on the measured state, its progress printed as the player logs it,
  until the mission ends (exit 1 if it fails). A scenario can hold a mission instead of
  setpoints (key "mission", with its own initial state, current, noise, controllers). Python
  backend only: a mission's wait steps decide the setpoints from the run.
"""
#: Largest difference between the backends that --check-backends accepts (any signal).
CHECK_TOL = 1e-9
#: Controller families (--controller, --compare): the ``controller`` parameter of every loop.
FAMILIES = ('adrc', 'pid')


def _families(text):
    """``--compare adrc,pid`` -> ``['adrc', 'pid']``: two or more distinct known families."""
    names = [n.strip() for n in text.split(',')]
    for n in names:
        if n not in FAMILIES:
            raise argparse.ArgumentTypeError(
                f'{n!r} is not a controller family{did_you_mean(n, FAMILIES)}; known: '
                f'{", ".join(FAMILIES)} (comma-separated, e.g. adrc,pid)' if n else
                f'{text!r}: an empty name; give families separated by commas, e.g. adrc,pid')
    if len(set(names)) != len(names):
        raise argparse.ArgumentTypeError(f'{text!r} names a family twice')
    if len(names) < 2:
        raise argparse.ArgumentTypeError(f'{text!r}: compare at least two families, e.g. '
                                         'adrc,pid (one family: --controller)')
    return names


def _loop_assignment(text):
    """
    ``--set LOOP.PARAM:=VALUE`` (or ``=VALUE``; LOOP speed|depth|heading, or the node name
    ``depth_controller`` as ``auv bringup --set`` writes it) -> ``(loop, param, value)``, the
    parameter checked against the controller's declared loop parameters.
    """
    from auv_bringup_scripts.launch.param_check import check_value, LOOP_KINDS
    from auv_adrc_controller.runtime import loop_parameters
    scope, name, value = assignment(text)
    loop = scope[:-len('_controller')] if scope.endswith('_controller') else scope
    if loop not in LOOP_KINDS:
        raise argparse.ArgumentTypeError(
            f'{text!r}: {scope!r} is not a loop; expected LOOP.PARAM:=VALUE with LOOP '
            f'speed|depth|heading{did_you_mean(loop, LOOP_KINDS)}')
    rows = {row[0]: row for row in loop_parameters(loop)}
    if name not in rows:
        raise argparse.ArgumentTypeError(
            f'{text!r}: {name} is not a parameter of the {loop} loop'
            + did_you_mean(name, rows))
    value, problem = check_value(rows[name], value)
    if problem:
        raise argparse.ArgumentTypeError(f'{text!r}: {name}: {problem}')
    return loop, name, value


def add_arguments(parser):
    parser.add_argument('scenario', nargs='?',
                        help='scenario or mission YAML file (or a shipped name); every key '
                        'with its default, range and unit: docs/scenario_file.md')
    parser.add_argument('--list', action='store_true',
                        help='list the shipped scenarios and missions')
    parser.add_argument('-o', '--output', help='write the run as MCAP (rosbag2 layout)')
    parser.add_argument('--overwrite', action='store_true',
                        help='replace an existing --output or --plot file')
    parser.add_argument('--controller', choices=FAMILIES,
                        help='controller family for every loop (overrides the scenario)')
    parser.add_argument('--td', choices=('linear', 'fhan', 'improved'),
                        help='ADRC tracking differentiator for every loop')
    parser.add_argument('--set', type=_loop_assignment, action='append', default=[],
                        metavar='LOOP.PARAM:=VALUE',
                        help='override one loop parameter (LOOP speed|depth|heading; = works '
                             'as well as :=); repeatable')
    parser.add_argument('--duration', type=float, help='override the scenario duration [s]')
    parser.add_argument('--monte-carlo', type=positive_int, metavar='N',
                        help='N runs with random +-30 %% hydrodynamic mismatch and currents '
                             '(the same N draws for each --compare family); with --plot, the '
                             'distributions of IAE, overshoot, settling and fin travel')
    parser.add_argument('--compare', type=_families, metavar='FAMILY,FAMILY',
                        help='run the scenario once per controller family (%s) and write one '
                             'overlaid report, as `auv report a.mcap b.mcap` does: a legend and '
                             'a metrics table per run (PNG: --plot, default '
                             '<scenario>_compare.png); with -o X.mcap each run is also recorded '
                             'as X_<family>.mcap (python backend) and the report then also shows '
                             'the depth ESO disturbance estimate' % ','.join(FAMILIES))
    parser.add_argument('--backend', choices=('auto', 'compiled', 'python'), default='auto',
                        help='simulation backend (see "backends" below; default auto)')
    parser.add_argument('--check-backends', action='store_true',
                        help='run the scenario on both the python and the compiled backend, print '
                             'the largest difference per signal; exit 1 if any exceeds '
                             f'{CHECK_TOL:g}')
    parser.add_argument('--json', action='store_true', help='print the metrics as JSON')
    parser.add_argument('--plot', metavar='PNG',
                        help='write a figure: depth/pitch/stern plane of the run; with --compare '
                             'the overlaid report; with --monte-carlo the metric distributions '
                             'per family')


#: Bytes the time series of one run hold per control period, with margin (result arrays, the
#: fast backend's buffers and the metrics' copies are about 50 float64 per sample).
BYTES_PER_SAMPLE = 64 * 8


def memory_problem(scn):
    """
    Why ``scn`` would not fit in the memory available now, or None. The run keeps every
    sample in memory; refusing up front beats a MemoryError (or the OOM killer) mid-run.
    """
    need = (scn.duration / scn.period + 1) * BYTES_PER_SAMPLE
    try:
        avail = os.sysconf('SC_AVPHYS_PAGES') * os.sysconf('SC_PAGE_SIZE')
    except (ValueError, OSError, AttributeError):  # not available on this system: do not guess
        return None
    if need <= avail / 2:
        return None
    return (f'a run of {scn.duration:g} s at a {scn.period:g} s control period needs about '
            f'{need / 2**30:.1f} GiB for its time series; {avail / 2**30:.1f} GiB of memory are '
            'free: shorten the scenario or --duration')


def scenario_dir(kind='scenarios'):
    from auv_bringup_scripts.paths import share_dir
    return os.path.join(share_dir('auv_bringup_scripts'), 'config', kind)


def shipped():
    """Paths of the shipped scenarios, then the shipped missions."""
    return [os.path.join(scenario_dir(kind), f) for kind in ('scenarios', 'missions')
            for f in sorted(os.listdir(scenario_dir(kind))) if f.endswith('.yaml')]


def resolve(name):
    if os.path.exists(name):
        return name
    for cand in shipped():
        if os.path.basename(cand) in (name, name + '.yaml'):
            return cand
    return name


def _fmt(v, unit=''):
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return 'n/a'
    return f'{v:.3f}{unit}'


def format_metrics(m, rtf=None):
    """The metrics table printed by ``auv sim``."""
    lines = [f'{"loop":<8} {"IAE":>9} {"ITAE":>10} {"overshoot":>10} {"settling":>9}',
             '-' * 50]
    for kind in ('depth', 'speed', 'heading'):
        x = m.get(kind)
        if x is None:
            lines.append(f'{kind:<8} {"(no setpoint)":>9}')
            continue
        lines.append(f'{kind:<8} {_fmt(x["iae"]):>9} {_fmt(x["itae"]):>10} '
                     f'{_fmt(x["overshoot_pct"], " %"):>10} {_fmt(x["settling_s"], " s"):>9}')
    lines.append('')
    # saturated: the applied actuator at its limit; cmd sat.: the commands (metrics docstring)
    lines.append(f'{"actuator":<12} {"total var.":>11} {"rate rms":>9} {"saturated":>10} '
                 f'{"cmd sat.":>9}')
    for j in ALL_JOINTS:
        x = m[j]
        lines.append(f'{j:<12} {_fmt(x["total_variation"]):>11} {_fmt(x["rate_rms"]):>9} '
                     f'{_fmt(x["saturated_pct"], " %"):>10} '
                     f'{_fmt(x.get("cmd_saturated_pct"), " %"):>9}')
    if rtf is not None:
        lines.append(f'\nstable: {m["stable"]}   real-time factor: {rtf:.0f}x')
    return '\n'.join(lines)


def main(args):
    from auv_bringup_scripts import sim
    if args.list:
        print('\n'.join(shipped()))
        return 0
    if not args.scenario:
        print('auv sim: a scenario file is required (see auv sim --list)', file=sys.stderr)
        return 2
    try:
        scn = sim.load_scenario(resolve(args.scenario))
    except sim.ScenarioError as err:
        hint = ''
        if not os.path.exists(args.scenario) and os.sep not in args.scenario:
            names = [os.path.basename(f)[:-5] for f in shipped()]
            hint = (f'; not a file, and not a shipped scenario{did_you_mean(args.scenario, names)}'
                    f' (shipped: {", ".join(names)}; auv sim --list)')
        print(f'auv sim: {err}{hint}', file=sys.stderr)
        return 2
    if args.duration is not None:
        if not (math.isfinite(args.duration) and 0 < args.duration <= sim.MAX_DURATION_S):
            print(f'auv sim: --duration must be a positive number of seconds, at most '
                  f'{sim.MAX_DURATION_S:g} (as in a scenario file)', file=sys.stderr)
            return 2
        scn = sim.Scenario(**{**scn.__dict__, 'duration': args.duration})
    problem = memory_problem(scn)
    if problem:
        print(f'auv sim: {problem}', file=sys.stderr)
        return 2
    overrides = {k: {} for k in ('speed', 'depth', 'heading')}
    for k in overrides:
        if args.controller:
            overrides[k]['controller'] = args.controller
        if args.td:
            overrides[k]['td'] = args.td
    for loop, name, value in args.set:
        overrides[loop][name] = float(value) if isinstance(value, int) and not isinstance(
            value, bool) else value
    if args.compare and args.controller:
        print('auv sim: --compare runs each family it names; leave out --controller',
              file=sys.stderr)
        return 2
    if args.compare and args.check_backends:
        print('auv sim: --check-backends runs one scenario without --compare', file=sys.stderr)
        return 2
    if args.compare and args.monte_carlo and args.output:
        print('auv sim: --monte-carlo does not record (-o); leave out -o', file=sys.stderr)
        return 2
    outputs = [args.plot]
    if args.compare and not args.monte_carlo:
        args.plot = args.plot or f'{scn.name}_compare.png'
        outputs = [args.plot] + ([_family_bag(args.output, f) for f in args.compare]
                                 if args.output else [])
    else:
        outputs.append(args.output)
    from auv_bringup_scripts.paths import output_problem
    for path in outputs:  # refuse now, not after the run
        problem = None if path is None else output_problem(path, args.overwrite)
        if problem:
            print(f'auv sim: {problem}', file=sys.stderr)
            return 2
    try:
        if args.check_backends:
            if args.output or args.monte_carlo:
                print('auv sim: --check-backends runs one scenario without --output or '
                      '--monte-carlo', file=sys.stderr)
                return 2
            return _check_backends(sim, scn, overrides, args.json)
        if args.monte_carlo:
            return _monte_carlo(sim, scn, overrides, args)
        if args.compare:
            return _compare(sim, scn, overrides, args)
        res = sim.run(scn, record=args.output, overrides=overrides, overwrite=args.overwrite,
                      backend=args.backend)
    except (sim.ScenarioError, ValueError) as err:  # ValueError: a --set the loop refuses
        print(f'auv sim: {err}', file=sys.stderr)
        return 2
    m = res.metrics()
    if scn.mission is not None:
        m['mission'] = {'status': res.mission_status, 'events': res.events}
    if args.json:
        print(json.dumps(m, indent=2, default=float))
    else:
        if res.events:
            print('\n'.join(res.events) + '\n')
        if res.mission_status == 'running':
            print(f'auv sim: the mission was still running after {scn.duration:g} s (duration)',
                  file=sys.stderr)
        print(f'scenario {scn.name}: {res.t[-1]:.1f} s simulated in {res.wall_s:.2f} s')
        print(format_metrics(m, res.rtf))
    if args.output:
        print(f'\nwrote {args.output}  (auv bag info {args.output}; auv report {args.output} '
              f'-o report.png)')
    if args.plot:
        from auv_bringup_scripts.sim.plots import plot_runs
        plot_runs({'run': res}, args.plot)
        print(f'wrote {args.plot}')
    return 0 if res.stable and res.mission_status in ('', 'done') else 1


def _with_family(overrides, family):
    """``overrides`` with every loop's ``controller`` set to ``family``."""
    return {k: {**v, 'controller': family} for k, v in overrides.items()}


def _family_bag(output, family):
    """``cmp.mcap`` -> ``cmp_<family>.mcap``: where ``--compare -o`` records a family's run."""
    stem, ext = os.path.splitext(output)
    return f'{stem}_{family}{ext or ".mcap"}'


def _compare(sim, scn, overrides, args):
    """``--compare``: the scenario once per family, one overlaid report (:mod:`report`)."""
    from auv_bringup_scripts import report
    from auv_bringup_scripts.verbs.report import clean_json, report_runs
    loaded, stable = [], []
    for fam in args.compare:
        bag = _family_bag(args.output, fam) if args.output else None
        res = sim.run(scn, record=bag, overrides=_with_family(overrides, fam),
                      overwrite=args.overwrite, backend=args.backend)
        stable.append(res.stable)
        where = bag or f'auv sim {scn.name} --controller {fam}'
        loaded.append((fam, where, report.load_run(bag) if bag else
                       report.run_from_sim(res, where)))
    items, _steps = report_runs(loaded, 2.0, echo=not args.json)
    if args.json:
        print(json.dumps({label: clean_json(m) for label, _r, m in items}, indent=2))
    report.plot_runs(items, args.plot, title=f'auv sim {scn.name}: '
                     + ' vs '.join(args.compare))
    print(f'{"" if args.json else chr(10)}wrote {args.plot}'
          + (f' and {", ".join(r[1] for r in loaded)}' if args.output else ''),
          file=sys.stderr if args.json else sys.stdout)
    for fam, ok in zip(args.compare, stable):
        if not ok:
            print(f'auv sim: the {fam} run diverged (unstable)', file=sys.stderr)
    return 0 if all(stable) else 1


def _monte_carlo_scenarios(sim, scn, n):
    """
    ``n`` variants of ``scn``: random +-30 % hydrodynamic mismatch and a current of up to
    0.3 m/s from a random direction, drawn from the scenario's seed.
    """
    import numpy as np
    rng = np.random.default_rng(scn.seed)
    out = []
    for _ in range(n):
        ang = rng.uniform(0, 2 * math.pi)
        speed = rng.uniform(0.0, 0.3)
        out.append(sim.Scenario(**{**scn.__dict__, 'seed': int(rng.integers(2**31)),
                                   'mismatch': {'spread': 0.3, 'seed': int(rng.integers(2**31))},
                                   'current': {**scn.current, 'north': speed * math.cos(ang),
                                               'east': speed * math.sin(ang)}}))
    return out


def _monte_carlo_summary(rows):
    import numpy as np
    depth = [r['depth'] for r in rows if r.get('depth')]
    out = {'runs': len(rows), 'stable_frac': float(np.mean([r['stable'] for r in rows]))}
    if depth:
        out['depth_iae_p95'] = float(np.percentile([d['iae'] for d in depth], 95))
        out['depth_overshoot_pct_p95'] = float(np.nanpercentile(
            [d['overshoot_pct'] for d in depth], 95))
    return out


def _monte_carlo(sim, scn, overrides, args):
    draws = _monte_carlo_scenarios(sim, scn, args.monte_carlo)
    fams = args.compare or [None]
    runs = {}
    for fam in fams:
        ov = overrides if fam is None else _with_family(overrides, fam)
        name = fam or args.controller or 'as configured'
        runs[name] = [sim.run(s, overrides=ov, backend=args.backend).metrics() for s in draws]
    summary = {name: _monte_carlo_summary(rows) for name, rows in runs.items()}
    doc = summary if args.compare else next(iter(summary.values()))
    if args.json:
        print(json.dumps(doc, indent=2))
    else:
        for name, out in summary.items():
            if args.compare:
                print(f'== {name} ==')
            print('\n'.join(f'{k:<26} {v:.4g}' if isinstance(v, float) else f'{k:<26} {v}'
                            for k, v in out.items()))
    if args.plot:
        from auv_bringup_scripts.sim.plots import plot_distributions
        plot_distributions(runs, args.plot, title=f'auv sim {scn.name} --monte-carlo '
                           f'{args.monte_carlo}: +-30 % mismatch, currents up to 0.3 m/s')
        print(f'wrote {args.plot}', file=sys.stderr if args.json else sys.stdout)
    return 0 if all(out['stable_frac'] == 1.0 for out in summary.values()) else 1


def _check_backends(sim, scn, overrides, as_json):
    diff, a, b = sim.compare(scn, overrides)
    worst = max(diff.values())
    ok = worst <= CHECK_TOL
    if as_json:
        print(json.dumps({'max_abs_diff': diff, 'tolerance': CHECK_TOL, 'pass': ok,
                          'wall_s': {'python': a.wall_s, 'compiled': b.wall_s}}, indent=2))
    else:
        print(f'scenario {scn.name}: {a.t[-1]:.1f} s simulated, python {a.wall_s:.2f} s, '
              f'compiled {b.wall_s:.3f} s')
        print(f'{"signal":<20} {"max |python - compiled|":>24}')
        for name, d in diff.items():
            print(f'{name:<20} {d:>24.3g}{"  > tolerance" if d > CHECK_TOL else ""}')
        print(f'\n{"agree" if ok else "DIFFER"}: largest difference {worst:.3g} '
              f'(tolerance {CHECK_TOL:g})')
    return 0 if ok else 1
