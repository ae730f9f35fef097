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
The model's open-loop stability, its rudder and stern-plane responses, against Prestero (2001).

* :func:`trim_jacobian` -- the full 12-state (Euler-angle) Jacobian of the nonlinear reference
  model (:func:`auv_model.dynamics.derivatives`) by central differences at the straight-line
  trim of :func:`auv_model.subsystems.trim_level` (net buoyancy, trimmed roll, pitch and fins,
  the shaft speed that holds ``u0``), not at the zero-attitude point of
  :func:`auv_model.subsystems.linearize`.
* :func:`modes` -- its eigenvalues, each named after the states that dominate its eigenvector
  (surge ``u``; sway-yaw ``v, r``; heave-pitch ``w, q, theta``; roll ``p, phi``) or
  "kinematic" for the zero eigenvalues of ``x, y, z, psi``.
* :func:`turn_response` -- rudder response around the straight-line trim on the full nonlinear
  plant (:class:`auv_model.plant.Plant`): steady turn rate at ``delta_r_trim +/- d``, the
  slope ``(r(+d) - r(-d)) / (2 d)`` and the turning diameter ``2 V / |psi_dot|`` (``V`` the
  horizontal speed over ground), with the stern plane holding the trim pitch (a test-harness PD,
  ``delta_s = delta_s_trim + 3 (theta - theta_trim) + 1.5 q``; Prestero's vehicle ran its depth
  autopilot in the same manoeuvre).
* :func:`pulse_response` -- the 2 s stern-plane pulse (Prestero Ch. 7-8): fin at trim + ``d``
  for 2 s, then back at trim, rudder and shaft at trim; peak pitch change and peak depth change
  within 5 s of the start of the pulse.
* :func:`render_markdown` writes ``docs/model_stability.md``
  (``python -m auv_model.stability --write docs/model_stability.md``); a test checks that the
  committed file matches these functions.

Published figures (Prestero 2001, as collected in the project's reference note, sections
1.9-1.10): steady speed 1.51 m/s at 1500 rpm (Sec. 4.6.1) and 1.54 m/s (Table 8.1); roll
-5.3 deg at 1500 rpm; ``delta_r ~ 4 deg`` gives ``~ 10 deg/s`` yaw rate, in sea data and in his
simulation (Ch. 8), *no turning diameter is stated* (the reference derives 17.6 m from the rate
and 1.54 m/s); stern-plane pulses held 2 s: simulation -4 deg -> ~0.5 m rise, ~20 deg pitch;
+8 deg -> ~0.6 m dive, ~30 deg pitch; sea data -2 deg -> ~0.5 m, ~20 deg; +8 deg -> ~0.4 m,
~18 deg; the Ch. 9 linear pitch model ``theta/delta_s = -4.16 / (s**2 + 0.82 s + 0.69)``
(poles -0.41 +/- 0.72j), which neglects the heave velocity ``w``.

References
----------
.. [1] T. Prestero, "Verification of a six-degree of freedom simulation model for the REMUS
   autonomous underwater vehicle", MS thesis, MIT/WHOI, 2001 (Sec. 4.6.1, Ch. 7-9, Table 8.1).
.. [2] T. I. Fossen, "Handbook of Marine Craft Hydrodynamics and Motion Control", 2nd ed., Wiley,
   2021 (Ch. 7: Nomoto models, course-unstable vehicles; Ch. 16: turning circle).

