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
One check for the command line's ``--set`` (:mod:`auv_bringup_scripts.launch.param_check`), the
plant's run-time disturbance changes and missions' ``plant:`` steps
(:func:`auv_model.parameters.disturbance_change`). :func:`flatten` turns the nested groups of
a ROS parameter file or a loop design into the dotted names the tables use.

**Auto-or-number parameters.** A row whose default is :data:`AUTO` (the string ``auto``) takes
either ``auto`` -- the node chooses the value and reports the one in effect (the controllers'
design parameters, :func:`auv_adrc_controller.runtime.loop_parameters`) -- or a finite number,
used as given (0 included). :func:`auv_msgs_py.nodes.shell.declare_many` declares such a row with
rclpy's *dynamic typing* (``ParameterDescriptor.dynamic_typing``), so rclpy takes the string
``auto``, a double and an integer alike from ``--ros-args -p``, a parameter file or a run-time
set; :func:`auto_or_number` is the one check of the value, applied by the node, by
:func:`check_value` (the command line's ``--set``, scenario files) and so refusing the same
values: another string, a bool, NaN or infinity.
"""
import math
import re

__all__ = ['AUTO', 'is_auto_row', 'auto_or_number', 'check_value', 'range_problem', 'unit_of',
           'flatten']

#: The value of an auto-or-number parameter that lets the node choose (see the module notes).
AUTO = 'auto'


def unit_of(description):
    """`` rad/s`` of a description ``'omega_c [rad/s]: ...'`` (its first bracket), else ''."""
    m = re.search(r'\[([^\]]+)\]', description)
    return f' {m.group(1)}' if m else ''


def is_auto_row(row):
    """Whether a table row declares an auto-or-number parameter (its default is ``auto``)."""
    return isinstance(row[1], str) and row[1] == AUTO


def _text_number(value):
    """A string rcl would read as a double (``-p x:=nan``, ``inf``, ``1e9``) as the float."""
    try:
        return float(value)
    except ValueError:
        return value


def _as_double(value):
    """``float(value)``; an integer beyond the doubles (a YAML ``1000...0``) is +-infinity."""
    try:
        return float(value)
    except OverflowError:
        return math.inf if value > 0 else -math.inf


def auto_or_number(value, unit=''):
    """
    ``(value as held, problem or None)`` for an auto-or-number parameter: :data:`AUTO`, or a
    finite int or float (held as float); anything else (another string, a bool, None, NaN,
    infinity) is a problem. ``unit`` (e.g. ``'rad/s'``) is named in the problem.
    """
    if isinstance(value, str) and value == AUTO:
        return AUTO, None
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return value, (f'expected {AUTO} or a finite number{f" [{unit}]" if unit else ""}, '
                       f'got {value!r}')
    x = _as_double(value)
    if not math.isfinite(x):
        return x, f'{x} is not finite (expected {AUTO} or a finite number)'
    return x, None


def check_value(row, value):
    """
    ``(value as the node will hold it, problem or None)`` of ``value`` for declaration
    ``row``.
    """
    name, default, description, low, high = row[:5]
    if is_auto_row(row):
        if isinstance(value, str) and value != AUTO:
            value = _text_number(value)
        value, problem = auto_or_number(value, unit_of(description).strip())
        if problem or value == AUTO:
            return value, problem
        return _in_range(value, low, high, description)
    if isinstance(default, bool):
        if not isinstance(value, bool):
            return value, f'must be true or false, got {value!r}'
        return value, None
    if isinstance(default, (int, float)):
        if isinstance(value, str) and isinstance(default, float):
            value = _text_number(value)  # rcl reads -p x:=nan / inf / 1e9 as a double
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            unit = unit_of(description)
            return value, f'expected a number{f" [{unit.strip()}]" if unit else ""}, got {value!r}'
        if isinstance(default, int) and not isinstance(value, int):
            return value, f'expected an integer, got {value!r}'
        x = _as_double(value) if isinstance(default, float) else value
        if isinstance(x, float) and not math.isfinite(x):
            return x, f'{x} is not finite'
        return _in_range(x, low, high, description)
    if isinstance(default, str):
        if not isinstance(value, str):
            return value, f'expected a string, got {value!r}'
        return value, None
    if isinstance(default, list):
        if not isinstance(value, list) or not all(isinstance(v, str) for v in value):
            return value, f'expected a list of names, got {value!r}'
    return value, None


def _in_range(x, low, high, description):
    return x, range_problem(x, low, high, unit_of(description).strip())


def bound_problem(row, value):
    """
    The problem of a number ``value`` for ``row`` that concerns its bounds -- not finite, or
    outside the row's range -- in :func:`check_value`'s words; None for a number within them and
    for anything that is not a number (a wrong type is not a bound problem).

    This is the part of a start-up override (``--ros-args -p``, a parameter file) a node refuses
    with the table's message rather than rclpy's.
    """
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return None
    x = _as_double(value)
    if math.isfinite(x) and range_problem(x, row[3], row[4]) is None:
        return None
    return check_value(row, value)[1]


def range_problem(x, low, high, unit=''):
    """
    The problem of number ``x`` outside the inclusive range ``[low, high]`` (None: open side),
    e.g. ``'150 is outside the allowed range [0.001, 100] rad/s'``; None inside it.
    """
    lo = -math.inf if low is None else low
    hi = math.inf if high is None else high
    if lo <= x <= hi:
        return None
    fmt = (lambda v: f'{v:g}') if isinstance(x, float) else str
    tail = f' {unit}' if unit else ''
    return f'{fmt(x)} is outside the allowed range [{fmt(lo)}, {fmt(hi)}]{tail}'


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
