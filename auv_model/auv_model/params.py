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
REMUS 100 parameter set (Prestero 2001, adjusted coefficients of Appendix B/C).

Every field carries its unit and its source. Defaults are the published values of the
*adjusted* set that Prestero's simulator ran (App. B, after the Ch. 8 tuning to sea data), with
these documented choices (see also ``config/remus100.yaml``):

* **Origin at the centre of buoyancy, x_b = y_b = z_b = 0** (reference trap 3). The thesis code's
  x_b = -0.611 m is the CB position measured from the nose and would add a spurious ≈ -188 N·m
  pitch moment.
* **W = 299 N, B = W + 0.75 lbf = 302.34 N** and **Z_ww = -1310 kg/m**, as in the DSTO REMUS 100
  parameter file (Hall & Anstee / Sgarioto 2006, DSTO-TR-2576; reference §1.6), not Prestero's
  B = 308 N (Table A.1; Table 2.3: 306 N) with Z_ww = -131 (App. B, although Table 8.2 says Z_ww
  was scaled ×10 like Y_vv). Why: with 9 N of buoyancy carried by the hull's lift, the Munk moment
  M_uw·u·w of the required heave velocity needs δs ≈ -11.4° at 1.5 m/s and -21° at 1.0 m/s to fly
  level (``subsystems.trim_level``), i.e. no stern-plane authority is left within ±13.6° and no
  depth controller can hold depth -- while the real vehicle trimmed with ≈ 4° of fin (Prestero Ch.
  7). The DSTO pair gives a level trim of δs = -3.5° at 1.5 m/s and -5.6° at 1.0 m/s, in line with
  that sea-trial figure, and makes the heave/sway crossflow drag symmetric. The vehicle stays
  positively buoyant (3.3 N) and surfaces when the propeller stops. Override both keys in YAML to
  run Prestero's original set.
* **X_uu = -1.62 kg/m** as in App. B (it corresponds to c_d ≈ 0.11, not the tow-tank 0.267;
  reference trap 6); it gives the published steady speed 1.54 m/s with 3.86 N thrust.
* **Added-mass Coriolis terms are computed from the added-mass matrix** (Fossen 2021, Ch. 6,
  added-mass Coriolis theorem), not typed in. This reproduces App. B's X_wq, X_qq, X_vr, X_rr,
  Y_ura, Y_wp, Y_pq, Z_uqa, Z_vp, Z_rp, M_uwa, M_vp, M_uqa, N_uva, N_wp, N_ura; M_rp and N_pq come
  out 1.1 % smaller than App. B's ±4.86 because App. B computed them with the raw K_ṗ (-0.0141)
  although it lists the ×5 adjusted K_ṗ = -0.0704. Keeping them consistent with M_A makes the
  Coriolis matrix exactly skew-symmetric (kinetic energy conserved).
* **Lift terms** are stored as the non-added-mass parts: body lift (App. C.4) plus fin lift from
  body motion (C.10). App. B's Y_uv = Z_uw = -28.6 omit the fin part (-9.64, reference 1.11-d), so
  ``Y_uvf = Z_uwf = 0`` by default to reproduce App. B; set them to -9.64 to include it.
* **Propulsion** X_prop = k_T n|n|, K_prop = k_Q n|n| (n shaft speed in rad/s), k_T and k_Q matched
  exactly to Prestero's 3.86 N and -0.543 N·m at 1500 rpm (reference §1.7; the ArizaWilmer
  coefficients 1.5698e-4 / -2.242e-5 give 3.87 N / -0.553 N·m instead).
* **Actuators**: fins ±13.6° mechanical (Prestero Table 2.2); servo time constant 0.1 s and rate
  0.5 rad/s (HoloOcean's Fossen port, reference §1.8); shaft speed ≤ 1525 rpm (Fossen MSS
  ``remus100.m``), first-order with 1 s time constant (PythonVehicleSimulator ``remus100.py``).

References
----------
.. [1] T. Prestero, "Verification of a six-degree of freedom simulation model for the REMUS
   autonomous underwater vehicle", MS thesis, MIT/WHOI, 2001 (Tables 2.1-2.3, A.1, A.5, B.1, B.2,
   C.4-C.10, Ch. 4, App. E).
.. [2] T. I. Fossen, *Handbook of Marine Craft Hydrodynamics and Motion Control*, 2nd ed., Wiley,
   2021.
.. [3] ``shared/reference/auv_adrc_reference.md`` §0, §1.2-1.8.

"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass, fields
import math
import numbers

from auv_msgs_py import frames

import numpy as np

