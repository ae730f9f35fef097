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
Input validation shared by the parsers, the nodes and the CLI.

Every refusal raises :class:`ValidationError` (a ``ValueError``) whose message names the field,
the offending value and the allowed range, e.g.::

    setpoint/depth: 150.0 is outside the allowed range [0, 100] m

Limits are data, in SI units; the CLI converts degrees before calling these functions.

References
----------
Setpoint ranges: REMUS 100 is rated to 100 m depth (Hydroid/Kongsberg data sheet) and its top
speed is about 2.5 m/s at 1525 rpm (Fossen 2021, MSS ``remus100.m``; reference Section 1.7).

"""
import math

__all__ = ['ValidationError', 'check_finite', 'check_range', 'SETPOINT_LIMITS',
           'SETPOINT_UNITS', 'validate_setpoint']


class ValidationError(ValueError):
    """A value was refused. ``field``, ``value`` and ``allowed`` say which, what and why."""

    def __init__(self, field, value, allowed, unit=''):
        self.field, self.value, self.allowed, self.unit = field, value, allowed, unit
        super().__init__(f'{field}: {value!r} is {allowed}' + (f' {unit}' if unit else ''))


def check_finite(field, value):
    """Return ``float(value)``; refuse non-numbers, NaN and infinities."""
    if isinstance(value, bool):
        raise ValidationError(field, value, 'not a number (expected a finite float)')
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise ValidationError(field, value, 'not a number (expected a finite float)') from None
    if not math.isfinite(x):
        raise ValidationError(field, x, 'not finite (NaN and infinities are refused)')
    return x


def _fmt(x):
    return f'{x:g}'


def check_range(field, value, low, high, unit=''):
    """Return ``float(value)`` if it is finite and ``low <= value <= high``, else raise."""
    x = check_finite(field, value)
    if not low <= x <= high:
        raise ValidationError(field, x, f'outside the allowed range [{_fmt(low)}, {_fmt(high)}]',
                              unit)
    return x


#: Allowed setpoints on the topics (SI): depth [m, positive down], surge speed [m/s],
#: heading [rad, NED yaw; any angle within one turn either way, wrapped by the controller].
SETPOINT_LIMITS = {
    'depth': (0.0, 100.0),
    'speed': (0.0, 2.5),
    'heading': (-2.0 * math.pi, 2.0 * math.pi),
}
SETPOINT_UNITS = {'depth': 'm', 'speed': 'm/s', 'heading': 'rad'}


def validate_setpoint(kind, value, limits=None):
    """
    Validate one setpoint of ``kind`` (depth|speed|heading) in SI units and return it.

    ``limits`` overrides :data:`SETPOINT_LIMITS` for this call (for instance a vehicle whose
    ``max_depth`` parameter is smaller than the rated depth).
    """
    if kind not in SETPOINT_LIMITS:
        raise ValidationError('setpoint', kind, f'not a setpoint quantity (expected one of '
                              f'{", ".join(SETPOINT_LIMITS)})')
    low, high = (limits or {}).get(kind, SETPOINT_LIMITS[kind])
    return check_range(f'setpoint/{kind}', value, low, high, SETPOINT_UNITS[kind])
