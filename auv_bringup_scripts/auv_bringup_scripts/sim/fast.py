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
Scenario front end of the compiled closed loop (:mod:`auv_adrc_controller.fast`).

:func:`simulate` runs one scenario with exactly the step order, arithmetic and random numbers
(sensor noise, Gauss-Markov current) of :func:`auv_bringup_scripts.sim.run` on its python backend
(tested to 1e-9 for every controller variant and shipped scenario) and returns the same
:class:`~auv_bringup_scripts.sim.SimResult`; it is ``sim.run``'s ``compiled`` backend (and
``auto``'s choice when not recording), and the tuner and the benchmarks use it for their
thousands of runs.
"""
import math
import time

from auv_adrc_controller import engine
from auv_adrc_controller.fast import compile_loop, LOOP_ORDER, NotSupported, NPL
from auv_bringup_scripts.sim.runner import _samples, build_loops, result
from auv_bringup_scripts.sim.scenario import _vehicle, environment, initial_state

import numpy as np

__all__ = ['simulate', 'simulate_many', 'compile_scenario', 'NotSupported', 'supported']


def supported(scn, overrides=None):
    """True when :func:`simulate` can run ``scn`` with ``overrides``."""
    try:
        compile_scenario(scn, overrides)
    except NotSupported:
        return False
    return True


def compile_scenario(scn, overrides=None):
    """
    Packed loop parameters (3, NPL) of a scenario with ``overrides`` (as ``sim.run``).

    Raises :class:`NotSupported` (with the loop and the reason) for a variant without a compiled
    version, ``sim.ScenarioError`` for invalid parameters.
    """
    if scn.state_timeout < scn.period:
        raise NotSupported(f'state_timeout {scn.state_timeout:g} s is shorter than the period '
                           f'{scn.period:g} s: the loops would enter failsafe at every state, '
                           'which the compiled loop does not model')
    LP = np.zeros((3, NPL))
    period_ns = round(scn.period * 1e9)
    loops = build_loops(scn, overrides)
    for j, kind in enumerate(LOOP_ORDER):
        try:
            LP[j] = compile_loop(kind, loops[kind], scn.period, period_ns * 1e-9)
        except NotSupported as err:
            raise NotSupported(f'{kind} loop: {err}') from None
    return LP


def simulate(scn, overrides=None, params=None, current=None, LP=None):
    """
    Run ``scn`` on the compiled path; returns a ``sim.SimResult``.

    Sensor noise and the Gauss-Markov current are drawn by
    :func:`auv_model.environment.draw_run` from the scenario's ``seed`` -- the numbers the
    readable plant of ``sim.run(backend='python')`` draws, in the same order.

    Parameters
    ----------
    scn : auv_bringup_scripts.sim.Scenario
        The scenario to run.
    overrides : dict, optional
        loop -> flat parameter overrides, as :func:`auv_bringup_scripts.sim.run`.
    params : Remus100Params, optional
        The simulated vehicle (default: the scenario's, i.e. nominal or ``mismatch``).
    current : (3,) array, optional
        Mean NED current (default: the scenario's mean current); the scenario's Gauss-Markov
        part, if any, is added.
    LP : (3, NPL) array, optional
        Pre-compiled loops (:func:`compile_scenario`), to skip the build.

    """
    from auv_model.environment import draw_run
    if params is None:
        params = _vehicle(scn)
    if LP is None:
        LP = compile_scenario(scn, overrides)
    cur_model, noise = environment(scn, mean=current)
    substeps = round(scn.period * 1e9) // round(scn.dt * 1e9)
    n = _samples(scn)
    t0 = time.perf_counter()     # the random draw counts in the wall time
    if cur_model.stochastic or noise is not None:
        VC, NZ = draw_run(cur_model, noise, scn.seed, float(scn.dt), (n - 1) * substeps, n)
        if VC.shape[0] == 0:
            VC = cur_model.velocity(np.zeros((1, 3)))
        if not cur_model.stochastic:
            VC = VC[:1]                # constant: one row
    else:
        VC, NZ = cur_model.velocity(np.zeros((1, 3))), None
    if scn.current_changes and current is None:
        VC = _changed_current(scn, VC, cur_model.mean, (n - 1) * substeps, substeps)
    elif scn.current_changes:
        raise NotSupported('a scenario whose current changes mid-run with a replaced mean '
                           'current (Monte Carlo)')
    NZ = np.zeros((0, 12)) if NZ is None else NZ
    trace = engine.run_compiled(initial_state(scn).as_vector(), params, LP, VC, NZ,
                                float(scn.dt), float(scn.period), n, list(scn.setpoints), t0=t0)
    return result(scn, trace)


def _changed_current(scn, VC, mean0, n_steps, substeps):
    """
    The per-step current table with the scenario's mid-run mean changes: from the control
    step at or after each change's t (when ``sim.run`` applies it, before that period's
    integration), the mean is the new one; the Gauss-Markov part is unchanged, as
    :meth:`auv_model.plant.Plant.set_disturbance` keeps it.
    """
    VC = np.array(np.broadcast_to(VC, (max(n_steps, 1), 3)) if VC.shape[0] == 1 else VC,
                  dtype=float)
    for t, mean in scn.current_changes:
        k = int(math.ceil(t / scn.period - 1e-9))
        VC[k * substeps:] += np.asarray(mean) - mean0
        mean0 = np.asarray(mean)
    return VC


def simulate_many(scn, params_list, currents, overrides=None):
    """
    Monte Carlo helper: one compiled run per (vehicle parameters, constant current) pair.

    The controllers are compiled once (designed on the nominal model) and shared. Returns a list
    of ``SimResult``.
    """
    LP = compile_scenario(scn, overrides)
    return [simulate(scn, params=p, current=c, LP=LP) for p, c in zip(params_list, currents)]