__all__ = ['Remus100Params', 'HYDRODYNAMIC_FIELDS', 'rpm_to_rad_s']

_RPM = 2.0 * math.pi / 60.0


rpm_to_rad_s = frames.rpm_to_rad_s   # the contract's one conversion (re-exported)


#: Reference shaft speed of Prestero's constant propeller model: 1500 rpm [rad/s].
_N_REF = 1500.0 * _RPM


@dataclass(frozen=True)
class Remus100Params:
    """
    All physical quantities of the REMUS 100 model (SI units, radians).

    Naming follows SNAME/Prestero: ``X_uu`` is ∂²X/∂u|u| etc.; ``*dot`` fields are added masses.
    Construct with keywords, :meth:`from_dict` or :meth:`from_yaml`; all paths call
    :meth:`validate`.
    """

    # --- environment -----------------------------------------------------------------------
    g: float = 9.81                 # gravity [m/s^2]; Prestero App. E code
    rho: float = 1030.0             # seawater density [kg/m^3]; Prestero Table A.1
    # --- mass and hydrostatics ------------------------------------------------------------
    weight: float = 299.0           # W [N]; Prestero Table 2.3 / A.1
    buoyancy: float = 302.34        # B [N] = W + 0.75 lbf, DSTO file (Prestero A.1: 308, 2.3: 306)
    Ixx: float = 0.177              # roll inertia about the CB [kg m^2]; Prestero Table 2.3
    Iyy: float = 3.45               # pitch inertia about the CB [kg m^2]; Prestero Table 2.3
    Izz: float = 3.45               # yaw inertia about the CB [kg m^2]; Prestero Table 2.3
    x_g: float = 0.0                # CG wrt CB, forward [m]; Prestero Table 2.3
    y_g: float = 0.0                # CG wrt CB, starboard [m]; Prestero Table 2.3
    z_g: float = 0.0196             # CG wrt CB, down [m]; Prestero Table 2.3 (1.96e-2)
    x_b: float = 0.0                # CB wrt origin [m]; 0 because origin = CB (ref. trap 3)
    y_b: float = 0.0                # CB wrt origin [m]
    z_b: float = 0.0                # CB wrt origin [m]
    # --- geometry (documentation; not used by the dynamics) -------------------------------
    length: float = 1.33            # hull length [m]; Prestero Table 2.1
    diameter: float = 0.191         # max hull diameter [m]; Prestero Table 2.1
    # --- added mass (Prestero Table B.1/B.2, C.5) -----------------------------------------
    X_udot: float = -0.930          # [kg]; ellipsoid (Blevins)
    Y_vdot: float = -35.5           # [kg]; strip theory
    Y_rdot: float = 1.93            # [kg m/rad]
    Z_wdot: float = -35.5           # [kg]
    Z_qdot: float = -1.93           # [kg m/rad]
    K_pdot: float = -7.04e-2        # [kg m^2/rad]; App. B (x5 of raw -1.41e-2, Table 8.2)
    M_wdot: float = -1.93           # [kg m]
    M_qdot: float = -4.88           # [kg m^2/rad]
    N_vdot: float = 1.93            # [kg m]
    N_rdot: float = -4.88           # [kg m^2/rad]
    # --- quadratic (axial and crossflow) drag (Prestero Table B.1/B.2) --------------------
    X_uu: float = -1.62             # [kg/m]; -0.5 rho c_d A_f with c_d ~ 0.11 (ref. trap 6)
    Y_vv: float = -1310.0           # [kg/m]; App. B (x10 of raw -131)
    Y_rr: float = 0.632             # [kg m/rad^2]
    Z_ww: float = -1310.0           # [kg/m]; DSTO file = Table 8.2's x10 (App. B prints -131)
    Z_qq: float = -0.632            # [kg m/rad^2]
    K_pp: float = -0.130            # [kg m^2/rad^2]; App. B (x100 of raw -1.30e-3)
    M_ww: float = 3.18              # [kg]
    M_qq: float = -188.0            # [kg m^2/rad^2]; App. B (x20 of raw -9.40)
    N_vv: float = -3.18             # [kg]
    N_rr: float = -94.0             # [kg m^2/rad^2]; App. B (x10 of raw -9.40)
    # --- body lift (Prestero Table C.4) ----------------------------------------------------
    Y_uvl: float = -28.6            # [kg/m]; App. B's combined Y_uv
    Z_uwl: float = -28.6            # [kg/m]; App. B's combined Z_uw
    M_uwl: float = -4.47            # [kg]
    N_uvl: float = 4.47             # [kg]
    # --- fin lift from body motion (Prestero Table C.10) ----------------------------------
    Y_uvf: float = 0.0              # [kg/m]; C.10 lists -9.64, omitted from App. B's Y_uv
    Z_uwf: float = 0.0              # [kg/m]; C.10 lists -9.64, omitted from App. B's Z_uw
    Y_urf: float = 6.15             # [kg/rad]; in App. B's Y_ur = -0.93 + 6.15
    Z_uqf: float = -6.15            # [kg/rad]; in App. B's Z_uq = 0.93 - 6.15
    M_uwf: float = -6.15            # [kg]; in App. B's M_uw = 34.6 - 4.47 - 6.15
    M_uqf: float = -3.93            # [kg m/rad]; in App. B's M_uq = 1.93 - 3.93
    N_uvf: float = 6.15             # [kg]; in App. B's N_uv = -34.6 + 4.47 + 6.15
    N_urf: float = -3.93            # [kg m/rad]; in App. B's N_ur = 1.93 - 3.93
    # --- fin control (Prestero Table B.1/B.2; + delta_s nose down, + delta_r yaw to port) --
    Y_uudr: float = 9.64            # rudder sway force [kg/(m rad)]
    Z_uuds: float = -9.64           # stern-plane heave force [kg/(m rad)]
    M_uuds: float = -6.15           # stern-plane pitch moment [kg/rad]
    N_uudr: float = -6.15           # rudder yaw moment [kg/rad]
    # --- fin data (Prestero Table 2.2/A.5; documentation) ---------------------------------
    x_fin: float = -0.638           # fin post position wrt CB [m]
    fin_area: float = 6.65e-3       # planform area of one fin [m^2]
    fin_lift_slope: float = 3.12    # C_L_alpha [1/rad] (Hoerner)
    # --- propulsion (reference §1.7: matched to Prestero at 1500 rpm) ---------------------
    k_thrust: float = 3.86 / _N_REF ** 2    # X_prop = k_T n|n| [N s^2/rad^2] (1.5644e-4)
    k_torque: float = -0.543 / _N_REF ** 2  # K_prop = k_Q n|n| [N m s^2/rad^2] (-2.2007e-5)
    # --- actuator limits and dynamics (reference §1.8) ------------------------------------
    fin_max: float = math.radians(13.6)     # mechanical fin limit [rad]; Prestero Table 2.2
    fin_rate_max: float = 0.5               # fin rate limit [rad/s]; HoloOcean Fossen port
    fin_time_constant: float = 0.1          # first-order servo T_delta [s]; HoloOcean
    shaft_speed_max: float = 1525.0 * _RPM  # |n| limit [rad/s] (1525 rpm); Fossen MSS remus100
    shaft_time_constant: float = 1.0        # first-order T_n [s]; PythonVehicleSimulator remus100

    # ------------------------------------------------------------------------------------
    def __post_init__(self):
        self.validate()

    def joint_limit(self, joint):
        """
        Symmetric limit of actuator ``joint`` (``frames.JOINT_*``): ``fin_max`` [rad] for the
        fins, ``shaft_speed_max`` [rad/s] for the propeller -- the one place that maps them.
        """
        if joint in frames.FIN_JOINTS:
            return self.fin_max
        if joint == frames.JOINT_PROPELLER:
            return self.shaft_speed_max
        raise ValueError(f'unknown joint {joint!r}; expected one of '
                         f'{", ".join(frames.ALL_JOINTS)}')

    @property
    def mass(self):
        """Mass m = W/g [kg] (30.48 kg; Prestero code 30.4791)."""
        return self.weight / self.g

    @property
    def r_g(self):
        """CG position wrt the origin [m], shape (3,)."""
        return np.array([self.x_g, self.y_g, self.z_g])

    @property
    def r_b(self):
        """CB position wrt the origin [m], shape (3,)."""
        return np.array([self.x_b, self.y_b, self.z_b])

    # ------------------------------------------------------------------------------------
    def validate(self):
        """
        Refuse non-finite or physically impossible values with a ``ValueError`` naming the key.

        Rules: every field is a finite real number; g, rho, W, B, inertias, fin data, limits and
        time constants are > 0; quadratic drag coefficients of the pure self-damping terms
        (X_uu, Y_vv, Z_ww, K_pp, M_qq, N_rr) are <= 0 (a positive one injects energy); the rigid
        body and the total mass matrices are symmetric positive definite.
        """
        for f in fields(self):
            v = getattr(self, f.name)
            if isinstance(v, bool) or not isinstance(v, numbers.Real):
                raise ValueError(f'{f.name}: must be a real number, got {type(v).__name__} {v!r}')
            if not math.isfinite(float(v)):
                raise ValueError(f'{f.name}: must be finite, got {v!r}')
        for name in _POSITIVE:
            if getattr(self, name) <= 0.0:
                raise ValueError(f'{name}: must be > 0, got {getattr(self, name)!r}')
        for name in _NON_POSITIVE:
            if getattr(self, name) > 0.0:
                raise ValueError(f'{name}: must be <= 0 (dissipative), '
                                 f'got {getattr(self, name)!r}')
        for name in _DIAG_ADDED:
            if getattr(self, name) > 0.0:
                raise ValueError(f'{name}: diagonal added mass must be <= 0 (SNAME sign), got '
                                 f'{getattr(self, name)!r}')
        if self.fin_max >= math.pi / 2:
            raise ValueError(f'fin_max: must be < pi/2 rad, got {self.fin_max!r}')
        # Rigid-body inertia about the origin must be positive definite (Fossen 2021, Ch. 3).
        from auv_model.dynamics import added_mass_matrix, rigid_body_mass_matrix  # no cycle
        if np.min(np.linalg.eigvalsh(rigid_body_mass_matrix(self))) <= 0.0:
            raise ValueError('Ixx: rigid-body mass matrix (m, Ixx, Iyy, Izz, r_g) is not '
                             'positive definite')
        m_tot = rigid_body_mass_matrix(self) + added_mass_matrix(self)
        if np.min(np.linalg.eigvalsh(0.5 * (m_tot + m_tot.T))) <= 0.0:
            raise ValueError('Y_rdot: total mass matrix M = M_RB + M_A is not positive definite '
                             '(check the off-diagonal added masses Y_rdot, Z_qdot, M_wdot, '
                             'N_vdot)')

    # ------------------------------------------------------------------------------------
    @classmethod
    def from_dict(cls, d):
        """
        Build from a mapping of field names to numbers; unknown keys are refused.

        Missing keys keep their published defaults. Integers are accepted for floats; strings,
        booleans, None, lists, NaN/inf are refused with a ``ValueError`` naming the key.
        """
        if not isinstance(d, dict):
            raise ValueError(f'parameters must be a mapping, got {type(d).__name__}')
        names = {f.name for f in fields(cls)}
        kw = {}
        for k, v in d.items():
            if k not in names:
                raise ValueError(f'{k}: unknown REMUS 100 parameter')
            if isinstance(v, bool) or not isinstance(v, numbers.Real):
                raise ValueError(f'{k}: must be a real number, got {type(v).__name__} {v!r}')
            kw[k] = float(v)
        return cls(**kw)

    @classmethod
    def from_yaml(cls, path, section='vehicle'):
        """
        Load from a ROS 2 params file (``/**: ros__parameters: vehicle: {...}``) or a flat map.

        Parameters
        ----------
        path : str or path-like
            YAML file.
        section : str
            Name of the group under ``ros__parameters`` holding the vehicle fields.

        """
        from auv_msgs_py import yaml_numbers
        doc = yaml_numbers.load_file(path)  # FileReadError, a ValueError, with the reason
        if not isinstance(doc, dict):
            raise ValueError(f'{path}: top level must be a mapping')
        nodes = [v for v in doc.values() if isinstance(v, dict) and 'ros__parameters' in v]
        if nodes:
            if len(nodes) != 1:
                raise ValueError(f'{path}: expected exactly one node section with ros__parameters')
            doc = nodes[0]['ros__parameters']
            if not isinstance(doc, dict) or section not in doc:
                raise ValueError(f'{section}: group missing under ros__parameters in {path}')
            doc = doc[section]
        return cls.from_dict(doc)

    def to_dict(self):
        """All fields as a plain dict (floats)."""
        return {f.name: float(getattr(self, f.name)) for f in fields(self)}

    def replace(self, **changes):
        """A copy with some fields changed (validated)."""
        return dataclasses.replace(self, **changes)

    # ------------------------------------------------------------------------------------
    def perturbed(self, scale_or_rng, spread=0.3):
        """
        A copy with the hydrodynamic coefficients scaled, for mismatch and Monte Carlo studies.

        Parameters
        ----------
        scale_or_rng : float, int seed or numpy.random.Generator
            A float ``s`` multiplies every coefficient in :data:`HYDRODYNAMIC_FIELDS` by ``s``
            (e.g. 1.3 or 0.7 for a ±30 % mismatch). A ``Generator`` or an integer seed draws an
            independent factor ``U(1 - spread, 1 + spread)`` per coefficient (deterministic for a
            given seed / generator state).
        spread : float
            Half-width of the uniform factor for the random form, 0 <= spread < 1.

        Returns
        -------
        Remus100Params

        """
        if isinstance(scale_or_rng, np.random.Generator):
            rng = scale_or_rng
        elif isinstance(scale_or_rng, (int, np.integer)) and not isinstance(scale_or_rng, bool):
            rng = np.random.default_rng(int(scale_or_rng))
        elif isinstance(scale_or_rng, (float, np.floating)):
            s = float(scale_or_rng)
            if not math.isfinite(s) or s <= 0.0:
                raise ValueError(f'scale_or_rng: scale must be finite and > 0, got {s!r}')
            return dataclasses.replace(self, **{n: getattr(self, n) * s
                                                for n in HYDRODYNAMIC_FIELDS})
        else:
            raise ValueError('scale_or_rng: expected a float scale, an int seed or a '
                             f'numpy.random.Generator, got {type(scale_or_rng).__name__}')
        if not (0.0 <= spread < 1.0):
            raise ValueError(f'spread: must be in [0, 1), got {spread!r}')
        factors = rng.uniform(1.0 - spread, 1.0 + spread, size=len(HYDRODYNAMIC_FIELDS))
        return dataclasses.replace(self, **{n: getattr(self, n) * float(f)
                                            for n, f in zip(HYDRODYNAMIC_FIELDS, factors)})

    # ------------------------------------------------------------------------------------
    def combined_coefficients(self):
        """
        Prestero's App. B combined coefficients rebuilt from the independent ones.

        Added-mass cross terms follow Prestero §4.3 (they equal the added-mass Coriolis terms of
        Fossen 2021, Ch. 6); lift terms add body (C.4) and fin (C.10) parts. Rigid-body terms
        (the ``± m`` in App. E) are *not* included, as in App. B.

        Returns
        -------
        dict
            Keys like ``'X_wq'``, ``'Y_ur'``, ``'M_uw'``, ``'N_pq'``.

        """
        p = self
        return {
            'X_wq': p.Z_wdot, 'X_qq': p.Z_qdot, 'X_vr': -p.Y_vdot, 'X_rr': -p.Y_rdot,
            'Y_uv': p.Y_uvl + p.Y_uvf, 'Y_ur': p.X_udot + p.Y_urf, 'Y_wp': -p.Z_wdot,
            'Y_pq': -p.Z_qdot,
            'Z_uw': p.Z_uwl + p.Z_uwf, 'Z_uq': -p.X_udot + p.Z_uqf, 'Z_vp': p.Y_vdot,
            'Z_rp': p.Y_rdot,
            'M_uw': -(p.Z_wdot - p.X_udot) + p.M_uwl + p.M_uwf, 'M_uq': -p.Z_qdot + p.M_uqf,
            'M_vp': -p.Y_rdot, 'M_rp': p.K_pdot - p.N_rdot,
            'N_uv': -(p.X_udot - p.Y_vdot) + p.N_uvl + p.N_uvf, 'N_ur': p.Y_rdot + p.N_urf,
            'N_wp': p.Z_qdot, 'N_pq': -(p.K_pdot - p.M_qdot),
        }


