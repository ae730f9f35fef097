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
ROS message types by name, messages to/from plain data (``auv topic echo`` / ``auv topic pub``).

``rosidl_runtime_py`` (``get_message``, ``set_message_fields``, ``message_to_yaml``) has no wheel
on the package registry, and the installed Jazzy message classes do not check what is assigned
to them (``Float64(data='x')`` is accepted), so this module does both jobs from the classes'
own type information (``get_fields_and_field_types``, ``SLOT_TYPES``: ``rosidl_parser``
definitions) and checks every value against its field type.

* :func:`message_class` -- ``pkg/msg/Type`` (or ``pkg/Type``) -> class.
* :func:`fill_message` -- a YAML mapping (``{data: 10.0}``) -> fields, with the field path in
  the error (``pose.position.x: expected a number, got 'a'``); ``now`` fills a
  ``builtin_interfaces/Time`` with the current time, ``auto`` the stamp of a ``std_msgs/Header``
  (once, when the message is filled; ros2cli stamps every message it publishes).
* :func:`message_to_plain` / :func:`message_to_yaml` -- the YAML text ``ros2 topic echo`` prints
  (field order of the definition, arrays and strings cut after ``truncate_length`` with
  ``'...'``).
* :func:`select_field` -- ``--field pose.pose.position``.
"""
import array
import importlib
import math

import yaml

__all__ = ['message_class', 'fill_message', 'message_to_plain', 'message_to_yaml',
           'select_field', 'is_message', 'value_to_plain']

_INT_RANGES = {
    'int8': (-2 ** 7, 2 ** 7 - 1), 'uint8': (0, 2 ** 8 - 1),
    'int16': (-2 ** 15, 2 ** 15 - 1), 'uint16': (0, 2 ** 16 - 1),
    'int32': (-2 ** 31, 2 ** 31 - 1), 'uint32': (0, 2 ** 32 - 1),
    'int64': (-2 ** 63, 2 ** 63 - 1), 'uint64': (0, 2 ** 64 - 1),
    'char': (0, 255), 'octet': (0, 255),
}
_FLOATS = ('float', 'double', 'long double')
_FLOAT32_MAX = 3.4028234663852886e38


def message_class(type_name):
    """The class of ``pkg/msg/Type`` (``pkg/Type`` too); ``LookupError`` with the reason."""
    parts = type_name.strip().split('/')
    if len(parts) == 2:
        parts = [parts[0], 'msg', parts[1]]
    if len(parts) != 3 or parts[1] != 'msg' or not all(parts):
        raise LookupError(f"The message type '{type_name}' is invalid (expected pkg/msg/Type, "
                          'e.g. std_msgs/msg/Float64)')
    pkg, _, name = parts
    try:
        cls = getattr(importlib.import_module(f'{pkg}.msg'), name)
    except ImportError:
        raise LookupError(f"The message type '{type_name}' is invalid: package '{pkg}' is not "
                          'installed') from None
    except AttributeError:
        raise LookupError(f"The message type '{type_name}' is invalid: '{pkg}' has no message "
                          f"'{name}'") from None
    if not is_message(cls):
        raise LookupError(f"The message type '{type_name}' is invalid")
    return cls


def is_message(obj):
    """Whether ``obj`` is a ROS message (class or instance)."""
    return hasattr(obj, 'get_fields_and_field_types') and hasattr(obj, 'SLOT_TYPES')


def _fields(msg):
    """(field name, rosidl_parser type) pairs of a message, in definition order."""
    return list(zip(msg.get_fields_and_field_types().keys(), msg.SLOT_TYPES))


def _namespaced_class(t):
    """The class of a rosidl_parser ``NamespacedType`` (``geometry_msgs/msg/Pose``)."""
    return getattr(importlib.import_module('.'.join(t.namespaces)), t.name)


# ------------------------------------------------------------------------------ filling

def _basic(value, typename, path):
    if typename == 'boolean':
        if not isinstance(value, bool):
            raise ValueError(f'{path}: expected true or false, got {value!r}')
        return value
    if typename in _FLOATS:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ValueError(f'{path}: expected a number, got {value!r}')
        x = float(value)
        if typename == 'float' and math.isfinite(x) and abs(x) > _FLOAT32_MAX:
            raise ValueError(f'{path}: {value!r} does not fit a float32')
        return x
    if typename in _INT_RANGES:
        if isinstance(value, str) and typename == 'char' and len(value) == 1:
            value = ord(value)
        if isinstance(value, bool) or not isinstance(value, int):
            raise ValueError(f'{path}: expected an integer ({typename}), got {value!r}')
        lo, hi = _INT_RANGES[typename]
        if not lo <= value <= hi:
            raise ValueError(f'{path}: {value} is outside the {typename} range [{lo}, {hi}]')
        return bytes([value]) if typename == 'octet' else value
    raise ValueError(f'{path}: fields of type {typename} are not supported')


def _string(value, t, path):
    if not isinstance(value, str):
        raise ValueError(f'{path}: expected a string, got {value!r}')
    limit = getattr(t, 'maximum_size', None)
    if isinstance(limit, int) and len(value) > limit:
        raise ValueError(f'{path}: longer than its bound of {limit} characters')
    return value


def _now_time():
    import time

    from builtin_interfaces.msg import Time
    ns = time.time_ns()
    return Time(sec=ns // 10 ** 9, nanosec=ns % 10 ** 9)


def _value(value, t, path, current=None):
    from rosidl_parser import definition as d
    if isinstance(t, d.AbstractNestedType):  # Array, BoundedSequence, UnboundedSequence
        if not isinstance(value, list):
            raise ValueError(f'{path}: expected a list, got {value!r}')
        if isinstance(t, d.Array) and len(value) != t.size:
            raise ValueError(f'{path}: expected exactly {t.size} elements, got {len(value)}')
        if isinstance(t, d.BoundedSequence) and len(value) > t.maximum_size:
            raise ValueError(f'{path}: at most {t.maximum_size} elements, got {len(value)}')
        return [_value(v, t.value_type, f'{path}[{i}]') for i, v in enumerate(value)]
    if isinstance(t, d.NamespacedType):
        cls = _namespaced_class(t)
        msg = current if current is not None else cls()
        full = '/'.join(t.namespaces + [t.name])
        if value == 'now' and full == 'builtin_interfaces/msg/Time':
            return _now_time()
        if value == 'auto' and full == 'std_msgs/msg/Header':
            msg.stamp = _now_time()
            return msg
        if not isinstance(value, dict):
            raise ValueError(f'{path}: expected a mapping of the fields of {full}, got {value!r}')
        return _fill(msg, value, path + '.')
    if isinstance(t, d.AbstractGenericString):
        return _string(value, t, path)
    if isinstance(t, d.BasicType):
        return _basic(value, t.typename, path)
    raise ValueError(f'{path}: fields of this type are not supported')


def _fill(msg, values, prefix):
    fields = dict(_fields(msg))
    for key, value in values.items():
        if key not in fields:
            raise ValueError(f"{prefix}{key}: {type(msg).__name__} has no field '{key}' "
                             f"(fields: {', '.join(fields) or 'none'})")
        current = getattr(msg, key)
        setattr(msg, key, _value(value, fields[key], prefix + str(key),
                                 current if is_message(current) else None))
    return msg


def fill_message(msg, values):
    """
    Set the fields of ``msg`` from a mapping (parsed YAML); returns ``msg``.

    Raises ``ValueError`` naming the field path for an unknown field, a value of the wrong
    type, an integer out of range or an array of the wrong length.
    """
    if values is None:
        return msg
    if not isinstance(values, dict):
        raise ValueError(f'the values must be a YAML mapping such as "{{data: 1.0}}", got '
                         f'{values!r}')
    return _fill(msg, values, '')


# ------------------------------------------------------------------------------ printing

def value_to_plain(value, truncate_length=None):
    """
    A field value (message, array, scalar) as plain Python data, arrays and strings cut
    after ``truncate_length`` with ``'...'``.
    """
    if is_message(value):
        return message_to_plain(value, truncate_length)
    if hasattr(value, 'tolist') and not isinstance(value, (bytes, str)):  # numpy
        value = value.tolist()
    elif isinstance(value, array.array):
        value = value.tolist()
    if isinstance(value, (list, tuple)):
        cut = truncate_length is not None and len(value) > truncate_length
        items = [value_to_plain(v, truncate_length)
                 for v in value[:truncate_length if cut else None]]
        return items + ['...'] if cut else items
    if isinstance(value, bytes):
        return value[0] if len(value) == 1 else list(value)
    if isinstance(value, str) and truncate_length is not None and len(value) > truncate_length:
        return value[:truncate_length] + '...'
    return value


def message_to_plain(msg, truncate_length=None):
    """``msg`` as nested dicts/lists of Python scalars, in the definition's field order."""
    return {name: value_to_plain(getattr(msg, name), truncate_length) for name, _ in _fields(msg)}


def message_to_yaml(msg, truncate_length=None):
    """``msg`` as the block-style YAML that ``ros2 topic echo`` prints."""
    return yaml.safe_dump(message_to_plain(msg, truncate_length), sort_keys=False,
                          default_flow_style=False, allow_unicode=True, width=1 << 30)


def select_field(msg, path):
    """The value at ``a.b.c`` of ``msg``; ``ValueError`` naming the first unknown part."""
    value = msg
    parts = [p for p in path.split('.') if p]
    if not parts:
        raise ValueError(f"invalid field '{path}'")
    for i, part in enumerate(parts):
        if not is_message(value) or part not in value.get_fields_and_field_types():
            where = '.'.join(parts[:i]) or type(msg).__name__
            have = ', '.join(value.get_fields_and_field_types()) if is_message(value) else 'none'
            raise ValueError(f"invalid field '{path}': {where} has no field '{part}' "
                             f'(fields: {have})')
        value = getattr(value, part)
    return value
