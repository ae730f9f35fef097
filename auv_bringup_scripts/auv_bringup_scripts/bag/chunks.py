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
The records inside one MCAP chunk, for :mod:`auv_bringup_scripts.bag.reader`: the chunk
decompressed and CRC checked, its Schema / Channel / Message records walked, or its message
records found as arrays through the chunk's message indexes (checked against the records) or by
walking them; a chunk that cannot be read raises :class:`_CorruptChunk` with the reason, so the
reader skips that chunk only.
"""
import dataclasses
import io
import struct

from mcap.data_stream import ReadDataStream
from mcap.records import Channel, Chunk, Message, Schema
from mcap.stream_reader import get_chunk_data_stream
import numpy as np


class _CorruptChunk(Exception):
    pass


def _corrupt(chunk, offset, exc):
    """
    :class:`_CorruptChunk` for a failure reading ``chunk``, with the reason (``zstd: ...``,
    ``CRC mismatch``, ...).
    """
    name = type(exc).__name__
    if name == 'ZstdError':
        reason = f'zstd: {exc}'
    elif name == 'CRCValidationError':
        reason = f'CRC mismatch: {exc}'
    elif chunk.compression == 'lz4' and 'lz4' in type(exc).__module__:
        reason = f'lz4: {exc}'
    else:
        reason = f'{name}: {exc}' if str(exc) else name
    return _CorruptChunk(offset, reason)


def _chunk_records(chunk, offset, want_ids=None):
    """
    The records inside ``chunk`` (decompressed, CRC checked); :class:`_CorruptChunk` if the
    chunk cannot be read, with the reason.
    """
    try:
        return _break_chunk(chunk, want_ids)
    except Exception as exc:  # noqa: B902 - any failure inside one chunk damages that chunk only
        raise _corrupt(chunk, offset, exc) from None


#: MCAP record opcodes read inside chunks (MCAP spec, "Records").
_OP_SCHEMA, _OP_CHANNEL, _OP_MESSAGE = 0x03, 0x04, 0x05
_MESSAGE_HEAD = struct.Struct('<HIQQ')  # channel_id, sequence, log_time, publish_time


def _walk_records(data, start, end):
    """
    ``(opcode, body start, record end)`` of every record of ``data[start:end]`` in order. A
    record running past ``end`` raises ValueError (its length cannot be trusted).
    """
    pos = start
    while pos < end:
        if pos + 9 > end:
            raise ValueError(f'record header cut at byte {pos} of {end}')
        op = data[pos]
        (length,) = struct.unpack_from('<Q', data, pos + 1)
        body, pos = pos + 9, pos + 9 + length
        if pos > end:
            raise ValueError(f'record of {length} bytes runs past the chunk end ({end})')
        if op == _OP_MESSAGE and length < _MESSAGE_HEAD.size:
            raise ValueError(f'message record of {length} bytes')
        yield op, body, pos


def _chunk_data(chunk):
    """The decompressed bytes of ``chunk`` (CRC checked)."""
    stream, _size = get_chunk_data_stream(chunk, validate_crc=True)
    return stream._stream.getvalue()


def _break_chunk(chunk, want_ids=None):
    """
    The Schema, Channel and Message records of a chunk (others skipped), as the mcap
    library's ``breakup_chunk`` returns them, with the message records unpacked by one struct
    call each instead of five stream reads (a third of a report's time on a long bag); messages
    of channels not in ``want_ids`` (None: all) are skipped unbuilt. A record running past the
    end of the chunk raises ValueError.
    """
    data = _chunk_data(chunk)
    view = memoryview(data)
    out = []
    for op, body, end in _walk_records(data, 0, len(data)):
        if op == _OP_MESSAGE:
            cid, seq, log_time, pub_time = _MESSAGE_HEAD.unpack_from(data, body)
            if want_ids is not None and cid not in want_ids:
                continue
            out.append(Message(channel_id=cid, log_time=log_time, publish_time=pub_time,
                               sequence=seq, data=bytes(view[body + _MESSAGE_HEAD.size:end])))
        elif op in (_OP_SCHEMA, _OP_CHANNEL):
            cls = Schema if op == _OP_SCHEMA else Channel
            out.append(cls.read(ReadDataStream(io.BytesIO(data[body:end]))))
    return out


@dataclasses.dataclass
class _ChunkTable:
    """
    The message records of one decompressed chunk as arrays, in file order: channel id, log
    time, and where each payload starts and ends in ``data`` (a uint8 array of the chunk).
    """

    data: np.ndarray
    channel: np.ndarray
    log_time: np.ndarray
    start: np.ndarray
    end: np.ndarray


_INDEX_HEAD = struct.Struct('<BQHI')  # message index: opcode, record length, channel, bytes
_OP_MESSAGE_INDEX = 0x07


def _gather_le(arr, pos, n, dtype):
    """The little-endian ``dtype`` of ``n`` bytes at each position ``pos`` of uint8 ``arr``."""
    return arr[pos[:, None] + np.arange(n)].copy().view(dtype)[:, 0]


def _index_entries(f, ci):
    """
    ``(channel ids, log times, record offsets)`` of a chunk from its message index records
    (outside the chunk, uncompressed), or None if it has none or they are unreadable.
    """
    if not ci.message_index_offsets:
        return None
    first = min(ci.message_index_offsets.values())
    try:
        f.seek(first)
        raw = f.read(ci.message_index_length)
        parts = []
        for cid, off in ci.message_index_offsets.items():
            p = off - first
            op, _length, ch, nbytes = _INDEX_HEAD.unpack_from(raw, p)
            if op != _OP_MESSAGE_INDEX or ch != cid or nbytes % 16 or \
                    p + _INDEX_HEAD.size + nbytes > len(raw):
                return None
            parts.append((cid, np.frombuffer(raw, '<u8', nbytes // 8,
                                             p + _INDEX_HEAD.size).reshape(-1, 2)))
    except (struct.error, OSError, ValueError):
        return None
    cids = np.concatenate([np.full(len(e), cid, np.int64) for cid, e in parts])
    ents = np.concatenate([e for _cid, e in parts]).astype(np.int64)
    return cids, ents[:, 0], ents[:, 1]


def _table_from_index(arr, entries):
    """
    :class:`_ChunkTable` of the chunk bytes ``arr`` from its message index ``entries``, or
    None unless they describe every message record exactly: each indexed offset holds a message
    record of that channel and log time inside the chunk, and the bytes between them hold only
    other records (schemas, channels), so no message is missing from the index.
    """
    cids, times, offs = entries
    size = len(arr)
    order = np.argsort(offs, kind='stable')
    cids, times, offs = cids[order], times[order], offs[order]
    head = 9 + _MESSAGE_HEAD.size
    if len(offs) and (offs[0] < 0 or offs[-1] + head > size):
        return None
    if not len(offs):
        ends = offs
    else:
        lengths = _gather_le(arr, offs + 1, 8, '<u8').astype(np.int64)
        ends = offs + 9 + lengths
        if (arr[offs] != _OP_MESSAGE).any() or (lengths < _MESSAGE_HEAD.size).any() or \
                (ends > size).any() or (np.diff(offs) < 1).any() or \
                (_gather_le(arr, offs + 9, 2, '<u2') != cids).any() or \
                (_gather_le(arr, offs + 9 + 6, 8, '<u8').astype(np.int64) != times).any():
            return None
    # the gaps between message records: only non-message records may fill them
    gap_from = np.concatenate(([0], ends))
    gap_to = np.concatenate((offs, [size]))
    if (gap_to < gap_from).any():
        return None
    for a, b in zip(gap_from[gap_to > gap_from].tolist(), gap_to[gap_to > gap_from].tolist()):
        try:
            if any(op == _OP_MESSAGE for op, _b, _e in _walk_records(arr, a, b)):
                return None
        except (ValueError, struct.error):
            return None
    return _ChunkTable(arr, cids, times, offs + head, ends)


def _table_from_walk(arr):
    """
    :class:`_ChunkTable` of the chunk bytes ``arr`` found record by record (a chunk without
    usable message indexes); ValueError if a record is torn.
    """
    raw = arr.tobytes()
    rows = [(body, end) for op, body, end in _walk_records(raw, 0, len(raw))
            if op == _OP_MESSAGE]
    body = np.array([r[0] for r in rows], dtype=np.int64)
    end = np.array([r[1] for r in rows], dtype=np.int64)
    if not len(body):
        z = np.zeros(0, np.int64)
        return _ChunkTable(arr, z, z, z, z)
    cids = _gather_le(arr, body, 2, '<u2').astype(np.int64)
    times = _gather_le(arr, body + 6, 8, '<u8').astype(np.int64)
    return _ChunkTable(arr, cids, times, body + _MESSAGE_HEAD.size, end)


def _read_chunk(f, ci):
    """The Chunk record of chunk index ``ci``; :class:`_CorruptChunk` if its header is torn."""
    try:
        f.seek(ci.chunk_start_offset + 1 + 8)
        return Chunk.read(ReadDataStream(f))
    except Exception as exc:  # noqa: B902 - a torn chunk header damages this chunk
        raise _CorruptChunk(ci.chunk_start_offset, 'unreadable chunk header: '
                            + (f'{type(exc).__name__}: {exc}' if str(exc)
                               else type(exc).__name__)) from None


def _chunks_holding(summ, want_ids):
    """The chunk indexes of ``summ`` that may hold a channel of ``want_ids`` (None: all)."""
    return [ci for ci in summ.chunk_indexes if want_ids is None
            or not ci.message_index_offsets or want_ids & set(ci.message_index_offsets)]


def _read_record_at(f, offset, cls):
    """The record of type ``cls`` whose opcode byte is at ``offset`` (None if unreadable)."""
    try:
        f.seek(offset + 1 + 8)
        return cls.read(ReadDataStream(f))
    except Exception:  # noqa: B902 - a damaged index only costs the lost-message count
        return None
