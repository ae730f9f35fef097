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
The ROS parameters the ``plant`` node declares, as a plain table (no rclpy), so the node
(:mod:`auv_model.nodes.plant`) and the command line's checks (``auv bringup --set``, ``--dry-run``)
read one declaration: ``(name, default, description, low, high, read_only)`` with an inclusive
``[low, high]`` range (see :func:`auv_msgs_py.nodes.shell.declare`).

The disturbance -- :data:`DISTURBANCE_PARAMETERS`, the current and the sensor noise -- can change
while the plant runs (``auv param set /plant current_east 0.3``, a mission's ``plant:`` step):
:func:`disturbance_change` validates a change against this table and builds the new models, which
the node hands to :meth:`auv_model.plant.Plant.set_disturbance`.
"""
import math

from auv_msgs_py.frames import ALL_JOINTS, FRAME_PARAMETERS
from auv_msgs_py.param_table import check_value

__all__ = ['PLANT_PARAMETERS', 'check_plant_values', 'DISTURBANCE_PARAMETERS',
           'disturbance_models', 'disturbance_change', 'describe_disturbance']

PLANT_PARAMETERS = [
    # name, default, description, low, high, read_only
    ('vehicle_params_file', '', 'YAML file of Remus100Params overrides (empty: published REMUS '
     '100 values, auv_model/config/remus100.yaml documents them)', None, None, True),
    ('dt', 0.005, 'integration step of the fixed-step RK4 [s]', 1e-4, 0.05, True),
    ('publish_rate', 100.0, 'rate of odom, odom/ground_truth and actuators/state [Hz]; the '
     'period must be a whole multiple of dt', 1.0, 1000.0, True),
    ('cmd_timeout', 0.5, 'age after which a joint command decays to neutral (fins 0 rad, shaft '
     '0 rad/s) [s]; 0 disables', 0.0, 60.0, False),
    ('lockstep', False, 'advance only when every joint in lockstep_joints answered the last state',
     None, None, True),
    ('lockstep_joints', list(ALL_JOINTS), 'joints whose commands lockstep (and max_lead) waits '
     'for', None, None, True),
    ('lockstep_timeout', 2.0, 'wall time lockstep waits for a controller before reporting it and '
     'proceeding with the held command [s]', 0.01, 600.0, False),
    ('real_time_factor', 1.0, 'simulated seconds per wall second with use_sim_time (not lockstep)',
     0.01, 1000.0, True),
    ('max_lead', 0.2, 'with use_sim_time (not lockstep): the model runs at most this far ahead of '
     'the last command of a controller that has answered before; it waits for it (simulation '
     'time pauses) up to lockstep_timeout wall seconds, then reports it and goes on [s]; '
     '0 disables', 0.0, 60.0, False),
    ('initial_north', 0.0, 'initial x in world_ned [m]', -1e6, 1e6, True),
    ('initial_east', 0.0, 'initial y in world_ned [m]', -1e6, 1e6, True),
    ('initial_depth', 0.0, 'initial depth z in world_ned [m, positive down]', 0.0, 1000.0, True),
    ('initial_heading', 0.0, 'initial yaw psi [rad, NED]', -2 * math.pi, 2 * math.pi, True),
    ('initial_speed', 0.0, 'initial surge speed u [m/s]', 0.0, 3.0, True),
    ('current_north', 0.0, 'constant ocean current, north component [m/s]', -3.0, 3.0, False),
    ('current_east', 0.0, 'constant ocean current, east component [m/s]', -3.0, 3.0, False),
    ('current_down', 0.0, 'constant ocean current, down component [m/s]', -1.0, 1.0, False),
    ('current_gm_sigma', 0.0, 'std of the first-order Gauss-Markov current part [m/s]; 0 off',
     0.0, 1.0, False),
    ('current_gm_tau', 60.0, 'time constant of the Gauss-Markov current part [s]', 0.1, 1e5,
     False),
    ('noise', False, 'add the sensor-noise model to odom (odom/ground_truth stays exact)', None,
     None, False),
    ('noise_position_std', 0.0, 'north/east position white noise std [m]', 0.0, 100.0, False),
    ('noise_depth_std', 0.02, 'depth sensor white noise std [m]', 0.0, 10.0, False),
    ('noise_attitude_std', 0.002, 'attitude white noise std [rad]', 0.0, 1.0, False),
    ('noise_rate_std', 0.002, 'angular-rate white noise std [rad/s]', 0.0, 1.0, False),
    ('noise_velocity_std', 0.01, 'body-velocity white noise std [m/s]', 0.0, 1.0, False),
    ('seed', 0, 'seed of the noise and current random generators', 0, 2**31 - 1, True),
    *FRAME_PARAMETERS,
    ('publish_tf', True, 'publish world frame -> body frame on /tf (the odom pose) when '
     'tf2_msgs is installed (make tf2); without it the plant says so once and runs on', None,
     None, True),
    ('publish_enu', False, 'also publish odom/enu: odom in REP-103 frames (world_enu, '
     '<ns>/base_link FLU) for ENU tools', None, None, True),
    ('trace_dir', '', 'existing directory to write <node name>.trace to: one line per published '
     'state and per received command, monotonic ns (benchmarks; auv_model.plant_trace); empty: '
     'off', None, None, True),
]


def check_plant_values(values):
    """
    What the plant refuses at start beyond types and ranges, as ``ValueError`` naming the
    parameter: an unknown lockstep joint, an unreadable or invalid vehicle file. Pure, so
    ``auv bringup`` checks the same before it starts anything.
    """
    unknown = set(values.get('lockstep_joints', ())) - set(ALL_JOINTS)
    if unknown:
        raise ValueError(f'lockstep_joints: unknown joints {sorted(unknown)}')
    path = values.get('vehicle_params_file', '')
    if path:
        from auv_model.params import Remus100Params
        Remus100Params.from_yaml(path)


#: The plant parameters that may change at run time: the current and the sensor-noise model.
DISTURBANCE_PARAMETERS = ('current_north', 'current_east', 'current_down', 'current_gm_sigma',
                          'current_gm_tau', 'noise', 'noise_position_std', 'noise_depth_std',
                          'noise_attitude_std', 'noise_rate_std', 'noise_velocity_std')


def disturbance_models(values):
    """
    ``(CurrentModel, SensorNoise or None)`` of the plant parameter values ``values``
    (``{name: value}`` holding every name of :data:`DISTURBANCE_PARAMETERS`).
    """
    from auv_model.environment import CurrentModel, SensorNoise
    current = CurrentModel(mean=(values['current_north'], values['current_east'],
                                 values['current_down']),
                           sigma=values['current_gm_sigma'],
                           time_constant=values['current_gm_tau'])
    noise = (SensorNoise(position_std=values['noise_position_std'],
                         depth_std=values['noise_depth_std'],
                         attitude_std=values['noise_attitude_std'],
                         rate_std=values['noise_rate_std'],
                         velocity_std=values['noise_velocity_std'])
             if values['noise'] else None)
    return current, noise


def disturbance_change(values, changes):
    """
    Validate a run-time change of the disturbance parameters.

    ``values``: the plant's current parameter values; ``changes``: ``{name: new value}``.
    Returns ``(new values, CurrentModel, SensorNoise or None)``; raises ``ValueError`` naming the
    parameter and why (not a disturbance parameter, read-only, or what
    :func:`auv_msgs_py.param_table.check_value` finds: wrong type, not finite, outside the range of
    :data:`PLANT_PARAMETERS`), in which case nothing changes.
    """
    rows = {row[0]: row for row in PLANT_PARAMETERS}
    new = dict(values)
    for name, value in changes.items():
        row = rows.get(name)
        if row is None:
            raise ValueError(f'{name}: not a plant parameter')
        if name not in DISTURBANCE_PARAMETERS:
            raise ValueError(f'{name}: read-only, cannot change while the plant runs '
                             f'(the run-time ones: {", ".join(DISTURBANCE_PARAMETERS)})')
        value, problem = check_value(row, value)
        if problem:
            raise ValueError(f'{name}: {problem}')
        new[name] = value
    current, noise = disturbance_models(new)
    return new, current, noise


def describe_disturbance(current, noise):
    """
    One line for the log and /diagnostics: the current's mean (NED), Gauss-Markov part and the
    noise model (``current`` None: still water).
    """
    n, e, d = (0.0, 0.0, 0.0) if current is None else (float(x) for x in current.mean)
    text = f'current NED ({n:g}, {e:g}, {d:g}) m/s'
    if current is not None and current.stochastic:
        text += (f' + Gauss-Markov sigma {float(current.sigma[0]):g} m/s, '
                 f'tau {current.time_constant:g} s')
    if noise is None:
        return text + ', sensor noise off'
    return (text + f', sensor noise on (position {noise.position_std:g} m, depth '
            f'{noise.depth_std:g} m, attitude {float(noise.attitude_std[0]):g} rad, rate '
            f'{float(noise.rate_std[0]):g} rad/s, velocity {float(noise.velocity_std[0]):g} m/s)')