"""
from __future__ import annotations

import argparse
from dataclasses import dataclass
import math
import sys

from auv_model.subsystems import _euler_model, EULER_STATES, OPERATING_DEPTH, trim_level

import numpy as np

__all__ = ['Mode', 'trim_jacobian', 'modes', 'turn_response', 'pulse_response', 'SPEEDS',
           'PUBLISHED', 'render_markdown', 'main']

#: Speeds of the stability table [m/s].
SPEEDS = (1.0, 1.5, 2.0)
_GROUPS = (('surge', ('u',)), ('sway-yaw', ('v', 'r')), ('heave-pitch', ('w', 'q', 'theta')),
           ('roll', ('p', 'phi')))

#: Published REMUS figures (Prestero 2001) this module is compared with; None = not published.
PUBLISHED = {
    'speed_1500rpm': ('steady speed at 1500 rpm', '1.51 m/s (Sec. 4.6.1); 1.54 m/s (Table 8.1)'),
    'roll_1500rpm': ('roll at 1500 rpm', '-5.3 deg (Ch. 4)'),
    'turn_rate_4deg': ('turn rate at delta_r = 4 deg',
                       '~10 deg/s, sea data and simulation (Ch. 8)'),
    'turn_diameter_4deg': ('turning diameter at 4 deg', 'not stated in the thesis (17.6 m if '
                           'derived from 10 deg/s at 1.54 m/s)'),
    'pulse_minus4': ('stern pulse -4 deg for 2 s', 'simulation: ~0.5 m rise, ~20 deg pitch '
                     '(Ch. 8); sea data at -2 deg: ~0.5 m, ~20 deg (Ch. 7)'),
    'pulse_plus8': ('stern pulse +8 deg for 2 s', 'simulation: ~0.6 m dive, ~30 deg pitch '
                    '(Ch. 8); sea data: ~0.4 m, ~18 deg (Ch. 7)'),
    'pitch_model': ('linear pitch model poles', '-0.41 +/- 0.72j from -4.16/(s^2 + 0.82 s + '
                    '0.69), heave w neglected (Ch. 9)'),
}


@dataclass(frozen=True)
class Mode:
    """One eigenvalue of the trim Jacobian and the name of the motion it belongs to."""

    eigenvalue: complex
    name: str

    @property
    def stable(self) -> bool:
        return self.eigenvalue.real < 0.0


def _check_params(params):
    from auv_model.params import Remus100Params
    return Remus100Params() if params is None else params


def trim_jacobian(params=None, u0=1.5, eps=1e-6):
    """
    (A 12x12, B 12x3, TrimPoint): central differences of the reference model at the trim.

    States :data:`auv_model.subsystems.EULER_STATES`, inputs (stern plane, rudder, shaft speed).
    """
    p = _check_params(params)
    tp = trim_level(p, u0=u0)
    xi0 = np.zeros(12)
    xi0[2] = OPERATING_DEPTH
    xi0[3], xi0[4] = tp.phi, tp.theta
    xi0[6:9] = tp.u, tp.v, tp.w
    act0 = np.array([tp.stern_plane, tp.rudder, tp.propeller])
    a = np.zeros((12, 12))
    b = np.zeros((12, 3))
    for j in range(12):
        d = np.zeros(12)
        d[j] = eps
        a[:, j] = (_euler_model(p, xi0 + d, act0) - _euler_model(p, xi0 - d, act0)) / (2 * eps)
    for j in range(3):
        d = np.zeros(3)
        d[j] = eps * (1.0 if j < 2 else 100.0)
        b[:, j] = (_euler_model(p, xi0, act0 + d) - _euler_model(p, xi0, act0 - d)) / (2 * d[j])
    return a, b, tp


def modes(params=None, u0=1.5, zero_tol=1e-6):
    """Eigenvalues of :func:`trim_jacobian` at ``u0``, named; sorted by group, then real part."""
    a, _, _ = trim_jacobian(params, u0)
    lam, vec = np.linalg.eig(a)
    idx = {s: EULER_STATES.index(s) for s in EULER_STATES}
    out = []
    for k in range(lam.size):
        if abs(lam[k]) < zero_tol:
            out.append(Mode(0j, 'kinematic'))
            continue
        v = np.abs(vec[:, k])
        share = [sum(v[idx[s]] ** 2 for s in states) for _, states in _GROUPS]
        out.append(Mode(complex(lam[k]), _GROUPS[int(np.argmax(share))][0]))
    order = [g for g, _ in _GROUPS] + ['kinematic']
    return sorted(out, key=lambda m: (order.index(m.name), m.eigenvalue.real,
                                      m.eigenvalue.imag))


def _harness_plant(params, tp, dt):
    from auv_model.plant import Plant
    from auv_model.state import VehicleState
    init = VehicleState.from_euler([0.0, 0.0, OPERATING_DEPTH], [tp.phi, tp.theta, 0.0],
                                   [tp.u, tp.v, tp.w, 0.0, 0.0, 0.0])
    return Plant(params, dt=dt, initial=init)


def _yaw_rate(s):
    phi, th, _ = s.euler
    q, r = s.nu[4], s.nu[5]
    return (q * math.sin(phi) + r * math.cos(phi)) / math.cos(th)


def _steady_turn(params, tp, rudder, t_end, dt, t_avg=10.0):
    """Mean psi_dot [rad/s] and horizontal speed [m/s] over the last ``t_avg`` s."""
    from auv_model.kinematics import quaternion_rotation
    from auv_model.state import ActuatorCommand
    pl = _harness_plant(params, tp, dt)
    n = int(round(t_end / dt))
    k0 = n - int(round(t_avg / dt))
    rates, speeds = [], []
    for k in range(n):
        s = pl.truth
        ds = tp.stern_plane + 3.0 * (s.euler[1] - tp.theta) + 1.5 * s.nu[4]
        pl.step(ActuatorCommand(ds, rudder, tp.propeller))
        if k >= k0:
            s = pl.truth
            rates.append(_yaw_rate(s))
            vel = quaternion_rotation(s.quaternion) @ s.nu[0:3]
            speeds.append(math.hypot(vel[0], vel[1]))
    return float(np.mean(rates)), float(np.mean(speeds))


def turn_response(params=None, u0=1.5, rudder_deg=4.0, t_end=40.0, dt=0.02):
    """
    Rudder response around the straight-line trim at ``u0`` (see the module docstring).

    Returns a dict: ``rate_plus_dps``, ``rate_minus_dps`` (steady psi_dot [deg/s] at
    ``delta_r_trim +/- rudder_deg``), ``slope_dps_per_deg`` = (r(+d) - r(-d)) / (2 d),
    ``diameter_plus_m``, ``diameter_minus_m``, ``rate_zero_rudder_dps`` (at 0 deg rudder),
    ``rudder_trim_deg``. Steady values: means over the last 10 s of ``t_end`` (at dt = 0.05 s
    they agree with dt = 0.02 s to 1e-4 deg/s).
    """
    p = _check_params(params)
    tp = trim_level(p, u0=u0)
    d = math.radians(rudder_deg)
    rp, vp = _steady_turn(p, tp, tp.rudder + d, t_end, dt)
    rm, vm = _steady_turn(p, tp, tp.rudder - d, t_end, dt)
    r0, _ = _steady_turn(p, tp, 0.0, t_end, dt)
    return {'u0': u0, 'rudder_deg': rudder_deg, 'rudder_trim_deg': math.degrees(tp.rudder),
            'rate_plus_dps': math.degrees(rp), 'rate_minus_dps': math.degrees(rm),
            'slope_dps_per_deg': math.degrees(rp - rm) / (2.0 * rudder_deg),
            'diameter_plus_m': 2.0 * vp / abs(rp), 'diameter_minus_m': 2.0 * vm / abs(rm),
            'rate_zero_rudder_dps': math.degrees(r0)}


def pulse_response(params=None, u0=1.5, fin_deg=-4.0, hold=2.0, window=5.0, dt=0.01):
    """
    Stern-plane pulse of ``fin_deg`` (relative to trim) for ``hold`` s from the trim at ``u0``.

    Returns ``pitch_change_deg`` (largest ``|theta - theta_trim|``) and ``depth_change_m``
    (largest ``|z - z0|``, with its sign in ``depth_signed_m``: + = deeper) within ``window`` s of
    the start of the pulse.
    """
    from auv_model.state import ActuatorCommand
    p = _check_params(params)
    tp = trim_level(p, u0=u0)
    pl = _harness_plant(p, tp, dt)
    z0 = pl.truth.position[2]
    dth, dz = [], []
    for k in range(int(round(window / dt))):
        ds = tp.stern_plane + (math.radians(fin_deg) if k * dt < hold else 0.0)
        pl.step(ActuatorCommand(ds, tp.rudder, tp.propeller))
        dth.append(pl.truth.euler[1] - tp.theta)
        dz.append(pl.truth.position[2] - z0)
    dth, dz = np.array(dth), np.array(dz)
    i = int(np.argmax(np.abs(dz)))
    return {'fin_deg': fin_deg, 'hold_s': hold, 'window_s': window,
            'pitch_change_deg': float(math.degrees(np.max(np.abs(dth)))),
            'depth_change_m': float(abs(dz[i])), 'depth_signed_m': float(dz[i])}


# ---- the document ----------------------------------------------------------------------------
def _fmt_eig(z, pm=False):
    if abs(z.imag) < 5e-4:
        return f'{z.real:+.3f}'
    sign = '+/-' if pm else ('+' if z.imag >= 0 else '-')
    return f'{z.real:+.3f} {sign} {abs(z.imag):.3f}j'


def _meaning(z):
    if z == 0:
        return 'integrators (x, y, z, psi)'
    if z.imag != 0.0 and abs(z.imag) >= 5e-4:
        zeta = -z.real / abs(z)
        osc = f'oscillation, period {2 * math.pi / abs(z.imag):.2f} s, damping ratio {zeta:+.3f}'
        if z.real > 0:
            return f'unstable {osc}, amplitude doubles in {math.log(2) / z.real:.2f} s'
        return f'stable {osc}'
    if z.real > 0:
        return f'unstable, doubles in {math.log(2) / z.real:.2f} s'
    return f'stable, time constant {-1 / z.real:.2f} s'


def stability_rows(params=None, speeds=SPEEDS):
    """
    Rows ``(u0, mode name, eigenvalue text, meaning)``: conjugate pairs once (``+/-``), the
    zero eigenvalues of the kinematics as one row ``0 (xN)``.
    """
    rows = []
    for u0 in speeds:
        ms = modes(params, u0)
        for m in ms:
            if m.name == 'kinematic' or m.eigenvalue.imag < -5e-4:
                continue
            rows.append((u0, m.name, _fmt_eig(m.eigenvalue, pm=True), _meaning(m.eigenvalue)))
        n0 = sum(m.name == 'kinematic' for m in ms)
        if n0:
            rows.append((u0, 'kinematic', f'0 (x{n0})', _meaning(0j)))
    return rows


def _pulse_text(r):
    way = 'rise' if r['depth_signed_m'] < 0 else 'dive'
    return (f'{r["depth_change_m"]:.2f} m {way}, {r["pitch_change_deg"]:.1f} deg pitch '
            f'(peak within {r["window_s"]:g} s)')


def published_rows(params=None):
    """Rows ``(quantity, published, this model)`` of every published figure compared."""
    from auv_model.subsystems import decouple, trim
    p = _check_params(params)
    n1500 = 1500.0 * 2.0 * math.pi / 60.0
    full = trim_level(p, shaft_speed=n1500)
    tr = turn_response(p, 1.5, 4.0)
    tr1 = turn_response(p, 1.5, 1.0)
    m4 = pulse_response(p, 1.5, -4.0)
    p8 = pulse_response(p, 1.5, 8.0)
    A = decouple(p, 1.5).diving.A
    pitch_only = np.roots([1.0, -A[1, 1], -A[1, 2]])
    pitch_only = pitch_only[np.argmax(pitch_only.imag)]
    hp = [m.eigenvalue for m in modes(p, 1.5)
          if m.name == 'heave-pitch' and m.eigenvalue.imag >= 0]
    ours = {
        'speed_1500rpm': f'{trim(p, n1500):.3f} m/s (drag = thrust); {full.u:.3f} m/s (full trim '
                         f'with {p.buoyancy - p.weight:.1f} N net buoyancy, delta_s '
                         f'{math.degrees(full.stern_plane):.1f} deg)',
        'roll_1500rpm': f'{math.degrees(full.phi):.1f} deg (full trim)',
        'turn_rate_4deg': (f'{tr["rate_plus_dps"]:+.1f} / {tr["rate_minus_dps"]:+.1f} deg/s at '
                           f'trim {tr["rudder_trim_deg"]:+.2f} +/- 4 deg (1.5 m/s); response '
                           f'(r(+d) - r(-d))/2d = {tr["slope_dps_per_deg"]:+.2f} deg/s per deg at '
                           f'd = 4 deg, {tr1["slope_dps_per_deg"]:+.2f} at d = 1 deg '
                           f'({tr1["rate_plus_dps"]:+.1f} / {tr1["rate_minus_dps"]:+.1f} deg/s); '
                           f'{tr["rate_zero_rudder_dps"]:+.1f} deg/s at 0 deg rudder'),
        'turn_diameter_4deg': f'{tr["diameter_plus_m"]:.1f} m (+4 deg) / '
                              f'{tr["diameter_minus_m"]:.1f} m (-4 deg); at +/-1 deg '
                              f'{tr1["diameter_plus_m"]:.1f} / {tr1["diameter_minus_m"]:.1f} m',
        'pulse_minus4': _pulse_text(m4),
        'pulse_plus8': _pulse_text(p8),
        'pitch_model': f'{_fmt_eig(pitch_only, pm=True)} (the same reduction of this model: '
                       f'q, theta with w = 0, `subsystems.decouple`); with heave (table above): '
                       + ', '.join(_fmt_eig(z, pm=True) for z in hp),
    }
    return [(PUBLISHED[k][0], PUBLISHED[k][1], ours[k]) for k in PUBLISHED]


def render_markdown(params=None):
    """The text of ``docs/model_stability.md`` (generated; do not edit the file by hand)."""
    lines = [
        '# Open-loop stability of the REMUS 100 model',
        '',
        '<!-- generated by `python -m auv_model.stability --write docs/model_stability.md`; '
        'tests/unit/auv_model/test_stability.py checks it against the code -->',
        '',
        'Eigenvalues of the full 12-state Jacobian of the nonlinear model (central differences',
        'of `auv_model.dynamics.derivatives` in Euler-angle form) at the straight, level trim of',
        '`auv_model.subsystems.trim_level` (the published coefficients with the DSTO buoyancy',
        'pair, see `params.py`). Each mode is named after the states that dominate its',
        'eigenvector. Complex pairs are listed once (+/-).',
        '',
        '| u0 [m/s] | mode | eigenvalue [1/s] | meaning |',
        '|---|---|---|---|',
    ]
    for u0, name, eig, meaning in stability_rows(params):
        lines.append(f'| {u0:.1f} | {name} | {eig} | {meaning} |')
    lines += [
        '',
        "**What it says.** With Prestero's coefficients, implemented as published, the",
        'straight-line trim is open-loop unstable in two ways at every speed: a real sway-yaw',
        'pole (the vehicle is course-unstable: without heading feedback it falls into a turn,',
        'so a rudder test from straight flight measures mostly this mode) and an unstable',
        "heave-pitch oscillation. Both come from the hull's Munk moment: in App. B",
        '`M_uw = 34.6 (Munk) - 4.47 (body lift) - 6.15 (fins) = 24.0 kg` and',
        '`N_uv = -34.6 + 4.47 + 6.15`, so body lift and fins offset less than a third of it',
        '(with the net `M_uw` and `N_uv` zeroed both modes are stable; a test checks it). Both',
        "grow with speed. Prestero's own Ch. 9 pitch model is stable because it neglects the",
        'heave velocity w; the same reduction of this model is stable too (table below). Every',
        'loop therefore closes around unstable plants; the loop design formulas',
        '(`auv_adrc_controller/loops.py`, `default_design`) take the unstable poles into',
        'account.',
        '',
        '## Published REMUS figures compared',
        '',
        "Published column: Prestero (2001), MIT/WHOI MS thesis, as collected in the project's",
        'reference note (sections 1.9-1.10). Turns and pulses here: full nonlinear plant from the',
        'straight trim at 1.5 m/s, shaft speed at its trim value; in the turns the stern plane',
        'holds the trim pitch (a test-harness PD), in the pulses it is open loop.',
        '',
        '| quantity | published (Prestero 2001) | this model |',
        '|---|---|---|',
    ]
    for q, pub, ours in published_rows(params):
        lines.append(f'| {q} | {pub} | {ours} |')
    lines.append('')
    return '\n'.join(lines)


def main(argv=None):
    ap = argparse.ArgumentParser(prog='python -m auv_model.stability',
                                 description='Print or write the model-stability document.')
    ap.add_argument('--write', metavar='PATH', help='write the document there '
                    '(docs/model_stability.md)')
    args = ap.parse_args(argv)
    text = render_markdown()
    if args.write:
        with open(args.write, 'w') as f:
            f.write(text)
        print(f'wrote {args.write}')
    else:
        print(text)
    return 0


if __name__ == '__main__':   # pragma: no cover
    sys.exit(main())