_DIAG_ADDED = ('X_udot', 'Y_vdot', 'Z_wdot', 'K_pdot', 'M_qdot', 'N_rdot')
_ADDED_MASS = _DIAG_ADDED + ('Y_rdot', 'Z_qdot', 'M_wdot', 'N_vdot')
_POSITIVE = ('g', 'rho', 'weight', 'buoyancy', 'Ixx', 'Iyy', 'Izz', 'length', 'diameter',
             'fin_area', 'fin_lift_slope', 'fin_max', 'fin_rate_max', 'fin_time_constant',
             'shaft_speed_max', 'shaft_time_constant', 'k_thrust')
_NON_POSITIVE = ('X_uu', 'Y_vv', 'Z_ww', 'K_pp', 'M_qq', 'N_rr')

#: Coefficients scaled by :meth:`Remus100Params.perturbed`: added mass, drag, lift, fin control.
HYDRODYNAMIC_FIELDS = _ADDED_MASS + (
    'X_uu', 'Y_vv', 'Y_rr', 'Z_ww', 'Z_qq', 'K_pp', 'M_ww', 'M_qq', 'N_vv', 'N_rr',
    'Y_uvl', 'Z_uwl', 'M_uwl', 'N_uvl', 'Y_uvf', 'Z_uwf', 'Y_urf', 'Z_uqf', 'M_uwf', 'M_uqf',
    'N_uvf', 'N_urf', 'Y_uudr', 'Z_uuds', 'M_uuds', 'N_uudr',
)
