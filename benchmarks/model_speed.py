"""Speed and accuracy benchmark of the auv_model physics core.

Usage::

    .venv/bin/python benchmarks/model_speed.py [--out results.json] [--quick]

Prints a table and (with ``--out``) writes JSON with the keys
``rk4_step_us_reference``, ``rk4_step_us_fast`` (median per call, single vehicle, called from
Python: includes ~2 µs of numba dispatch and allocation), ``rk4_step_us_fast_in_compiled_loop``
(the same step inside compiled code, from the N = 1 batch rate, actuators included),
``speedup_fast_vs_reference`` (same run), ``batch_vehicle_steps_per_s`` (keyed by N =
"1", "10", "100", "1000"; one core, compiled loop, actuators + RK4 per vehicle-step) and
``accuracy_depth_err_m`` (max |z_plant − z_ref| over a 100 s closed-loop dive of the shipped
:class:`auv_model.plant.Plant` at dt = 0.01 s vs ``solve_ivp`` DOP853 at rtol = atol = 1e-12 on
the same held actuator values, see :func:`dive_accuracy`). Targets (issue 3; :mod:`targets` rows
``model_speed.*``, exit code 1 if one fails): fast step ≤ 3 µs, ≥ 2e6 vehicle-steps/s at
N = 1000, depth error ≤ 1 mm.
"""
from __future__ import annotations

import argparse
import json
import math
import os
import platform
import statistics
import sys
import time

import numpy as np
from scipy.integrate import solve_ivp

from auv_model.batch import batch_simulate, pack_batch
from auv_model.fast import pack_params, rk4_step_fast
from auv_model.integrators import step_vehicle
from auv_model.kinematics import quaternion_to_euler
from auv_model.params import Remus100Params
from auv_model.subsystems import trim_level

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import targets as T  # noqa: E402


def _state(u=1.54):
    x = np.zeros(13)
    x[3] = 1.0
    x[7:13] = [u, 0.01, 0.02, 0.01, 0.02, -0.01]
    return x


# Clocks: the machine is shared, so every figure is measured twice: with the process CPU-time
# clock (time spent on a core by this process: insensitive to time-slicing by other jobs; the
# headline numbers) and with the wall clock (``*_wall`` keys, includes contention).
CLOCKS = {'cpu': time.process_time_ns, 'wall': time.perf_counter_ns}


def _per_call_us(run, samples, inner):
    """
    Median time of one call [µs] on each clock: ``run()`` makes ``inner`` calls, timed as one
    block ``samples`` times (the loop over calls stays in ``run``, so no extra call per step is
    timed).
    """
    out = {}
    for name, clock in CLOCKS.items():
        t = []
        for _ in range(samples):
            t0 = clock()
            run()
            t.append((clock() - t0) / 1e3 / inner)
        out[name] = statistics.median(t)
    return out


def time_reference(p, samples, inner=5):
    x, act, vc = _state(), np.array([0.05, -0.02, 157.0]), np.array([0.1, 0.0, 0.0])
    step_vehicle(0.0, x, act, p, vc, 0.005)

    def run():
        for _ in range(inner):
            step_vehicle(0.0, x, act, p, vc, 0.005)
    return _per_call_us(run, samples, inner)


def time_fast(p, samples, inner=5000):
    P = pack_params(p)
    x, act, vc = _state(), np.array([0.05, -0.02, 157.0]), np.array([0.1, 0.0, 0.0])
    rk4_step_fast(x, act, P, vc, 0.005)         # compile / load cache

    def run():
        for _ in range(inner):
            rk4_step_fast(x, act, P, vc, 0.005)
    return _per_call_us(run, samples, inner)


