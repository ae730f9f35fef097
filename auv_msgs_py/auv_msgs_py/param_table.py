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
Checking a value against a row of a node's parameter table, without rclpy.

The nodes' tables (:data:`auv_model.parameters.PLANT_PARAMETERS`,
:data:`auv_adrc_controller.runtime.COMMON_PARAMETERS`, ...) hold rows ``(name, default,
description, low, high, read_only)``; :func:`check_value` holds a value to what
:func:`auv_msgs_py.nodes.shell.declare` and rclpy enforce (the default's type, an integer accepted
for a float, the inclusive range) and to what the nodes refuse beyond that (a non-finite number).
One check for the command line's ``--set`` (:mod:`auv_bringup_scripts.param_check`), the plant's
run-time disturbance changes and missions' ``plant:`` steps
(:func:`auv_model.parameters.disturbance_change`). :func:`flatten` turns the nested groups of
a ROS parameter file or a loop design into the dotted names the tables use.
"""
import math
import re

__all__ = ['check_value', 'flatten']


def _unit(description):
    m = re.search(r'\[([^\]]+)\]', description)
    return f' {m.group(1)}' if m else ''


def check_value(row, value):
    """
    ``(value as the node will hold it, problem or None)`` of ``value`` for declaration
    ``row``.
    """
    name, default, description, low, high = row[:5]
    if isinstance(default, bool):
        if not isinstance(value, bool):
            return value, f'must be true or false, got {value!r}'
        return value, None
    if isinstance(default, (int, float)):
        if isinstance(value, str) and isinstance(default, float):
            try:  # rcl reads -p x:=nan / inf / 1e9 as a double
                value = float(value)
            except ValueError:
                pass
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            unit = _unit(description)
            return value, f'expected a number{f" [{unit.strip()}]" if unit else ""}, got {value!r}'
        if isinstance(default, int) and not isinstance(value, int):
            return value, f'expected an integer, got {value!r}'
        x = float(value) if isinstance(default, float) else value
        if isinstance(x, float) and not math.isfinite(x):
            return x, f'{x} is not finite'
        lo = -math.inf if low is None else low
        hi = math.inf if high is None else high
        if not lo <= x <= hi:
            fmt = (lambda v: f'{v:g}') if isinstance(x, float) else str
            return x, (f'{fmt(x)} is outside the allowed range [{fmt(lo)}, {fmt(hi)}]'
                       f'{_unit(description)}')
        return x, None
    if isinstance(default, str):
        if not isinstance(value, str):
            return value, f'expected a string, got {value!r}'
        return value, None
    if isinstance(default, list):
        if not isinstance(value, list) or not all(isinstance(v, str) for v in value):
            return value, f'expected a list of names, got {value!r}'
    return value, None


def flatten(tree, prefix=''):
    """
    Flatten a nested mapping to dotted names: ``{'pid': {'kpz': 1}}`` -> ``{'pid.kpz': 1}``.

    The names a ROS parameter file's nested groups (``ros__parameters``) and a loop design
    (:func:`auv_adrc_controller.loops.default_design`) have as declared parameters.
    """
    out = {}
    for k, v in tree.items():
        if isinstance(v, dict):
            out.update(flatten(v, f'{prefix}{k}.'))
        else:
            out[f'{prefix}{k}'] = v
    return out
