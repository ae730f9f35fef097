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
REMUS 100 loop designs: speed, depth and heading, ADRC or PID, built by :func:`make_loop`.

Every loop has the same shell::

    loop.reset(state)                               # bumpless: start at the measured state
    cmd = loop.update(setpoint, state, dt)          # actuator command (rad or rad/s)
    labels, values = loop.debug

``state`` is any object with ``.position`` [x, y, z] (NED, m), ``.euler`` (phi, theta, psi) [rad]
and ``.nu`` [u v w p q r] (body FRD); :class:`auv_model.state.VehicleState` is one.

**Where the numbers come from.** ``b0`` and the default bandwidths follow from the decoupled
linear models at the operating speed ``u0`` (``auv_model.subsystems.decouple``; reference section
3.h), never from typed constants: ``b0_speed_shaft`` for speed, ``b0_pitch`` (< 0 with Prestero's
fin sign) for the pitch loop, ``-u0`` for depth-from-pitch, ``b0_depth3 = -u0 b0_pitch`` for the
single third-order depth loop and ``b0_yaw`` (< 0) for heading. Default bandwidths are set relative
to the open-loop dynamics of the same models (the diving model's pitch restoring frequency
``sqrt(-A[q, theta])`` and the surge pole ``-A_speed``) and the actuator limits of the parameter
set (fin limit and fin rate), see :func:`default_design`.

**The plant is open-loop unstable** (``docs/model_stability.md``, :mod:`auv_model.stability`):
a real sway-yaw pole (+0.96 1/s at 1.5 m/s) and an unstable heave-pitch pair. Two design
formulas take it into account: the inner pitch bandwidth is at least twice the largest
unstable growth rate of the (w, q, theta) model (``wc_in >= 2 sigma_u``: a loop must cross
over above about twice an unstable pole; Stein 2003, Astrom & Murray 2008) -- at 1.0 and
1.5 m/s the old rule ``1.5 sqrt(-A[q, theta])`` is already above it and binds, at 2.0 m/s
the new bound does (1.98 instead of 1.27 rad/s) --; and the heading PID's Nomoto model
``m r' + d r = delta`` takes ``d = m / T`` from Nomoto's first-order time constant
``T = T1 + T2 - T3`` of the two-state sway-yaw model, which is negative (course-unstable),
instead of ``m |A[r, r]|``, which assumed a damped yaw (``d`` -0.515 instead of +0.308 at
1.5 m/s, so the derivative gain rises from 0.95 to 1.77). Evidence (untuned PID, full plant at
1.5 m/s, dt = 0.01 s): on a 5 deg heading step the overshoot falls from 2.4 to 0.6 deg, IAE
from 31 to 11 deg s, settling into 2 % from > 40 s to 11 s; on a 45 deg step, where the rudder
saturates, the old, less damped gains are faster (IAE 182 vs 230 deg s, overshoot 9.2 vs
8.9 deg). The tuned gains (``config/tuned_gains.yaml``) set ``pid_d`` themselves.

**Depth structure: cascade.** Two structures are implemented and compared on the full nonlinear
plant (:func:`compare_depth_structures`, exercised by the unit tests):

* ``'cascade'`` (default): outer first-order ADRC ``z' = -u0 theta + f`` with virtual input
  ``theta_d`` (the ESO is fed the *measured* pitch, the virtual input actually applied), limited to
  ``+/- theta_max``; inner second-order ADRC ``theta'' = f + b0_pitch delta_s`` on the stern plane.
