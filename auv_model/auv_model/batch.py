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
Batch simulation: N vehicles at once, each with its own parameters (Monte Carlo campaigns).

Arrays have a leading vehicle axis: states ``X`` (N, 13), actuators ``A`` (N, 3), commands
``CMD`` (N, 3), packed parameters ``PP`` (N, :data:`~auv_model.fast.N_PARAMS`) from
:func:`pack_batch`, currents ``VC`` (N, 3) in NED. The compiled kernels loop over vehicles on
one core and share the per-vehicle code of :mod:`auv_model.fast`, so a batch run equals N
single-vehicle runs to rounding (1e-12, tested; fast-math re-association may differ by ulps).
"""
from __future__ import annotations

from auv_model.fast import (_alphas, _rk4_into, _servo, N_PARAMS, P_FINMAX, P_FINRATE, P_NMAX,
                            pack_params)

import numba
import numpy as np

__all__ = ['pack_batch', 'batch_step', 'batch_simulate', 'BatchPlant']


def pack_batch(params_list):
    """(N, N_PARAMS) array from a sequence of :class:`~auv_model.params.Remus100Params`."""
    params_list = list(params_list)
    if not params_list:
        raise ValueError('pack_batch: need at least one parameter set')
    return np.stack([pack_params(p) for p in params_list])


def _check(X, A, CMD, PP, VC):
    X = np.ascontiguousarray(X, dtype=float)
    n = X.shape[0] if X.ndim == 2 else -1
    for name, arr, w in (('X', X, 13), ('A', A, 3), ('CMD', CMD, 3), ('PP', PP, N_PARAMS),
                         ('VC', VC, 3)):
        a = np.asarray(arr)
        if a.shape != (n, w):
            raise ValueError(f'{name} must have shape (N, {w}) with N = {n}, got {a.shape}')
        if not np.all(np.isfinite(a)):
            raise ValueError(f'{name} must be finite')
    return (X, np.ascontiguousarray(A, dtype=float), np.ascontiguousarray(CMD, dtype=float),
            np.ascontiguousarray(PP, dtype=float), np.ascontiguousarray(VC, dtype=float))


@numba.njit(cache=True, nogil=True)
def _batch_run(X, A, CMD, PP, VC, dt, n_steps, counts):
    n = X.shape[0]
    k1 = np.empty(13)
    k2 = np.empty(13)
    k3 = np.empty(13)
    k4 = np.empty(13)
    tmp = np.empty(13)
    xo = np.empty(13)
    for i in range(n):
        x = X[i]
        P = PP[i]
        af, an = _alphas(P, dt)
        fmax, frate, nmax = P[P_FINMAX], P[P_FINRATE], P[P_NMAX]
        cs, cr, cn = CMD[i, 0], CMD[i, 1], CMD[i, 2]
        ds, dr, sn = A[i, 0], A[i, 1], A[i, 2]
        n_s = 0
        n_r = 0
        n_n = 0
        for _ in range(n_steps):
            # actuators first (same order as fast.plant_step_fast), then RK4 with them held
            ds, ps, rs = _servo(ds, cs, fmax, frate, af, dt)
            dr, pr, rr = _servo(dr, cr, fmax, frate, af, dt)
            sn, pn, rn = _servo(sn, cn, nmax, -1.0, an, dt)
            n_s += ps or rs
            n_r += pr or rr
            n_n += pn or rn
            _rk4_into(x, ds, dr, sn, P, VC[i, 0], VC[i, 1], VC[i, 2], dt, xo, k1, k2, k3, k4,
                      tmp)
            for j in range(13):
                x[j] = xo[j]
        A[i, 0] = ds
        A[i, 1] = dr
        A[i, 2] = sn
        counts[i, 0] += n_s
        counts[i, 1] += n_r
        counts[i, 2] += n_n


def batch_simulate(X, A, CMD, PP, VC, dt, n_steps):
    """
    Advance N vehicles by ``n_steps`` steps of ``dt`` with constant commands and currents.

    Returns
    -------
    X_new : (N, 13), A_new : (N, 3), saturation_counts : (N, 3) int
        New arrays; the inputs are not modified.

    """
    X, A, CMD, PP, VC = _check(X, A, CMD, PP, VC)
    if not dt > 0 or int(n_steps) < 0:
        raise ValueError('batch_simulate: need dt > 0 and n_steps >= 0')
    X = X.copy()
    A = A.copy()
    counts = np.zeros((X.shape[0], 3), dtype=np.int64)
    _batch_run(X, A, CMD, PP, VC, float(dt), int(n_steps), counts)
    return X, A, counts


def batch_step(X, A, CMD, PP, VC, dt):
    """One step for N vehicles: returns (X_new, A_new, saturated (N, 3) bool)."""
    Xn, An, counts = batch_simulate(X, A, CMD, PP, VC, dt, 1)
    return Xn, An, counts > 0


class BatchPlant:
    """
    N independent vehicles stepped together (truth only; no sensor noise).

    Parameters
    ----------
    params_list : sequence of Remus100Params
    X0 : (N, 13) initial states
    dt : float
    current_ned : (N, 3) or (3,), optional constant current per vehicle

    """

    def __init__(self, params_list, X0, dt=0.005, current_ned=None):
        self.PP = pack_batch(params_list)
        n = self.PP.shape[0]
        self.X = np.array(X0, dtype=float)
        if self.X.shape != (n, 13):
            raise ValueError(f'X0 must have shape ({n}, 13), got {self.X.shape}')
        self.A = np.zeros((n, 3))
        vc = np.zeros(3) if current_ned is None else np.asarray(current_ned, dtype=float)
        self.VC = np.array(np.broadcast_to(vc, (n, 3)))
        if not dt > 0:
            raise ValueError(f'dt must be > 0, got {dt!r}')
        self.dt = float(dt)
        self.t = 0.0
        self.saturation_counts = np.zeros((n, 3), dtype=np.int64)

    def step(self, CMD, n_steps=1):
        """Advance by ``n_steps`` with commands ``CMD`` (N, 3) held."""
        self.X, self.A, c = batch_simulate(self.X, self.A, CMD, self.PP, self.VC, self.dt,
                                           n_steps)
        self.saturation_counts += c
        self.t += n_steps * self.dt