def time_batch(p, sizes, budget_steps, repeats):
    rng = np.random.default_rng(0)
    out = {}
    for n in sizes:
        params = [p.perturbed(rng) for _ in range(min(n, 50))]
        params = (params * (n // len(params) + 1))[:n]
        PP = pack_batch(params)
        X = np.tile(_state(), (n, 1))
        A = np.tile([0.0, 0.0, 157.0], (n, 1))
        CMD = np.tile([0.05, -0.03, 157.0], (n, 1))
        VC = np.zeros((n, 3))
        steps = max(10, budget_steps // n)
        batch_simulate(X, A, CMD, PP, VC, 0.005, 2)   # compile / load cache
        for name, clock in CLOCKS.items():
            rates = []
            for _ in range(repeats):
                t0 = clock()
                batch_simulate(X, A, CMD, PP, VC, 0.005, steps)
                rates.append(n * steps / ((clock() - t0) * 1e-9))
            out.setdefault(name, {})[str(n)] = statistics.median(rates)
    return out


def dive_accuracy(p, t_end=100.0, dt=0.01):
    """Integration error of the shipped :class:`auv_model.plant.Plant` on a closed-loop dive.

    The plant (servos, then one compiled RK4 step with the new actuator values held, quaternion
    normalisation: :meth:`Plant.step`, as the plant node and ``auv sim`` run it) dives under a PD
    pitch hold to θ_d = -8° at a constant 1500 rpm shaft command, from level trim at 1500 rpm
    (actuators start neutral, as in the node). The reference integrates the same ODE (the readable
    :func:`auv_model.dynamics.derivatives`, an implementation independent of the compiled one)
    with ``solve_ivp`` DOP853 at rtol = atol = 1e-12, step by step over each ``dt`` interval with
    the actuator values the plant held on it (zero-order hold, read back from
    :attr:`Plant.actuators`), so the difference is the plant's integration error alone. Returns
    (max |z_plant - z_ref|, depth change, max |δs| in degrees).
    """
    from auv_model.dynamics import derivatives
    from auv_model.plant import Plant
    from auv_model.state import ActuatorCommand, VehicleState
    n = 1500 * math.pi / 30
    tp = trim_level(p, shaft_speed=n)
    theta_d = math.radians(-8.0)
    initial = VehicleState.from_euler((0.0, 0.0, 0.0), (tp.phi, tp.theta, 0.0),
                                      (tp.u, tp.v, tp.w, 0.0, 0.0, 0.0))
    plant = Plant(params=p, dt=dt, initial=initial)
    x_ref = initial.as_vector()
    err = max_fin = 0.0
    steps = int(round(t_end / dt))
    for k in range(steps):
        truth = plant.truth
        _, th, _ = quaternion_to_euler(truth.quaternion)
        fin = tp.stern_plane + 1.5 * (th - theta_d) + 1.0 * truth.nu[4]
        cmd = ActuatorCommand(stern_plane=fin, rudder=0.0, propeller=n)
        plant.step(cmd)
        a = plant.actuators
        act = np.array([a.stern_plane, a.rudder, a.propeller])
        sol = solve_ivp(lambda t, x: derivatives(t, x, act, p), (k * dt, (k + 1) * dt), x_ref,
                        method='DOP853', rtol=1e-12, atol=1e-12)
        x_ref = sol.y[:, -1]
        err = max(err, abs(plant.truth.position[2] - x_ref[2]))
        max_fin = max(max_fin, abs(a.stern_plane))
    return float(err), float(plant.truth.position[2] - initial.position[2]), math.degrees(max_fin)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    ap.add_argument('--out', help='write JSON results to this file')
    ap.add_argument('--quick', action='store_true', help='fewer samples (smoke run)')
    a = ap.parse_args(argv)
    p = Remus100Params()
    ref = time_reference(p, 10 if a.quick else 60)
    fast = time_fast(p, 5 if a.quick else 30)
    batch_all = time_batch(p, [1, 10, 100, 1000], 200_000 if a.quick else 2_000_000,
                           1 if a.quick else 3)
    ref_us, fast_us, batch = ref['cpu'], fast['cpu'], batch_all['cpu']
    err, dz, max_fin = dive_accuracy(p, t_end=20.0 if a.quick else 100.0)
    try:
        load = os.getloadavg()[0]
    except OSError:
        load = float('nan')
    res = {
        'rk4_step_us_reference': ref_us,
        'rk4_step_us_fast': fast_us,
        'speedup_fast_vs_reference': ref_us / fast_us,
        'batch_vehicle_steps_per_s': batch,
        'rk4_step_us_fast_in_compiled_loop': 1e6 / batch['1'],
        'rk4_step_us_reference_wall': ref['wall'],
        'rk4_step_us_fast_wall': fast['wall'],
        'batch_vehicle_steps_per_s_wall': batch_all['wall'],
        'accuracy_depth_err_m': err,
        'accuracy_dive_depth_change_m': dz,
        'accuracy_dive_max_fin_deg': max_fin,
        'targets': [
            T.target('model_speed.rk4_step_us_fast', 'compiled RK4 step, one vehicle, called '
                     'from Python [us]', fast_us, '<=', 3.0, baseline=ref_us),
            T.target('model_speed.batch_vehicle_steps_per_s_1000', 'batch vehicle-steps/s, '
                     'N = 1000, one core', batch['1000'], '>=', 2e6),
            T.target('model_speed.accuracy_depth_err_m', 'depth error of Plant (RK4, dt = '
                     '0.01 s) vs solve_ivp on a closed-loop dive [m]', err, '<=', 1e-3),
        ],
        'meta': {'python': sys.version.split()[0], 'numpy': np.__version__,
                 'machine': platform.machine(), 'quick': a.quick, 'dt_step_s': 0.005,
                 'dive_duration_s': 20.0 if a.quick else 100.0, 'clock': 'process CPU time',
                 'loadavg_1min_at_end': load, 'cpu_count': os.cpu_count()},
    }
    print(f"{'metric':40s} {'CPU clock':>12s} {'wall clock':>12s} {'target':>10s}")
    print(f"{'rk4 step, reference [us]':40s} {ref_us:12.1f} {ref['wall']:12.1f} {'':>10s}")
    print(f"{'rk4 step, fast (numba) [us]':40s} {fast_us:12.3f} {fast['wall']:12.3f} "
          f"{'<= 3':>10s}")
    print(f"{'  fast, inside a compiled loop [us]':40s} {1e6 / batch['1']:12.3f} "
          f"{1e6 / batch_all['wall']['1']:12.3f} {'':>10s}")
    print(f"{'speedup fast vs reference':40s} {ref_us / fast_us:12.0f} "
          f"{ref['wall'] / fast['wall']:12.0f} {'':>10s}")
    for k, v in batch.items():
        tgt = '>= 2e6' if k == '1000' else ''
        print(f"{'batch vehicle-steps/s, N = ' + k:40s} {v:12.3e} "
              f"{batch_all['wall'][k]:12.3e} {tgt:>10s}")
    print(f"{'depth error Plant dt=0.01 vs solve_ivp [m]':40s} {err:12.3e} {'':>12s} "
          f"{'<= 1e-3':>10s}")
    print(f"  (1-min load average at the end: {load:.1f} on {os.cpu_count()} cores)")
    print(f"  (dive: {dz:.1f} m depth change, max |δs| {max_fin:.1f} deg)")
    T.print_targets(res['targets'])
    if a.out:
        with open(a.out, 'w', encoding='utf-8') as fh:
            json.dump(res, fh, indent=2)
    return T.exit_code(res['targets'])


if __name__ == '__main__':
    sys.exit(main())
