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
Exact CDR bytes of an rclpy message, as they travel on the wire.

``rclpy.serialization.serialize_message`` (rmw_fastrtps_cpp's ``rmw_serialize``) returns a
buffer whose length is Fast CDR's *estimated* size, not the serialized one: a JointState comes
out 4 to 8 bytes too long, and the alignment padding and the tail are left uninitialised
(heap contents). A subscriber on DDS never sees that (the wire carries the real length), but a
bag written from those bytes is refused by rosbags ("CDR message size mismatch") and two runs
of the same simulation give different files.

:func:`serialize_message` keeps rclpy's fast C serializer and repairs its output: it walks the
message's type description (``SLOT_TYPES``, the rosidl definitions every generated Python
message carries) with the alignment rules of plain CDR (OMG DDS-XTypes 1.3, Sec. 7.4.3.2,
XCDR version 1: a primitive of size n, n <= 8, starts at a multiple of n counted from the end of
the 4-byte encapsulation header; a sequence or string is a uint32 count followed by its
elements; an empty sequence adds no alignment), zeroes every padding byte and cuts the buffer to
the computed length. The bytes written are then the same as rosbags' or a DDS subscriber's.

The ``read_*`` functions go the other way for the few fields a report needs (odometry pose and
surge speed, joint states, setpoints, debug arrays): they read them straight from the CDR bytes
with the same alignment rules, some ten times faster than ``rclpy.serialization
.deserialize_message`` building whole message objects (covariances included). Both byte orders
of the encapsulation header (CDR_BE 0x0000, CDR_LE 0x0001) are read; anything else raises
:class:`CdrError`.
"""
import struct

import numpy as np
from rosidl_parser import definition as idl

__all__ = ['serialize_message', 'cdr_layout', 'CdrError', 'read_odometry', 'read_float64',
           'read_joint_state', 'read_float64_multi_array', 'read_odometries', 'read_float64s',
           'read_joint_states', 'read_float64_multi_arrays']

#: Encapsulation header (representation id + options) in front of every CDR payload.
HEADER_SIZE = 4

_SIZES = {
    'boolean': 1, 'octet': 1, 'char': 1, 'uint8': 1, 'int8': 1,
    'int16': 2, 'uint16': 2, 'wchar': 2,
    'int32': 4, 'uint32': 4, 'float': 4,
    'int64': 8, 'uint64': 8, 'double': 8, 'long double': 8,
}


# Field kinds of a compiled plan.
_PRIM, _STRING, _STRUCT, _PRIM_SEQ, _PRIM_ARRAY, _STRING_SEQ, _STRUCT_SEQ = range(7)
_PLANS = {}


def _plan(cls):
    """
    ``[(kind, field name, element size)]`` of a message class, from its ``SLOT_TYPES``
    (cached: the walk then costs a few attribute reads per field).
    """
    plan = _PLANS.get(cls)
    if plan is not None:
        return plan
    plan = []
    for name, typ in zip(cls.get_fields_and_field_types(), cls.SLOT_TYPES):
        nested = isinstance(typ, idl.AbstractNestedType)
        seq = isinstance(typ, idl.AbstractSequence)
        elem = typ.value_type if nested else typ
        if isinstance(elem, idl.AbstractWString):
            raise NotImplementedError(f'{cls.__name__}.{name}: wstring fields are not supported')
        if isinstance(elem, idl.BasicType):
            size = _SIZES[elem.typename]
            kind = (_PRIM_SEQ if seq else _PRIM_ARRAY) if nested else _PRIM
        elif isinstance(elem, idl.AbstractGenericString):
            size, kind = 4, _STRING_SEQ if nested else _STRING
        elif isinstance(elem, idl.NamespacedType):
            size, kind = 0, _STRUCT_SEQ if nested else _STRUCT
        else:
            raise NotImplementedError(f'{cls.__name__}.{name}: CDR layout of {elem!r} unknown')
        plan.append((kind, name, size, seq))
    _PLANS[cls] = plan
    return plan


def _c_string_size(value):
    """
    Bytes of a CDR string after its length: UTF-8 up to the first NUL (rclpy passes strings
    to C, which ends them there), plus the terminating NUL.
    """
    data = value.encode('utf-8')
    cut = data.find(0)
    return (len(data) if cut < 0 else cut) + 1


def _walk(msg, pos, pads):
    """
    End position of ``msg``'s CDR form starting at body offset ``pos``; appends the padding
    spans to ``pads``. An empty message is one uint8 (rosidl's
    ``structure_needs_at_least_one_member``).
    """
    plan = _plan(type(msg))
    if not plan:
        return pos + 1
    for kind, name, size, seq in plan:
        value = getattr(msg, name)
        if seq or kind == _STRING:  # uint32 count / length first
            end = (pos + 3) & ~3
            if end != pos:
                pads.append((pos, end))
            pos = end + 4
        if kind == _PRIM or (kind in (_PRIM_SEQ, _PRIM_ARRAY) and len(value)):
            end = -(-pos // size) * size
            if end != pos:
                pads.append((pos, end))
            pos = end + (size if kind == _PRIM else size * len(value))
        elif kind == _STRING:
            pos += _c_string_size(value)
        elif kind == _STRUCT:
            pos = _walk(value, pos, pads)
        elif kind == _STRING_SEQ:
            for v in value:
                end = (pos + 3) & ~3
                if end != pos:
                    pads.append((pos, end))
                pos = end + 4 + _c_string_size(v)
        elif kind == _STRUCT_SEQ:
            for v in value:
                pos = _walk(v, pos, pads)
    return pos


def cdr_layout(msg):
    """
    ``(length, padding spans)`` of the CDR form of ``msg``, both counted in bytes from the
    start of the serialized buffer (encapsulation header included).
    """
    pads = []
    length = _walk(msg, 0, pads)
    return HEADER_SIZE + length, [(a + HEADER_SIZE, b + HEADER_SIZE) for a, b in pads]


def serialize_message(msg):
    """The exact, deterministic CDR bytes of an rclpy message (see the module docstring)."""
    from rclpy.serialization import serialize_message as rclpy_serialize
    raw = bytearray(rclpy_serialize(msg))
    length, pads = cdr_layout(msg)
    if length > len(raw):  # would mean the layout rules above are wrong: never write garbage
        raise RuntimeError(f'CDR layout of {type(msg).__name__} computed {length} bytes, '
                           f'rclpy serialized only {len(raw)}')
    del raw[length:]
    for a, b in pads:
        raw[a:b] = bytes(b - a)
    return bytes(raw)


# -- reading ---------------------------------------------------------------------------------
class CdrError(ValueError):
    """Bytes that are not the plain-CDR form of the expected message."""


def _order(data):
    """
    ``'<'`` or ``'>'`` from the encapsulation header (representation id 0x0000 CDR_BE,
    0x0001 CDR_LE; the options bytes are ignored).
    """
    if len(data) < HEADER_SIZE or data[0] != 0 or data[1] not in (0, 1):
        raise CdrError(f'not a plain CDR payload (header {bytes(data[:HEADER_SIZE]).hex()})')
    return '<' if data[1] == 1 else '>'


def _align(pos, n):
    """
    ``pos`` (absolute, header included) moved up to a multiple of ``n`` counted from the end
    of the encapsulation header.
    """
    return HEADER_SIZE + -(-(pos - HEADER_SIZE) // n) * n


def _skip_string(data, pos, e):
    pos = _align(pos, 4)
    (n,) = struct.unpack_from(e + 'I', data, pos)
    return pos + 4 + n


def _string(data, pos, e):
    pos = _align(pos, 4)
    (n,) = struct.unpack_from(e + 'I', data, pos)
    raw = bytes(data[pos + 4:pos + 4 + n])
    return raw.split(b'\0', 1)[0].decode('utf-8', 'replace'), pos + 4 + n


def _doubles(data, pos, e):
    """(tuple of a float64[] sequence, position after it)."""
    pos = _align(pos, 4)
    (n,) = struct.unpack_from(e + 'I', data, pos)
    pos += 4
    if not n:
        return (), pos
    pos = _align(pos, 8)
    return struct.unpack_from(f'{e}{n}d', data, pos), pos + 8 * n


def _stamp(data, e):
    """(header stamp [ns], position after std_msgs/Header)."""
    sec, nsec = struct.unpack_from(e + 'iI', data, HEADER_SIZE)
    return sec * 1_000_000_000 + nsec, _skip_string(data, HEADER_SIZE + 8, e)


def read_odometry(data):
    """
    ``(stamp_ns, (x, y, z), (w, x, y, z), u)`` of a nav_msgs/Odometry: pose position and
    orientation quaternion, twist linear x.
    """
    try:
        e = _order(data)
        stamp, pos = _stamp(data, e)
        pos = _align(_skip_string(data, pos, e), 8)  # child_frame_id, then the pose doubles
        px, py, pz, qx, qy, qz, qw = struct.unpack_from(e + '7d', data, pos)
        (u,) = struct.unpack_from(e + 'd', data, pos + 8 * (7 + 36))
    except struct.error as exc:
        raise CdrError(f'nav_msgs/Odometry cut short ({exc})') from None
    return stamp, (px, py, pz), (qw, qx, qy, qz), u


def read_float64(data):
    """The value of a std_msgs/Float64."""
    try:
        return struct.unpack_from(_order(data) + 'd', data, HEADER_SIZE)[0]
    except struct.error as exc:
        raise CdrError(f'std_msgs/Float64 cut short ({exc})') from None


def read_joint_state(data):
    """``(stamp_ns, names, position, velocity)`` of a sensor_msgs/JointState (effort unread)."""
    try:
        e = _order(data)
        stamp, pos = _stamp(data, e)
        pos = _align(pos, 4)
        (n,) = struct.unpack_from(e + 'I', data, pos)
        pos += 4
        names = []
        for _ in range(n):
            name, pos = _string(data, pos, e)
            names.append(name)
        position, pos = _doubles(data, pos, e)
        velocity, pos = _doubles(data, pos, e)
    except struct.error as exc:
        raise CdrError(f'sensor_msgs/JointState cut short ({exc})') from None
    return stamp, names, position, velocity


def read_float64_multi_array(data):
    """``(first dimension's label or '', data)`` of a std_msgs/Float64MultiArray."""
    try:
        e = _order(data)
        (ndim,) = struct.unpack_from(e + 'I', data, HEADER_SIZE)
        pos = HEADER_SIZE + 4
        label = ''
        for k in range(ndim):
            lb, pos = _string(data, pos, e)
            pos = _align(pos, 4) + 8  # size, stride
            if k == 0:
                label = lb
        pos = _align(pos, 4) + 4  # data_offset
        values, _ = _doubles(data, pos, e)
    except struct.error as exc:
        raise CdrError(f'std_msgs/Float64MultiArray cut short ({exc})') from None
    return label, values


# -- reading many messages at once -----------------------------------------------------------
class _Batch:
    """
    Vectorised reads of the same field in many CDR payloads: payload ``i`` is
    ``data[start[i]:end[i]]`` (:class:`auv_bringup_scripts.bag.reader.MessageArrays`). Every
    position is an int64 array, one entry per payload, moved by the alignment rules of the
    per-message readers above, in each payload's own byte order. ``active`` masks say which
    payloads hold the field. A read past a payload's end marks it in ``bad`` instead of
    raising; :meth:`check` then lets the per-message reader name that payload's problem.
    """

    def __init__(self, arrays):
        self.data, self.start, self.end = arrays.data, arrays.start, arrays.end
        self.all = np.ones(len(self.start), dtype=bool)
        self.bad = np.zeros(len(self.start), dtype=bool)
        head = self.take(self.start, 2, self.all)
        self.bad |= (head[:, 0] != 0) | (head[:, 1] > 1)
        self.big = head[:, 1] == 0  # CDR_BE

    def take(self, pos, size, active):
        """``(n, size)`` uint8: the bytes at ``pos`` (zeros where not ``active`` or bad)."""
        self.bad |= active & (pos + size > self.end)
        ok = active & ~self.bad
        if not size:
            return np.zeros((len(pos), 0), np.uint8)
        if ok.all():  # the usual case: every payload holds the field
            return self.data[pos[:, None] + np.arange(size)]
        p = np.clip(np.where(ok, pos, 0), 0, max(len(self.data) - size, 0))
        raw = self.data[p[:, None] + np.arange(size)]
        raw[~ok] = 0
        return raw

    def num(self, pos, dtype, active, count=1):
        """``(n, count)`` values of numpy type ``dtype`` (little-endian spelling) at ``pos``."""
        size = np.dtype(dtype).itemsize
        raw = self.take(pos, size * count, active)
        flip = self.big & active
        if flip.any():
            raw[flip] = raw[flip].reshape(-1, count, size)[:, :, ::-1].reshape(-1, size * count)
        return raw.view(dtype).reshape(len(pos), count)

    def align(self, pos, n):
        """:func:`_align` of every position."""
        return HEADER_SIZE + self.start + -(-(pos - self.start - HEADER_SIZE) // n) * n

    def count(self, pos, active, min_size):
        """
        ``(uint32 count at pos aligned to 4, position after it)``; a count whose elements
        (``min_size`` bytes or more each) cannot fit in the payload marks it bad.
        """
        pos = self.align(pos, 4)
        n = self.num(pos, '<u4', active)[:, 0].astype(np.int64)
        pos = pos + 4
        self.bad |= active & (n * min_size > self.end - pos)
        return np.where(active & ~self.bad, n, 0), pos

    def skip_string(self, pos, active):
        n, pos = self.count(pos, active, 1)
        return pos + n

    def strings(self, pos, active):
        """
        ``(distinct strings, index of each payload's string, position after)``; a string is
        cut at its first NUL and decoded as UTF-8 with replacement, as :func:`_string`.
        """
        n, pos = self.count(pos, active, 1)
        self.bad |= active & (pos + n > self.end)
        live = active & ~self.bad
        width = int(n[live].max()) if live.any() else 0
        col = np.arange(width)[None, :]
        raw = self.data[np.minimum(pos[:, None] + col, len(self.data) - 1)] if width else \
            np.zeros((len(pos), 1), np.uint8)
        raw[(col >= n[:, None]) | ~live[:, None]] = 0
        cut = np.where((raw == 0).any(axis=1), (raw == 0).argmax(axis=1), raw.shape[1])
        raw[np.arange(raw.shape[1])[None, :] >= cut[:, None]] = 0  # cut at the first NUL
        keys, ids = _distinct_rows(raw)
        names = [bytes(k).split(b'\0', 1)[0].decode('utf-8', 'replace') for k in keys]
        return names, ids, pos + n

    def doubles(self, pos, active):
        """
        ``(values (n, largest count) nan-padded, counts, position after)`` of a float64[]
        (an empty sequence is not aligned to 8, as :func:`_doubles`).
        """
        n, pos = self.count(pos, active, 8)
        live = active & (n > 0)
        pos = np.where(live, self.align(pos, 8), pos)
        width = int(n[live].max()) if live.any() else 0
        vals = np.full((len(pos), width), np.nan)
        if width:
            raw = self.num(pos, '<f8', live, width) if (n[live] == width).all() else None
            if raw is not None:
                vals[live] = raw[live]
            else:
                for k in range(width):
                    has = live & (n > k)
                    vals[has, k] = self.num(pos + 8 * k, '<f8', has)[has, 0]
        return vals, n, pos + 8 * n

    def stamp(self):
        """std_msgs/Header: ``(stamp [ns] int64, position after frame_id)``."""
        sec = self.num(self.start + HEADER_SIZE, '<i4', self.all)[:, 0].astype(np.int64)
        nsec = self.num(self.start + HEADER_SIZE + 4, '<u4', self.all)[:, 0].astype(np.int64)
        return sec * 1_000_000_000 + nsec, self.skip_string(self.start + HEADER_SIZE + 8,
                                                            self.all)

    def check(self, arrays, reader):
        """
        Raise the per-message ``reader``'s :class:`CdrError` for the first bad payload
        (its ``index`` attribute: which payload).
        """
        if not self.bad.any():
            return
        i = int(np.argmax(self.bad))
        try:
            reader(arrays.payload(i))  # that payload's problem in the reader's words
        except CdrError as exc:
            exc.index = i
            raise
        exc = CdrError('a string or sequence runs past the end of the message')
        exc.index = i
        raise exc


def _distinct_rows(raw, few=32):
    """
    ``(distinct rows, index of each row's)`` of a uint8 matrix. The strings of a topic are
    nearly always a handful (frame ids, joint names, labels): those are found by comparing
    every row with each new one; beyond ``few`` distinct rows, by sorting.
    """
    ids = np.full(len(raw), -1, dtype=np.int64)
    keys = []
    while len(keys) < few:
        todo = np.nonzero(ids < 0)[0]
        if not len(todo):
            return keys, ids
        key = raw[todo[0]]
        ids[todo[(raw[todo] == key).all(axis=1)]] = len(keys)
        keys.append(key)
    keys, inv = np.unique(raw, axis=0, return_inverse=True)
    return list(keys), np.asarray(inv).reshape(-1)


def read_odometries(arrays):
    """
    :func:`read_odometry` of every payload of ``arrays``: ``{stamp, x, y, z, qw, qx, qy,
    qz, u}`` arrays (stamp int64 [ns]).
    """
    b = _Batch(arrays)
    stamp, pos = b.stamp()
    pos = b.align(b.skip_string(pos, b.all), 8)  # child_frame_id, then the pose doubles
    pose = b.num(pos, '<f8', b.all, 7)
    u = b.num(pos + 8 * (7 + 36), '<f8', b.all)[:, 0]
    b.check(arrays, read_odometry)
    return {'stamp': stamp, 'x': pose[:, 0], 'y': pose[:, 1], 'z': pose[:, 2], 'qw': pose[:, 6],
            'qx': pose[:, 3], 'qy': pose[:, 4], 'qz': pose[:, 5], 'u': u}


def read_float64s(arrays):
    """:func:`read_float64` of every payload: ``{value}``."""
    b = _Batch(arrays)
    v = b.num(b.start + HEADER_SIZE, '<f8', b.all)[:, 0]
    b.check(arrays, read_float64)
    return {'value': v}


def read_joint_states(arrays, fields):
    """
    The joints of :func:`read_joint_state` of every payload: ``{stamp, joints}`` with
    ``joints[name] = (message index, value)`` arrays, one entry per occurrence of ``name`` in a
    message's names whose ``fields[name]`` array (``'position'`` or ``'velocity'``) has an
    element at that index; in message order, then name order.
    """
    b = _Batch(arrays)
    stamp, pos = b.stamp()
    count, pos = b.count(pos, b.all, 4)
    slots = []
    for k in range(int(count.max()) if len(count) else 0):
        names, ids, pos = b.strings(pos, count > k)
        slots.append((count > k, names, ids))
    position, npos, pos = b.doubles(pos, b.all)
    velocity, nvel, pos = b.doubles(pos, b.all)
    b.check(arrays, read_joint_state)
    out = {}
    for name, field in fields.items():
        vals, n = (position, npos) if field == 'position' else (velocity, nvel)
        msg, slot, value = [], [], []
        for k, (has, names, ids) in enumerate(slots):
            if name not in names:
                continue
            sel = has & np.isin(ids, [i for i, nm in enumerate(names) if nm == name]) & (n > k)
            idx = np.nonzero(sel)[0]
            msg.append(idx)
            slot.append(np.full(len(idx), k))
            value.append(vals[idx, k])
        if msg:
            msg, slot, value = map(np.concatenate, (msg, slot, value))
            order = np.lexsort((slot, msg))
            out[name] = (msg[order], value[order])
        else:
            out[name] = (np.zeros(0, np.int64), np.zeros(0))
    return {'stamp': stamp, 'joints': out}


def read_float64_multi_arrays(arrays):
    """
    :func:`read_float64_multi_array` of every payload: ``{labels, label, data, count}``:
    the distinct first-dimension labels, each payload's index into them, its data as rows of a
    nan-padded matrix and its data length.
    """
    b = _Batch(arrays)
    ndim, pos = b.count(b.start + HEADER_SIZE, b.all, 12)
    labels, label = [''], np.zeros(len(ndim), np.int64)
    for k in range(int(ndim.max()) if len(ndim) else 0):
        has = ndim > k
        names, ids, pos = b.strings(pos, has)
        pos = np.where(has, b.align(pos, 4) + 8, pos)  # size, stride
        if k == 0:
            labels = [''] + names
            label = np.where(has, ids + 1, 0)
    pos = b.align(pos, 4) + 4  # data_offset
    b.take(pos - 4, 4, b.all)
    data, count, _ = b.doubles(pos, b.all)
    b.check(arrays, read_float64_multi_array)
    return {'labels': labels, 'label': label, 'data': data, 'count': count}