* ``'single'``: one third-order ADRC from stern plane to depth, ``z''' = f + b0_depth3 delta_s``.

Evidence (10 m step from 0 m at 1.5 m/s, dt = 0.01 s, full 6-DOF plant at 200 Hz RK4, default
gains, ``theta_max = 10 deg``, speed loop at 1.5 m/s, actuators at rest at t = 0 as in ``auv
sim``; run through the closed-loop engine by :func:`compare_depth_structures` and asserted in
``tests/unit/auv_adrc_controller/test_loops.py``), on the Prestero model with net buoyancy
reduced to W - B = 0 / -3 N (see the trim note below):

=============  ============  ==================  ===============
structure      overshoot     settle into 0.1 m   fin travel
=============  ============  ==================  ===============
cascade        0.4 / 0.8 %   46 / 53 s           0.17 / 0.25 rad
single (3rd)   112 / 46 %    not within 100 s    0.50 / 0.28 rad
PID cascade    0.2 / 0 %     43 / 50 s           1.22 / 1.23 rad
=============  ============  ==================  ===============

The single third-order loop (``omega_c = 0.2``, ``omega_o = 1.0``) is not usable: its observer has
to estimate the third derivative of depth through the non-minimum-phase heave response (a
positive ``delta_s`` first lifts the vehicle through ``Z_uuds`` before the pitch change dives it,
reference 3.h) and through the fin-rate limit; pitch is not limited (it reached -32 / -16 deg),
so it overshoots heavily. The cascade limits the pitch command (``theta_max``) and keeps the fin
small. **Cascade is the default.**

**Surface rule (not in the paper).** A depth setpoint shallower than ``surface_depth`` (default 0.5
m) is the surface, and while the measured depth is shallower than that too, both cascades (ADRC and
PID) command level pitch, ``theta_d = 0``: the inner pitch loop keeps the vehicle level and its
positive buoyancy floats it up and holds it awash. The outer ADRC keeps running with its output
unused (its ESO is fed the measured pitch either way, so its estimates are current when the vehicle
leaves the surface); the outer PI is frozen (no windup). A deeper setpoint or a deeper vehicle is
the normal cascade: ``auv setpoint depth 0`` from 10 m climbs at ``theta_max`` to 0.5 m, then
floats. ``surface_depth = 0`` switches the rule off; the single third-order loop has no pitch
command and ignores it. Why: at the waterline the depth loop is asked to hold a depth that the
hull's buoyancy already fixes (the surface model of :func:`auv_model.dynamics.submerged_fraction`
makes heave stiff), so the pitch it commands no longer moves the vehicle up or down and, under way,
the vehicle pitches up out of control. Seen (headless, 1.5 m/s, held at the depth first measured at
the surface): pitch +21 deg with the stern plane saturated nose-down and the surge falling from
1.45 to 0.29 m/s; which is consistent with heave pinned at the surface, so that pitch becomes angle
of attack and the hull's Munk moment is not relieved by the vehicle rising. With the plant's sensor
noise on (``disturbed_step_10m``'s levels) the everyday start from rest at the surface (speed 1.5
m/s, held there 60 s, then a 5 m dive; ``test_everyday_start.py``) passed for 13 / 11 / 11 / 16 of
20 noise seeds without the rule for ``adrc_improved`` / ``adrc_fhan`` / ``ladrc`` / ``adrc_rate``
with the committed (noise-aware) gains, and 20 of 20 with it (14 / 12 / 12 without it with the
earlier, noise-free gains). PID's inner pitch loop cannot hold the vehicle level there with or
without the rule (0 of 20; the test's strict xfail): a fixed PID designed at 1.5 m/s, while ADRC's
observer takes the surface's extra pitch moment as disturbance. The rule needs pitch-observer
bandwidth: at half the earlier gains' ``omega_o_pitch`` the linear ESO failed every seed with it (9
of 20 without), the rate-aided ESO passed all 20; the tuning therefore checks every ADRC depth
candidate on this start (``auv_bringup_scripts.sim.tuning``).

**Trim note (plant finding).** With Prestero's own buoyancy and heave-drag pair (B = 308 N, i.e.
9 N positively buoyant, ``Z_ww = -131``) steady level flight needs -10.9 deg of stern plane at
1.54 m/s and -20.9 deg, beyond the 13.6 deg limit, at 1 m/s: the hull lift needs a heave
velocity ``w`` to carry the 9 N, and the Munk moment ``M_uw u w`` of that ``w`` has to be
cancelled by the fin, leaving little authority. The nominal set therefore takes the DSTO pair
(B = 302.34 N, ``Z_ww = -1310``; :mod:`auv_model.params`), which trims at -3.3 deg at 1.54 m/s
and -5.6 deg at 1 m/s (``tests/unit/auv_model/test_subsystems.py`` checks both sets). The
pitch limit of 10 deg (not Fossen's 30 deg) is a plant constraint too: at steeper nose-down
pitch the buoyancy component along x (B - W times sin theta) adds to the drag the ~4 N of
thrust must overcome, and a slowing vehicle loses fin authority.

References
----------
.. [1] T. Prestero, MIT/WHOI MS thesis, 2001 (REMUS model, Ch. 9 depth autopilot).
.. [2] T. I. Fossen, "Handbook of Marine Craft Hydrodynamics and Motion Control", 2nd ed., 2021.
.. [3] J. Han, IEEE TIE 56(3), 2009; Z. Gao, ACC 2003.
.. [4] G. Stein, "Respect the unstable", IEEE Control Systems Magazine 23(4), 12-25, 2003;
   K. J. Astrom, R. M. Murray, "Feedback Systems", Princeton University Press, 2008
   (fundamental limitations: right-half-plane poles need a crossover above about 2p).

"""
from __future__ import annotations

import math
from typing import Any, Dict, Optional, Tuple

from auv_msgs_py.loops import LOOPS as LOOP_ORDER

from .adrc import Adrc, DEBUG_LABELS
from .eso import ESO_KINDS, LinearESO, NonlinearESO, RateAidedESO
from .jit import kernel
from .laws import LinearLaw, Nlsef
from .pid import DepthCascadePid, heading_pid_gains, Pid, speed_pi_gains, ssa_kernel
from .td import FhanTD, ImprovedTD, LinearTD

__all__ = ['SpeedLoop', 'DepthLoop', 'HeadingLoop', 'make_loop', 'default_design',
           'compare_depth_structures']

#: Default ``surface_depth`` [m]: a depth setpoint shallower than this is the surface, and a
#: vehicle shallower than this is there; then the cascades hold level pitch (module docstring).
#: About 2.5 hull diameters: the hull is awash at 0 m and dry at -0.19 m.
SURFACE_DEPTH = 0.5
#: :attr:`DepthLoop.mode` while the surface rule holds the pitch level.
SURFACE_MODE = 'at the surface: level pitch, the buoyancy holds the depth'
TD_KINDS = ('linear', 'fhan', 'improved')
LAW_KINDS = ('linear', 'nlsef')


def _decouple(params, u0):
    from auv_model.params import Remus100Params
    from auv_model.subsystems import decouple
    p = Remus100Params() if params is None else params
    return p, decouple(p, u0)


def _unstable_rate(A, names, states) -> float:
    """Largest positive real part of the eigenvalues of ``A`` on the states ``names`` (or 0)."""
    import numpy as np
    idx = [states.index(s) for s in names]
    lam = np.linalg.eigvals(np.asarray(A)[np.ix_(idx, idx)])
    return max(0.0, float(np.max(lam.real)))


def _nomoto_t(steering) -> float:
    """
    Nomoto's first-order time constant ``T = T1 + T2 - T3`` of the sway-yaw model [s].

    ``r / delta_r = K (1 + T3 s) / ((1 + T1 s)(1 + T2 s))`` from the two-state (v, r) steering
    model; ``T < 0`` when one pole is unstable (a course-unstable vehicle; Fossen 2021, Ch. 7).
    """
    import numpy as np
    iv, ir = steering.states.index('v'), steering.states.index('r')
    A = np.asarray(steering.A)[np.ix_([iv, ir], [iv, ir])]
    bv, br = float(steering.B[iv, 0]), float(steering.B[ir, 0])
    lam = np.linalg.eigvals(A).real
    # numerator of r/delta: br s + (a_rv bv - a_vv br) -> zero at -1/T3
    t3 = br / (A[1, 0] * bv - A[0, 0] * br)
    return float(np.sum(-1.0 / lam) - t3)


def default_design(kind: str, u0: float = 1.5, params=None) -> Dict[str, Any]:
    """
    Default design numbers of one loop, derived from the decoupled model at ``u0``.

    Returns a flat dict (the keys accepted as ``**overrides`` by :func:`make_loop`).
    """
    p, d = _decouple(params, u0)
    if kind == 'speed':
        a = float(d.speed.A[0, 0])              # surge pole [1/s], < 0
        wc = max(2.0 * abs(a), 0.2)             # closed loop ~2x faster than the open-loop pole
        return {'b0': d.b0_speed_shaft, 'omega_c': wc, 'omega_o': 5.0 * wc, 'td_r': 0.05,
                'td_omega': wc, 'td_h0': 1.0 / wc, 'u_min': 0.0, 'u_max': p.shaft_speed_max,
                'rate_limit': None, 'pid_omega': wc, 'a': a, 'u_trim': d.shaft_speed0}
    if kind == 'depth':
        A = d.diving.A
        i_q, i_th = d.diving.states.index('q'), d.diving.states.index('theta')
        w_pitch = math.sqrt(max(-A[i_q, i_th], 1e-6))   # pitch restoring frequency (w = 0)
        sigma_u = _unstable_rate(A, ('w', 'q', 'theta'), d.diving.states)
        wc_in = max(1.5 * max(w_pitch, 0.5), 2.0 * sigma_u)   # inner pitch loop
        wc_out = wc_in / 5.0                             # outer 5x slower (Prestero's rule)
        return {'structure': 'cascade', 'b0_pitch': d.b0_pitch, 'b0_depth': -u0,
                'b0_depth3': d.b0_depth3, 'omega_c': wc_out, 'omega_o': 5.0 * wc_out,
                'omega_c_pitch': wc_in, 'omega_o_pitch': 5.0 * wc_in, 'td_r': 0.04,
                'td_omega': wc_out, 'td_h0': 1.0 / wc_out, 'theta_max': math.radians(10.0),
                'surface_depth': SURFACE_DEPTH, 'u_max': p.fin_max, 'rate_limit': p.fin_rate_max,
                'pid': {'kpz': 0.1 * 1.5 / u0 * 4.0, 'tz': 50.0, 'kp_theta': 5.0, 'kd_theta': 2.0,
                        'ki_theta': 0.3, 'w_dz': wc_out}}
    if kind == 'heading':
        m = 1.0 / abs(d.b0_yaw)
        dmp = m / _nomoto_t(d.steering)      # < 0: the vehicle is course-unstable
        wc = 1.0
        return {'b0': d.b0_yaw, 'omega_c': wc, 'omega_o': 5.0 * wc, 'td_r': 0.1, 'td_omega': wc,
                'td_h0': 1.0 / wc, 'u_max': p.fin_max, 'rate_limit': p.fin_rate_max, 'pid_m': m,
                'pid_d': dmp, 'pid_omega': wc}
    raise ValueError(f"kind must be 'speed', 'depth' or 'heading', got {kind!r}")


def _td(kind: Optional[str], r: float, omega: float, h0: float):
    if kind is None:
        return None
    if kind == 'linear':
        return LinearTD(omega)
    if kind == 'fhan':
        return FhanTD(r, h0)
    if kind == 'improved':
        return ImprovedTD(r, omega)
    raise ValueError(f'td must be one of {TD_KINDS}, got {kind!r}')


def _adrc(order, b0, wc, wo, td, eso, law, u_min, u_max, rate_limit, td_r, td_omega, td_h0,
          eso_delta=0.01, law_delta=0.1):
    if eso == 'linear' or (eso == 'rate_aided' and order != 2):
        e = LinearESO(order, wo, b0)     # first-order loops have no measured rate to use
    elif eso == 'rate_aided':
        e = RateAidedESO(order, wo, b0)
    elif eso == 'nonlinear':
        e = NonlinearESO(order, wo, b0, delta=eso_delta)
    else:
        raise ValueError(f'eso must be one of {ESO_KINDS}, got {eso!r}')
    if law == 'linear':
        lw = LinearLaw(wc, order)
    elif law == 'nlsef':
        lw = Nlsef.from_bandwidth(wc, order, delta=law_delta)
    else:
        raise ValueError(f'law must be one of {LAW_KINDS}, got {law!r}')
    if not wo > wc:
        raise ValueError(f'omega_o ({wo}) must exceed omega_c ({wc})')
    return Adrc(e, lw, _td(td, td_r, td_omega, td_h0), u_min, u_max, rate_limit)


# ---- loop-level step functions (numba; shared with the compiled loop of :mod:`.fast`) --------
@kernel
def depth_rate(u, w, theta):
    """
    Depth rate from the body velocities at zero roll: ``z' = -u sin(theta) + w cos(theta)``
    (Fossen 2021, Eq. 2.40).
    """
    return -u * math.sin(theta) + w * math.cos(theta)


@kernel
def unwrap_step(psi_c, psi):
    """Continuous yaw: the previous continuous value plus the wrapped change to ``psi``."""
    return psi_c + ssa_kernel(psi - psi_c)


@kernel
def nearest_angle(base, target):
    """The angle equivalent to ``target`` nearest ``base``: ``base + ssa(target - base)``."""
    return base + ssa_kernel(target - base)


class _Loop:
    controller: str
    #: What the last update did when it is not plain tracking (``/diagnostics`` text), or None.
    mode: Optional[str] = None

    @property
    def debug(self) -> Tuple[Tuple[str, ...], Tuple[float, ...]]:
        return self.core.debug

    def warm(self) -> None:
        """
        Run the blocks' compiled step functions once on a copy (compiles them, or loads them
        from numba's cache), so a node's first state is not delayed by it.
        """
        import copy

        from auv_model.state import VehicleState
        state = VehicleState.from_euler([0.0, 0.0, 1.0], [0.0, 0.0, 0.0], [1.0, 0, 0, 0, 0, 0])
        twin = copy.deepcopy(self)
        twin.reset(state)
        twin.update(1.0, state, 0.01)
        twin.update(1.0, state, 0.02)


class SpeedLoop(_Loop):
    """
    Surge speed ``u`` [m/s] -> propeller shaft speed [rad/s]; first-order ADRC or PI.

    ADRC: ``u' = f + b0_speed_shaft n`` (linearised at the trim shaft speed); PI by pole
    placement on ``u' = a u + b n`` (:func:`~auv_adrc_controller.pid.speed_pi_gains`).
    """

    def __init__(self, design: Dict[str, Any], controller='adrc', td='improved', eso='linear',
                 law='linear') -> None:
        self.design, self.controller = design, controller
        g = design
        if controller == 'adrc':
            self.core = _adrc(1, g['b0'], g['omega_c'], g['omega_o'], td, eso, law,
                              g['u_min'], g['u_max'], g['rate_limit'], g['td_r'], g['td_omega'],
                              g['td_h0'])
        elif controller == 'pid':
            kp, ki = speed_pi_gains(g['a'], g['b0'], g['pid_omega'])
            self.core = Pid(kp, ki, 0.0, g['u_min'], g['u_max'], g['rate_limit'])
        else:
            raise ValueError(f"controller must be 'adrc' or 'pid', got {controller!r}")

    def reset(self, state, command: Optional[float] = None) -> None:
        """Bumpless start at the measured surge speed with the applied shaft speed."""
        u = float(state.nu[0])
        n = self.design['u_trim'] * u / 1.5 if command is None else float(command)
        n = min(max(n, self.design['u_min']), self.design['u_max'])
        self.core.reset(u, n)

    def update(self, setpoint: float, state, dt: float) -> float:
        """Return the shaft-speed command [rad/s] for the surge setpoint [m/s]."""
        return self.core.update(setpoint, float(state.nu[0]), dt)


@kernel
def at_surface(setpoint, z, surface_depth):
    """The surface rule of the depth cascades (:meth:`DepthLoop.at_surface`)."""
    return surface_depth > 0.0 and setpoint < surface_depth and z < surface_depth


class DepthLoop(_Loop):
    """
    Depth [m, positive down] -> stern plane [rad]; cascade or single third-order ADRC, or PID.

    See the module docstring for the structure choice and its evidence.
    """

    def __init__(self, design: Dict[str, Any], controller='adrc', td='improved', eso='linear',
                 law='linear') -> None:
        self.design, self.controller = design, controller
        g = design
        self.structure = g['structure']
        if controller == 'pid':
            self.core = DepthCascadePid(theta_max=g['theta_max'], delta_max=g['u_max'],
                                        pitch_sign=-1 if g['b0_pitch'] < 0 else 1,
                                        rate_limit=g['rate_limit'], **g['pid'])
        elif controller != 'adrc':
            raise ValueError(f"controller must be 'adrc' or 'pid', got {controller!r}")
        elif self.structure == 'cascade':
            self.outer = _adrc(1, g['b0_depth'], g['omega_c'], g['omega_o'], td, eso, law,
                               -g['theta_max'], g['theta_max'], None, g['td_r'], g['td_omega'],
                               g['td_h0'], eso_delta=0.01, law_delta=0.2)
            self.inner = _adrc(2, g['b0_pitch'], g['omega_c_pitch'], g['omega_o_pitch'], None,
                               eso, law, -g['u_max'], g['u_max'], g['rate_limit'], 1.0, 1.0, 1.0,
                               eso_delta=0.005, law_delta=0.05)
        elif self.structure == 'single':
            if eso != 'linear' or law != 'linear':
                raise ValueError("the single third-order depth loop supports eso='linear', "
                                 "law='linear' only")
            self.core = _adrc(3, g['b0_depth3'], g['omega_c'], g['omega_o'], td, eso, law,
                              -g['u_max'], g['u_max'], g['rate_limit'], g['td_r'],
                              g['td_omega'], g['td_h0'])
        else:
            raise ValueError(f"structure must be 'cascade' or 'single', got {self.structure!r}")

    def reset(self, state, command: float = 0.0) -> None:
        """Bumpless start at the measured depth, pitch and rates, with the applied fin."""
        z, th, q, w = (float(state.position[2]), float(state.euler[1]), float(state.nu[4]),
                       float(state.nu[2]))
        zdot = depth_rate(float(state.nu[0]), w, th)
        if self.controller == 'pid':
            self.core.reset(z, th, command)
        elif self.structure == 'cascade':
            self.outer.reset(z, th, zdot)
            # outer ESO input is the measured pitch: f = zdot - b0 theta
            self.outer.eso.reset(z, 0.0, f=zdot - self.outer.b0 * th)
            self.inner.reset(th, command, q)
        else:
            self.core.reset(z, command, zdot)

    def at_surface(self, setpoint: float, z: float) -> bool:
        """
        Whether the cascade holds level pitch: the setpoint and the measured depth ``z`` both
        shallower than ``surface_depth`` (0: never; module docstring).
        """
        return at_surface(setpoint, z, self.design['surface_depth'])

    def update(self, setpoint: float, state, dt: float) -> float:
        """Return the stern-plane command [rad] for the depth setpoint [m]."""
        z, th, q = float(state.position[2]), float(state.euler[1]), float(state.nu[4])
        if self.structure == 'single' and self.controller != 'pid':
            return self.core.update(setpoint, z, dt)
        surface = self.at_surface(setpoint, z)
        self.mode = SURFACE_MODE if surface else None
        if self.controller == 'pid':
            return self.core.update(setpoint, z, th, q, dt, level=surface)
        outer = self.outer
        outer.u = th                     # the virtual input actually applied is the pitch
        theta_d = outer.update(setpoint, z, dt)   # runs at the surface too (module docstring)
        if surface:
            theta_d = 0.0
        self.theta_d = theta_d
        return self.inner.update(theta_d, th, dt, y_rate=q)

    @property
    def debug(self) -> Tuple[Tuple[str, ...], Tuple[float, ...]]:
        """Depth-reference TD, pitch-ESO states, u0, fin; plus theta_d and the depth ESO."""
        if self.controller == 'pid' or self.structure == 'single':
            return self.core.debug
        _, ov = self.outer.debug
        _, iv = self.inner.debug
        labels = DEBUG_LABELS + ('theta_d', 'depth_eso_z1', 'depth_eso_z2')
        values = (ov[0], ov[1], iv[2], iv[3], iv[4], iv[5], iv[6], self.outer.u, ov[2], ov[4])
        return labels, values


class HeadingLoop(_Loop):
    """
    Heading (yaw) [rad] -> rudder [rad]; second-order ADRC or pole-placement PID, wrapped.

    The controller works on a continuous (unwrapped) yaw: the measured yaw is unwrapped step by
    step, and the setpoint is moved to the equivalent angle nearest the TD's current output
    (``ref = v1 + ssa(psi_ref - v1)``), so 350 deg -> 10 deg turns +20 deg, never -340 deg.
    """

    def __init__(self, design: Dict[str, Any], controller='adrc', td='improved', eso='linear',
                 law='linear') -> None:
        self.design, self.controller = design, controller
        g = design
        if controller == 'adrc':
            self.core = _adrc(2, g['b0'], g['omega_c'], g['omega_o'], td, eso, law,
                              -g['u_max'], g['u_max'], g['rate_limit'], g['td_r'], g['td_omega'],
                              g['td_h0'], eso_delta=0.005, law_delta=0.05)
        elif controller == 'pid':
            kp, ki, kd = heading_pid_gains(g['pid_m'], g['pid_d'], g['pid_omega'])
            self.core = Pid(kp, ki, kd, -g['u_max'], g['u_max'], g['rate_limit'],
                            sign=-1 if g['b0'] < 0 else 1)
        else:
            raise ValueError(f"controller must be 'adrc' or 'pid', got {controller!r}")
        self._psi = 0.0

    def reset(self, state, command: float = 0.0) -> None:
        """Bumpless start at the measured yaw and yaw rate, with the applied rudder."""
        psi, r = float(state.euler[2]), float(state.nu[5])
        self._psi = psi
        if self.controller == 'adrc':
            self.core.reset(psi, command, r)
        else:
            self.core.reset(psi, command)

    def update(self, setpoint: float, state, dt: float) -> float:
        """Return the rudder command [rad] for the heading setpoint [rad, any winding]."""
        psi_meas, r = float(state.euler[2]), float(state.nu[5])
        self._psi = unwrap_step(self._psi, psi_meas)          # continuous yaw
        if self.controller == 'adrc':
            return self.core.update(nearest_angle(self.core.v1, float(setpoint)), self._psi, dt,
                                    y_rate=r)
        return self.core.update(nearest_angle(self._psi, float(setpoint)), self._psi, dt,
                                y_rate=r)


_LOOPS = {'speed': SpeedLoop, 'depth': DepthLoop, 'heading': HeadingLoop}


def make_loop(kind: str, controller: str = 'adrc', td: str = 'improved', eso: str = 'linear',
              law: str = 'linear', u0: float = 1.5, params=None, **overrides):
    """
    Build a loop design.

    Parameters
    ----------
    kind : {'speed', 'depth', 'heading'}
        The loop.
    controller : {'adrc', 'pid'}
        ADRC or the PID baseline.
    td : {'linear', 'fhan', 'improved'}
        Reference TD (ADRC only).
    eso : {'linear', 'nonlinear', 'rate_aided'}
        ``'rate_aided'`` (:class:`~auv_adrc_controller.eso.RateAidedESO`) uses the gyro rate
        beside the angle in the second-order loops (pitch q in the depth cascade's inner loop,
        yaw r in heading); the first-order loops (speed, the depth cascade's outer loop) have no
        measured rate of their output's derivative and run the linear ESO.
    law : {'linear', 'nlsef'}
        ADRC control law: :class:`~auv_adrc_controller.laws.LinearLaw` or
        :class:`~auv_adrc_controller.laws.Nlsef` (ADRC only).
    u0 : float
        Operating surge speed [m/s] at which b0 and the bandwidths are derived.
    params : auv_model.params.Remus100Params, optional
        Vehicle parameters (published defaults if None).
    **overrides
        Any key of :func:`default_design` for that loop (unknown keys are refused).

    """
    if kind not in _LOOPS:
        raise ValueError(f"kind must be 'speed', 'depth' or 'heading', got {kind!r}")
    if td not in TD_KINDS:
        raise ValueError(f'td must be one of {TD_KINDS}, got {td!r}')
    design = default_design(kind, u0, params)
    unknown = sorted(set(overrides) - set(design))
    if unknown:
        raise ValueError(f'unknown override(s) {unknown} for {kind} loop; '
                         f'allowed: {sorted(design)}')
    for k, v in overrides.items():
        if isinstance(v, (int, float)) and not isinstance(v, bool) and not math.isfinite(v):
            raise ValueError(f'override {k} must be finite, got {v!r}')
    design.update(overrides)
    return _LOOPS[kind](design, controller, td, eso, law)


def _simulate(loop_depth, t_end=100.0, z_ref=10.0, dt=0.01, plant_dt=0.005, u0=1.5, params=None):
    """
    Depth step on the full plant through the closed-loop engine
    (:func:`auv_adrc_controller.engine.run_loops`): the depth loop under study and the speed loop
    at ``u0``, rudder at 0; returns rows (t, z, theta, fin command), t = 0 included.
    """
    import numpy as np
    from auv_model.state import VehicleState

    from .engine import run_loops
    init = VehicleState.from_euler([0.0, 0.0, 0.0], [0.0, 0.0, 0.0], [u0, 0, 0, 0, 0, 0])
    speed = make_loop('speed', u0=u0, params=params)
    tr = run_loops({'speed': speed, 'depth': loop_depth}, init, t_end,
                   {'speed': u0, 'depth': z_ref}, dt, plant_dt, params)
    j = LOOP_ORDER.index('depth')
    return np.column_stack([tr.t, tr.position[:, 2], tr.euler[:, 1], tr.command[:, j]])


def step_metrics(rows, z_ref=10.0, band=0.1) -> Dict[str, float]:
    """
    Metrics of a depth step (rows of :func:`_simulate`) with
    :func:`auv_adrc_controller.metrics.step_metrics` (overshoot [% of the step], settling time
    into +/- ``band`` [s], nan if never; IAE; ``final_error = z_ref - z``), plus the fin travel
    [rad] and the lowest pitch [rad].
    """
    import numpy as np

    from . import metrics as M
    t, z, th, fin = rows.T
    m = M.step_metrics(t, z, np.full_like(z, z_ref), band_pct=0.0, band_abs=band)
    return {'overshoot_pct': m['overshoot_pct'], 'settling_s': m['settling_s'], 'iae': m['iae'],
            'fin_tv_rad': M.total_variation(fin), 'final_error': m['final_error'],
            'theta_min': float(th.min())}


def compare_depth_structures(t_end: float = 100.0, params=None) -> Dict[str, Dict[str, float]]:
    """10 m depth step for the ADRC cascade, the single third-order ADRC and the PID cascade."""
    res = {}
    for name, kw in (('cascade', {}), ('single', {'structure': 'single', 'omega_c': 0.2,
                                                  'omega_o': 1.0}), ('pid', {})):
        ctrl = 'pid' if name == 'pid' else 'adrc'
        loop = make_loop('depth', controller=ctrl, params=params, **kw)
        res[name] = step_metrics(_simulate(loop, t_end, params=params))
    return res


if __name__ == '__main__':   # pragma: no cover
    import dataclasses

    from auv_model.params import Remus100Params
    for B in (None, 299.0, 302.0):
        P = Remus100Params() if B is None else dataclasses.replace(Remus100Params(), buoyancy=B)
        for k, v in compare_depth_structures(params=P).items():
            print(f'B={P.buoyancy:g} N', k, {kk: round(vv, 3) for kk, vv in v.items()})
