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
rosbag2-compatible MCAP writing and reading: the recorder, ``auv sim``, play, info, report.

Files follow ``shared/reference/mcap_ros2_conventions.md``: profile ``ros2``; one schema per type,
encoding ``ros2msg`` with the full concatenated definition built from the installed ``.msg`` files
(``ros2idl`` fallback, ``""`` when nothing is found); one channel per topic with ``cdr`` encoding
and ``offered_qos_profiles`` / ``topic_type_hash`` metadata; zstd chunks with message indexes,
statistics and summary; a complete ``rosbag2`` metadata record at close. Chunks are closed and
flushed to the OS at least every ``chunk_flush_s`` seconds, so a killed writer loses at most that
much and the rest stays readable by the fallback scan of :class:`BagReader` (and by ``ros2 bag``'s
own scan).

Nothing here imports rclpy except :meth:`BagWriter.write_message`.
"""
import dataclasses
import io
import json
import os
import re
import struct
import sys
import time
from typing import Dict, Iterator, List, Optional

from auv_msgs_py import qos as qos_mod

from mcap.data_stream import ReadDataStream
from mcap.exceptions import McapError
from mcap.records import (Channel, Chunk, Footer, Header, Message, MessageIndex, Schema,
                          Statistics)
from mcap.stream_reader import get_chunk_data_stream, StreamReader
from mcap.writer import CompressionType, IndexType, Writer
import numpy as np

__all__ = ['BagError', 'BagWriteError', 'BagReadError', 'BagWriter', 'BagReader', 'BagSummary',
           'TopicSummary', 'BagMessage', 'MessageArrays', 'iter_messages', 'message_definition',
           'type_hash',
           'split_path', 'MAGIC', 'LIBRARY']

MAGIC = b'\x89MCAP0\r\n'
LIBRARY = 'auv-adrc-mcap_io/0.1.0'
SEPARATOR = '=' * 80 + '\n'
_PRIMITIVES = {'bool', 'byte', 'char', 'float32', 'float64', 'int8', 'uint8', 'int16', 'uint16',
               'int32', 'uint32', 'int64', 'uint64', 'string', 'wstring'}
_TYPE_RE = re.compile(r'^([A-Za-z0-9_]+)/(?:msg/|srv/)?([A-Za-z0-9_]+)$')
_DEP_RE = re.compile(r'(?:^|\n)\s*([A-Za-z0-9_/]+)(?:\[[^\]]*\])?\s+')
_IDL_INCLUDE_RE = re.compile(r'#include\s+"([A-Za-z0-9_]+)/msg/([A-Za-z0-9_]+)\.idl"')


class BagError(Exception):
    """A user-facing problem with a bag file (message is printed without a traceback)."""


class BagWriteError(BagError):
    """Writing failed (unwritable path, disk full, existing file ...)."""


class BagReadError(BagError):
    """The file is missing, not an MCAP file, or unreadable."""


# --------------------------------------------------------------------------------------------
# Message definitions (Section 1a of the conventions)

def _prefixes():
    seen = []
    for p in os.environ.get('AMENT_PREFIX_PATH', '').split(os.pathsep) + [sys.prefix]:
        if p and p not in seen:
            seen.append(p)
    return seen


def _interface_file(pkg, sub, name, ext):
    for prefix in _prefixes():
        path = os.path.join(prefix, 'share', pkg, sub, f'{name}.{ext}')
        if os.path.isfile(path):
            return path
    return None


def _read(path):
    with open(path, encoding='utf-8') as f:
        return f.read()


def _msg_deps(text, pkg):
    deps = set()
    for m in _DEP_RE.finditer(text):
        word = m.group(1)
        if word in _PRIMITIVES:
            continue
        deps.add(word if '/' in word else f'{pkg}/{word}')
    return sorted(deps)


def _msg_full_text(pkg, name):
    root = _interface_file(pkg, 'msg', name, 'msg')
    if root is None:
        return None
    seen = set()
    out = [_read(root)]

    def expand(text, cur_pkg):
        for dep in _msg_deps(text, cur_pkg):
            if dep in seen:
                continue
            seen.add(dep)
            m = _TYPE_RE.match(dep)
            path = _interface_file(m.group(1), 'msg', m.group(2), 'msg') if m else None
            if path is None:
                raise LookupError(dep)
            dep_text = _read(path)
            out.append('\n' + SEPARATOR + f'MSG: {dep}\n' + dep_text)
            expand(dep_text, m.group(1))

    expand(out[0], pkg)
    return ''.join(out)


def _idl_full_text(pkg, name):
    root = _interface_file(pkg, 'msg', name, 'idl')
    if root is None:
        return None
    seen = {(pkg, name)}
    out = []

    def emit(p, n, path):
        text = _read(path)
        out.append(SEPARATOR + f'IDL: {p}/msg/{n}\n' + text)
        for dp, dn in sorted(set(_IDL_INCLUDE_RE.findall(text))):
            if (dp, dn) in seen:
                continue
            seen.add((dp, dn))
            dpath = _interface_file(dp, 'msg', dn, 'idl')
            if dpath is None:
                raise LookupError(f'{dp}/msg/{dn}')
            emit(dp, dn, dpath)

    emit(pkg, name, root)
    return ''.join(out)


_DEF_CACHE = {}


def message_definition(type_name):
    """
    ``(encoding, data)`` of the MCAP schema of ``type_name`` (``pkg/msg/Type``), as rosbag2.

    ``ros2msg`` with the concatenated .msg texts; ``ros2idl`` if a .msg is missing; ``("", b"")``
    if the type is not installed (rosbags and rosbag2 accept that; never ``unknown``).
    """
    if type_name in _DEF_CACHE:
        return _DEF_CACHE[type_name]
    result = ('', b'')
    m = _TYPE_RE.match(type_name)
    if m:
        pkg, name = m.groups()
        try:
            text = _msg_full_text(pkg, name)
            if text is not None:
                result = ('ros2msg', text.encode())
        except LookupError:
            text = None
        if text is None:
            try:
                idl = _idl_full_text(pkg, name)
                if idl is not None:
                    result = ('ros2idl', idl.encode())
            except LookupError:
                pass
    _DEF_CACHE[type_name] = result
    return result


def type_hash(type_name):
    """The REP-2011 ``RIHS01_...`` hash of an installed type (``share/<pkg>/msg/<T>.json``)."""
    m = _TYPE_RE.match(type_name)
    if not m:
        return ''
    path = _interface_file(m.group(1), 'msg', m.group(2), 'json')
    if path is None:
        return ''
    try:
        with open(path, encoding='utf-8') as f:
            hashes = json.load(f).get('type_hashes', [])
        full = type_name if '/msg/' in type_name else f'{m.group(1)}/msg/{m.group(2)}'
        for h in hashes:
            if h.get('type_name') == full:
                return h.get('hash_string', '')
        return hashes[0].get('hash_string', '') if hashes else ''
    except (OSError, ValueError, AttributeError, IndexError):
        return ''


# --------------------------------------------------------------------------------------------
# Writing

def split_path(path, index):
    """Name of split file ``index`` of ``path``: ``run.mcap`` -> ``run_0.mcap``, ``run_1.mcap``."""
    root, ext = os.path.splitext(path)
    return f'{root}_{index}{ext or ".mcap"}'


def _describe_os_error(path, exc):
    import errno
    if exc.errno == errno.ENOSPC:
        return f'{path}: no space left on device; recording stopped'
    if exc.errno in (errno.EACCES, errno.EPERM, errno.EROFS):
        return f'{path}: not writable ({exc.strerror})'
    if exc.errno == errno.ENOENT:
        return f'{path}: directory {os.path.dirname(os.path.abspath(path))!r} does not exist'
    if exc.errno == errno.EISDIR:
        return f'{path}: is a directory'
    return f'{path}: {exc.strerror or exc}'


def _suffix_problem(path):
    if path.endswith('.mcap'):
        return None
    return (f'{path}: output file name must end in .mcap (rosbags and ros2 bag identify MCAP '
            'files by the suffix)')


@dataclasses.dataclass
class _Topic:
    name: str
    type_name: str
    qos_yaml: str
    type_hash: str
    schema: Optional[tuple] = None
    channel_id: int = 0
    sequence: int = 0
    count: int = 0          # messages written, all files
    file_count: int = 0     # messages written, current file


class BagWriter:
    """
    Write raw CDR messages into a rosbag2-compatible MCAP file.

    ``BagWriter(path, overwrite=False, chunk_flush_s=1.0)``; then :meth:`add_topic`, :meth:`write`
    (or :meth:`write_message`) and :meth:`close` (also a context manager). ``max_duration_s`` /
    ``max_size`` split the recording into ``<stem>_0.mcap``, ``<stem>_1.mcap``, ...; without them
    ``path`` itself is written. All I/O failures raise :class:`BagWriteError` with a clear message;
    after one, the writer refuses further writes (nothing is dropped silently).
    """

    def __init__(self, path, overwrite=False, chunk_flush_s=1.0, chunk_size=768 * 1024,
                 compression='zstd', max_duration_s=None, max_size=None, library=LIBRARY,
                 clock=time.monotonic):
        if compression not in ('zstd', 'lz4', 'none'):
            raise ValueError(f'compression must be zstd, lz4 or none, got {compression!r}')
        if max_duration_s is not None and max_duration_s <= 0:
            raise ValueError('max_duration_s must be > 0')
        if max_size is not None and max_size <= 0:
            raise ValueError('max_size must be > 0')
        self.base_path = str(path)
        self.overwrite = overwrite
        self.chunk_flush_s = chunk_flush_s
        self.chunk_size = chunk_size
        self.compression = compression
        self.max_duration_ns = None if max_duration_s is None else int(max_duration_s * 1e9)
        self.max_size = max_size
        self.library = library
        self._clock = clock
        self._split = max_duration_s is not None or max_size is not None
        self._topics: Dict[str, _Topic] = {}
        self._schemas: Dict[str, int] = {}
        self._file = None
        self._writer = None
        self._failed = None
        self._closed = False
        self.paths: List[str] = []
        self._file_index = 0
        self._file_start_ns = None
        self._file_end_ns = None
        self._file_messages = 0
        self._files_meta = []
        self._open_file()

    # -- file management ------------------------------------------------------------------
    @property
    def path(self):
        """The file currently being written."""
        return self.paths[-1]

    def _open_file(self):
        path = split_path(self.base_path, self._file_index) if self._split else self.base_path
        if _suffix_problem(path):
            raise BagWriteError(_suffix_problem(path))
        try:
            if os.path.isdir(path):
                raise BagWriteError(f'{path}: is a directory')
            self._file = open(path, 'wb' if self.overwrite else 'xb')
        except FileExistsError:
            raise BagWriteError(f'{path}: file exists; pass --overwrite to replace it') from None
        except OSError as exc:
            raise BagWriteError(_describe_os_error(path, exc)) from None
        self.paths.append(path)
        comp = {'zstd': CompressionType.ZSTD, 'lz4': CompressionType.LZ4,
                'none': CompressionType.NONE}[self.compression]
        self._writer = Writer(self._file, chunk_size=self.chunk_size, compression=comp,
                              index_types=IndexType.ALL)
        self._schemas = {}
        self._file_start_ns = None
        self._file_end_ns = None
        self._file_messages = 0
        self._last_flush = self._clock()
        self._io(lambda: self._writer.start(profile='ros2', library=self.library))
        for t in self._topics.values():
            t.file_count = 0
            self._register(t)
        # the magic and header to the OS at once: a writer killed before its first chunk leaves a
        # truncated, repairable file, not one without magic bytes (seen: SIGKILL 0.1 s in)
        self._io(self._file.flush)

    def _io(self, fn):
        if self._failed:
            raise BagWriteError(self._failed)
        try:
            return fn()
        except OSError as exc:
            self._failed = _describe_os_error(self.path, exc)
            raise BagWriteError(self._failed) from None

    def _register(self, t):
        if t.type_name not in self._schemas:
            enc, data = t.schema if t.schema is not None else message_definition(t.type_name)
            self._schemas[t.type_name] = self._io(
                lambda: self._writer.register_schema(t.type_name, enc, data))
        metadata = {'offered_qos_profiles': t.qos_yaml, 'topic_type_hash': t.type_hash}
        t.channel_id = self._io(lambda: self._writer.register_channel(
            t.name, 'cdr', self._schemas[t.type_name], metadata=metadata))

    def add_topic(self, name, type_name, qos_specs=None, qos_yaml=None, topic_type_hash=None,
                  schema=None):
        """
        Declare a topic. ``qos_specs``: list of :class:`auv_msgs_py.qos.QosSpec` (one per
        publisher; default: the contract profile if ``name`` is a contract topic, else none);
        ``qos_yaml`` overrides with ready-made rosbag2 YAML; ``schema`` = ``(encoding, bytes)``
        overrides the definition looked up from the installed packages. Returns the channel id.
        """
        if name in self._topics:
            t = self._topics[name]
            if t.type_name != type_name:
                raise BagError(f'topic {name} already recorded as {t.type_name}, not {type_name}')
            return t.channel_id
        if qos_yaml is None:
            if qos_specs is None:
                try:
                    qos_specs = [qos_mod.qos_for_topic(name)]
                except KeyError:
                    qos_specs = []
            qos_yaml = qos_mod.rosbag2_qos_yaml(qos_specs)
        if topic_type_hash is None:
            topic_type_hash = type_hash(type_name)
        t = _Topic(name, type_name, qos_yaml, topic_type_hash, schema)
        self._register(t)
        self._topics[name] = t
        return t.channel_id

    @property
    def topics(self):
        return {name: (t.type_name, t.count) for name, t in self._topics.items()}

    # -- writing --------------------------------------------------------------------------
    def write(self, topic, data, log_time_ns, publish_time_ns=None):
        """Append one serialized (CDR) message. ``log_time_ns`` is the receive time (> 0)."""
        if self._closed:
            raise BagWriteError(f'{self.base_path}: writer is closed')
        t = self._topics.get(topic)
        if t is None:
            raise BagError(f'topic {topic!r} was not added (call add_topic first)')
        log_time_ns = int(log_time_ns)
        if log_time_ns <= 0:
            raise ValueError(f'log_time must be > 0 ns, got {log_time_ns}')
        if self._split and self._file_start_ns is not None and self._should_split(log_time_ns):
            self._rotate()
        t.sequence += 1
        pub = log_time_ns if publish_time_ns is None else int(publish_time_ns)
        self._io(lambda: self._writer.add_message(t.channel_id, log_time_ns, data, pub,
                                                  sequence=t.sequence & 0xFFFFFFFF))
        t.count += 1
        t.file_count += 1
        self._file_messages += 1
        if self._file_start_ns is None or log_time_ns < self._file_start_ns:
            self._file_start_ns = log_time_ns
        if self._file_end_ns is None or log_time_ns > self._file_end_ns:
            self._file_end_ns = log_time_ns
        self.maybe_flush()

    def write_message(self, topic, msg, t_ns, publish_time_ns=None):
        """Serialize an rclpy message and :meth:`write` it."""
        from auv_bringup_scripts.cdr import serialize_message
        self.write(topic, serialize_message(msg), t_ns, publish_time_ns)

    def _should_split(self, log_time_ns):
        if self.max_duration_ns is not None and \
                log_time_ns - self._file_start_ns >= self.max_duration_ns:
            return True
        if self.max_size is not None and self._file.tell() >= self.max_size:
            return True
        return False

    def maybe_flush(self):
        """Close the open chunk and push it to the OS if ``chunk_flush_s`` has passed."""
        if self._closed or self._failed:
            return False
        now = self._clock()
        if now - self._last_flush >= self.chunk_flush_s:
            self.flush()
            return True
        return False

    def flush(self):
        self._last_flush = self._clock()
        self._io(self._writer.flush)

    def _finish_file(self):
        self._files_meta.append({
            'path': os.path.basename(self.path),
            'starting_time': {'nanoseconds_since_epoch': self._file_start_ns or 0},
            'duration': {'nanoseconds': (self._file_end_ns - self._file_start_ns)
                         if self._file_start_ns else 0},
            'message_count': self._file_messages})

        def finish():
            self._writer._Writer__finalize_chunk()  # end the chunk before the metadata record
            self._writer.add_metadata('rosbag2', {'serialized_metadata': self._rosbag2_yaml()})
            self._writer.finish()
            self._file.flush()
            os.fsync(self._file.fileno())
        try:
            self._io(finish)
        finally:
            try:
                self._file.close()
            except OSError:
                pass

    def _rotate(self):
        self._finish_file()
        self._file_index += 1
        self._open_file()

    def _rosbag2_yaml(self):
        import yaml
        start = self._file_start_ns or 0
        topics = []
        for t in self._topics.values():
            try:
                qos = yaml.safe_load(t.qos_yaml) or []
            except yaml.YAMLError:
                qos = []
            topics.append({'topic_metadata': {
                'name': t.name, 'type': t.type_name, 'serialization_format': 'cdr',
                'offered_qos_profiles': qos, 'type_description_hash': t.type_hash},
                'message_count': t.file_count})
        meta = {
            'version': 9, 'storage_identifier': 'mcap',
            'duration': {'nanoseconds': (self._file_end_ns - start) if start else 0},
            'starting_time': {'nanoseconds_since_epoch': start},
            'message_count': self._file_messages,
            'topics_with_message_count': topics,
            'compression_format': '', 'compression_mode': '',
            'relative_file_paths': [os.path.basename(self.path)],
            'files': [self._files_meta[-1]],
            'custom_data': {}, 'ros_distro': 'jazzy'}
        return yaml.safe_dump(meta, sort_keys=False)

    def close(self):
        """Finish the file: summary, indexes, footer; fsync. Idempotent."""
        if self._closed:
            return
        self._closed = True
        if self._failed:
            try:
                self._file.close()
            except OSError:
                pass
            raise BagWriteError(self._failed)
        self._finish_file()

    def abort(self):
        """Close the file descriptor without finishing (used after a write error)."""
        self._closed = True
        try:
            self._file.close()
        except OSError:
            pass

    def __enter__(self):
        return self

    def __exit__(self, exc_type, exc, tb):
        if exc_type is not None and self._failed:
            self.abort()
        else:
            self.close()
        return False


# --------------------------------------------------------------------------------------------
# Reading

@dataclasses.dataclass
class TopicSummary:
    name: str
    type: str  # noqa: A003 - public field, named as rosbag2's topic metadata ('type')
    count: int = 0
    first_ns: Optional[int] = None
    last_ns: Optional[int] = None
    qos_yaml: str = ''
    type_hash: str = ''
    schema_encoding: str = ''
    schema_data: bytes = b''

    @property
    def rate_hz(self):
        if self.count < 2 or self.last_ns == self.first_ns:
            return 0.0
        return (self.count - 1) / ((self.last_ns - self.first_ns) * 1e-9)


@dataclasses.dataclass
class BagSummary:
    path: str
    size: int
    profile: str
    library: str
    truncated: bool
    problem: str
    message_count: int
    start_ns: Optional[int]
    end_ns: Optional[int]
    compression: List[str]
    chunk_count: int
    topics: Dict[str, TopicSummary]
    #: Corrupt chunks that were skipped: what :meth:`BagReader.damage_report` lists.
    damaged: List['DamagedChunk'] = dataclasses.field(default_factory=list)

    @property
    def lost_messages(self):
        """Messages in the skipped chunks (None if a chunk's count is unknown)."""
        counts = [d.messages for d in self.damaged]
        return None if None in counts else sum(counts)

    @property
    def duration_ns(self):
        return 0 if self.start_ns is None else self.end_ns - self.start_ns


@dataclasses.dataclass
class DamagedChunk:
    """
    A chunk whose data cannot be read (bit flip, bad copy): skipped, the rest of the file is
    read. ``messages`` comes from the chunk's message indexes (outside the chunk), if readable.
    """

    offset: int
    reason: str
    messages: Optional[int] = None
    start_ns: Optional[int] = None
    end_ns: Optional[int] = None

    def describe(self, path):
        lost = '' if self.messages is None else f'; {self.messages} messages lost'
        when = '' if self.start_ns is None else \
            f' (log time {self.start_ns / 1e9:.3f} .. {self.end_ns / 1e9:.3f} s)'
        return f'{path}: chunk at offset {self.offset} is corrupt ({self.reason}){lost}{when}'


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


@dataclasses.dataclass
class BagMessage:
    topic: str
    type: str  # noqa: A003 - public field, named as rosbag2's topic metadata ('type')
    log_time: int
    publish_time: int
    sequence: int
    data: bytes


@dataclasses.dataclass
class MessageArrays:
    """
    Messages of one topic as arrays: ``log_time`` [ns] (int64) and where each CDR payload
    lies in ``data`` (uint8; a whole chunk), message ``i`` being ``data[start[i]:end[i]]``.
    """

    topic: str
    log_time: np.ndarray
    data: np.ndarray
    start: np.ndarray
    end: np.ndarray

    def __len__(self):
        return len(self.log_time)

    def payload(self, i):
        """The CDR bytes of message ``i``."""
        return self.data[self.start[i]:self.end[i]].tobytes()


class BagReader:
    """
    Read an MCAP file written by us, rosbag2 or anyone else.

    A complete file is read through its summary and indexes (messages in log-time order). A file
    without a valid footer (killed writer, copy cut short) is scanned record by record up to the
    first torn record; ``truncated`` is then True and ``problem`` says what was wrong.
    """

    def __init__(self, path):
        self.path = str(path)
        if not os.path.exists(self.path):
            raise BagReadError(f'{self.path}: no such file')
        if os.path.isdir(self.path):
            raise BagReadError(f'{self.path}: is a directory (pass the .mcap file itself)')
        try:
            self.size = os.path.getsize(self.path)
            with open(self.path, 'rb') as f:
                head = f.read(len(MAGIC))
                if self.size >= 2 * len(MAGIC):
                    f.seek(-len(MAGIC), os.SEEK_END)
                    tail = f.read(len(MAGIC))
                else:
                    tail = b''
        except OSError as exc:
            raise BagReadError(f'{self.path}: cannot read ({exc.strerror})') from None
        if head != MAGIC:
            raise BagReadError(f'{self.path}: not an MCAP file (bad magic bytes)')
        self.complete = tail == MAGIC
        self._summary = None
        self._damaged: Dict[int, DamagedChunk] = {}  # chunk offset -> what is wrong with it

    # -- summary ----------------------------------------------------------------------------
    def summary(self) -> BagSummary:
        if self._summary is None:
            s = None
            if self.complete:
                try:
                    s = self._summary_from_index()
                except (McapError, ValueError, OSError, KeyError, EOFError) as exc:
                    s = None
                    self._index_problem = f'summary unreadable ({exc}); scanned instead'
            if s is None:
                s = self._summary_from_scan()
            s.damaged = sorted(self._damaged.values(), key=lambda d: d.offset)
            self._summary = s
        return self._summary

    def _damage(self, offset, reason, messages=None, start_ns=None, end_ns=None):
        if offset not in self._damaged:
            self._damaged[offset] = DamagedChunk(offset, reason, messages, start_ns, end_ns)
        return self._damaged[offset]

    def _summary_from_index(self):
        from mcap.reader import make_reader
        with open(self.path, 'rb') as f:
            reader = make_reader(f)
            header = reader.get_header()
            summ = reader.get_summary()
        if summ is None or summ.statistics is None:
            return None
        stats = summ.statistics
        topics = {}
        for cid, ch in sorted(summ.channels.items()):
            sc = summ.schemas.get(ch.schema_id)
            ts = topics.setdefault(ch.topic, TopicSummary(
                ch.topic, sc.name if sc else '',
                qos_yaml=ch.metadata.get('offered_qos_profiles', ''),
                type_hash=ch.metadata.get('topic_type_hash', ''),
                schema_encoding=sc.encoding if sc else '', schema_data=sc.data if sc else b''))
            ts.count += stats.channel_message_counts.get(cid, 0)
        # per-channel first/last from the chunk indexes' message index is costly; use chunks
        comps = sorted({ci.compression or 'none' for ci in summ.chunk_indexes})
        count, start, end = stats.message_count, stats.message_start_time, \
            stats.message_end_time
        if topics:
            self._topic_times_from_chunks(topics, summ)
            if self._damaged:  # the statistics count what was written, not what is readable
                count = sum(t.count for t in topics.values())
                firsts = [t.first_ns for t in topics.values() if t.first_ns is not None]
                lasts = [t.last_ns for t in topics.values() if t.last_ns is not None]
                start, end = (min(firsts), max(lasts)) if firsts else (None, None)
        return BagSummary(
            self.path, self.size, header.profile, header.library, False, '',
            count, start if count else None, end if count else None,
            comps, stats.chunk_count, topics)

    def _topic_times_from_chunks(self, topics, summ):
        # Exact per-topic first/last log times need every message's log time: one pass over the
        # chunks, each decompressed and CRC checked and its records found through the message
        # indexes (checked against the records, :func:`_table_from_index`). This pass also
        # finds corrupt chunks; then the counts are those of the readable messages.
        counted = dict.fromkeys(topics, 0)
        with open(self.path, 'rb') as f:
            for _ci, table in self._chunk_tables(f, summ, None):
                for cid in np.unique(table.channel).tolist():
                    ch = summ.channels.get(cid)
                    if ch is None:
                        continue
                    times = table.log_time[table.channel == cid]
                    ts = topics[ch.topic]
                    lo, hi = int(times.min()), int(times.max())
                    ts.first_ns = lo if ts.first_ns is None else min(ts.first_ns, lo)
                    ts.last_ns = hi if ts.last_ns is None else max(ts.last_ns, hi)
                    counted[ch.topic] += len(times)
        if self._damaged:
            for name, n in counted.items():
                topics[name].count = n

    def _chunk_tables(self, f, summ, want_ids):
        """
        ``(chunk index, _ChunkTable)`` of every readable chunk holding a channel of
        ``want_ids`` (None: every chunk), in file order; a corrupt chunk is recorded (with the
        message count of its indexes) and skipped.
        """
        chunks = sorted(_chunks_holding(summ, want_ids), key=lambda ci: ci.chunk_start_offset)
        for ci in chunks:
            try:
                chunk = _read_chunk(f, ci)
                try:
                    arr = np.frombuffer(_chunk_data(chunk), np.uint8)
                    entries = _index_entries(f, ci)
                    table = None if entries is None else _table_from_index(arr, entries)
                    if table is None:
                        table = _table_from_walk(arr)
                except Exception as exc:  # noqa: B902 - a failure inside one chunk damages it
                    raise _corrupt(chunk, ci.chunk_start_offset, exc) from None
            except _CorruptChunk as exc:
                self._chunk_damage(f, ci, exc)
                continue
            yield ci, table

    def _chunk_damage(self, f, ci, exc):
        """Record the corrupt chunk of index ``ci`` with the messages its indexes count."""
        counts = [_read_record_at(f, off, MessageIndex)
                  for off in ci.message_index_offsets.values()]
        lost = None if any(c is None for c in counts) else sum(len(c.records) for c in counts)
        self._damage(*exc.args, messages=lost, start_ns=ci.message_start_time,
                     end_ns=ci.message_end_time)

    def _scan(self, validate_crcs=False):
        """
        Yield (record, None) for every readable record; finally (None, problem or '').

        Chunks are opened here, one by one: a corrupt chunk is skipped (and listed in the
        summary's ``damaged``, with the message count of the message indexes that follow it)
        and the scan goes on with the next record. A torn record ends the scan (its length
        field cannot be trusted, so nothing after it can be found).
        """
        with open(self.path, 'rb') as f:
            reader = StreamReader(f, skip_magic=False, emit_chunks=True,
                                  validate_crcs=validate_crcs)
            it = reader.records
            damaged = None
            while True:
                pos = f.tell()
                try:
                    rec = next(it)
                except StopIteration:
                    yield None, ''
                    return
                except Exception as exc:  # noqa: B902 - any torn/corrupt record ends the scan
                    yield None, _describe_read_error(exc, f.tell())
                    return
                if isinstance(rec, Chunk):
                    try:
                        inner = _chunk_records(rec, pos)
                    except _CorruptChunk as exc:
                        seen = pos in self._damaged  # a second scan must not count again
                        damaged = self._damage(*exc.args, messages=0,
                                               start_ns=rec.message_start_time,
                                               end_ns=rec.message_end_time)
                        damaged = None if seen else damaged
                        continue
                    damaged = None
                    for r in inner:
                        yield r, None
                    continue
                if isinstance(rec, MessageIndex):
                    if damaged is not None and damaged.messages is not None:
                        damaged.messages += len(rec.records)
                    continue
                damaged = None
                yield rec, None

    def _summary_from_scan(self):
        schemas, channels, topics = {}, {}, {}
        header = None
        count, start, end, chunks, comps = 0, None, None, 0, set()
        problem = getattr(self, '_index_problem', '')
        saw_footer = False
        for rec, prob in self._scan():
            if rec is None:
                if prob:
                    problem = prob
                break
            if isinstance(rec, Header):
                header = rec
            elif isinstance(rec, Schema):
                schemas[rec.id] = rec
            elif isinstance(rec, Channel):
                channels[rec.id] = rec
                sc = schemas.get(rec.schema_id)
                topics.setdefault(rec.topic, TopicSummary(
                    rec.topic, sc.name if sc else '',
                    qos_yaml=rec.metadata.get('offered_qos_profiles', ''),
                    type_hash=rec.metadata.get('topic_type_hash', ''),
                    schema_encoding=sc.encoding if sc else '', schema_data=sc.data if sc else b''))
            elif isinstance(rec, Message):
                ch = channels.get(rec.channel_id)
                if ch is None:
                    continue
                ts = topics[ch.topic]
                ts.count += 1
                count += 1
                t = rec.log_time
                ts.first_ns = t if ts.first_ns is None else min(ts.first_ns, t)
                ts.last_ns = t if ts.last_ns is None else max(ts.last_ns, t)
                start = t if start is None else min(start, t)
                end = t if end is None else max(end, t)
            elif isinstance(rec, Footer):
                saw_footer = True
        truncated = not (self.complete and saw_footer and not problem)
        if truncated and not problem:
            problem = 'file ends without an MCAP footer'
        # chunk count / compression need the raw chunk records: a second, light scan
        chunks, comps = self._chunk_info()
        return BagSummary(self.path, self.size, header.profile if header else '',
                          header.library if header else '', truncated,
                          problem, count, start, end, sorted(comps), chunks, topics)

    def _chunk_info(self):
        chunks, comps = 0, set()
        try:
            with open(self.path, 'rb') as f:
                for rec in StreamReader(f, emit_chunks=True).records:
                    if isinstance(rec, Chunk):
                        chunks += 1
                        comps.add(rec.compression or 'none')
        except Exception:  # noqa: B902 - truncated tail ends the scan
            pass
        return chunks, comps

    # -- messages ---------------------------------------------------------------------------
    def messages(self, topics=None, log_time_order=True) -> Iterator[BagMessage]:
        """Messages (optionally of some topics) in log-time order (stable for equal times)."""
        wanted = None if topics is None else set(topics)
        if self.complete and not getattr(self, '_index_problem', ''):
            try:
                yield from self._indexed_messages(wanted, log_time_order)
                return
            except _FallBack:
                pass
        msgs = list(self._scanned_messages(wanted))
        if log_time_order:
            msgs.sort(key=lambda m: m.log_time)
        yield from msgs

    def message_arrays(self, topics) -> Iterator['MessageArrays']:
        """
        The messages of ``topics`` as :class:`MessageArrays` pieces (each of one topic, in
        file order; a topic's messages in log-time order are its pieces' messages sorted
        stably by log time, as :meth:`messages` orders them). A complete file is read chunk by
        chunk through its indexes, a piece per chunk and topic, without building a Python
        object per message; other files (truncated, no summary) through :meth:`messages`, a
        piece per topic. Corrupt chunks are skipped and recorded as in :meth:`messages`.
        """
        wanted = set(topics)
        if self.complete and not getattr(self, '_index_problem', ''):
            from mcap.reader import make_reader
            with open(self.path, 'rb') as f:
                try:
                    summ = make_reader(f).get_summary()
                except (McapError, ValueError, EOFError) as exc:
                    self._index_problem = str(exc)
                    summ = None
                if summ is not None and (summ.chunk_indexes or not summ.statistics
                                         or not summ.statistics.message_count):
                    ids = {cid: ch.topic for cid, ch in summ.channels.items()
                           if ch.topic in wanted}
                    for _ci, tb in self._chunk_tables(f, summ, set(ids)):
                        for cid, name in ids.items():
                            sel = tb.channel == cid
                            if sel.any():
                                yield MessageArrays(name, tb.log_time[sel], tb.data,
                                                    tb.start[sel], tb.end[sel])
                    return
        by_topic = {}
        for m in self.messages(topics=wanted, log_time_order=False):
            by_topic.setdefault(m.topic, []).append(m)
        for name, msgs in by_topic.items():
            lens = np.array([len(m.data) for m in msgs], dtype=np.int64)
            ends = np.cumsum(lens)
            yield MessageArrays(name, np.array([m.log_time for m in msgs], dtype=np.int64),
                                np.frombuffer(b''.join(m.data for m in msgs), np.uint8),
                                ends - lens, ends)

    def _indexed_messages(self, wanted, log_time_order):
        """
        Messages through the summary's chunk indexes, one chunk at a time, so a corrupt
        chunk is skipped (and recorded) and every other chunk is still read. Log-time order
        across overlapping chunks: a message is released once no unread chunk can hold an
        earlier one (ties keep file order, as the mcap reader does).
        """
        import heapq

        from mcap.reader import make_reader
        with open(self.path, 'rb') as f:
            reader = make_reader(f)
            try:
                summ = reader.get_summary()
            except (McapError, ValueError, EOFError) as exc:
                self._index_problem = str(exc)
                raise _FallBack() from None
            if summ is None or not summ.chunk_indexes and summ.statistics and \
                    summ.statistics.message_count:
                raise _FallBack()
            types = {cid: (summ.schemas[ch.schema_id].name if ch.schema_id in summ.schemas
                           else '') for cid, ch in summ.channels.items()}
            want_ids = None if wanted is None else {
                cid for cid, ch in summ.channels.items() if ch.topic in wanted}
            chunks = _chunks_holding(summ, want_ids)
            if log_time_order:
                chunks.sort(key=lambda ci: (ci.message_start_time, ci.chunk_start_offset))
            else:
                chunks.sort(key=lambda ci: ci.chunk_start_offset)
            heap = []
            for ci in chunks:
                while heap and heap[0][0] < ci.message_start_time:
                    yield heapq.heappop(heap)[3]
                for i, m in enumerate(self._chunk_messages(f, ci, summ.channels, types,
                                                           want_ids)):
                    if log_time_order:
                        heapq.heappush(heap, (m.log_time, ci.chunk_start_offset, i, m))
                    else:
                        yield m
            while heap:
                yield heapq.heappop(heap)[3]

    def _chunk_messages(self, f, ci, channels, types, want_ids):
        try:
            chunk = _read_chunk(f, ci)
            records = _chunk_records(chunk, ci.chunk_start_offset, want_ids)
        except _CorruptChunk as exc:
            self._chunk_damage(f, ci, exc)
            return
        for rec in records:
            if not isinstance(rec, Message) or (want_ids is not None
                                                and rec.channel_id not in want_ids):
                continue
            ch = channels.get(rec.channel_id)
            if ch is None:
                continue
            yield BagMessage(ch.topic, types.get(ch.id, ''), rec.log_time, rec.publish_time,
                             rec.sequence, rec.data)

    def _scanned_messages(self, wanted):
        schemas, channels = {}, {}
        for rec, _ in self._scan():
            if rec is None:
                return
            if isinstance(rec, Schema):
                schemas[rec.id] = rec
            elif isinstance(rec, Channel):
                channels[rec.id] = rec
            elif isinstance(rec, Message):
                ch = channels.get(rec.channel_id)
                if ch is None or (wanted is not None and ch.topic not in wanted):
                    continue
                sc = schemas.get(ch.schema_id)
                yield BagMessage(ch.topic, sc.name if sc else '', rec.log_time,
                                 rec.publish_time, rec.sequence, rec.data)

    def validate_crcs(self):
        """
        Scan the whole file checking chunk and data-section CRCs; returns messages counted.
        Raises :class:`BagReadError` on a mismatch or a torn record.
        """
        n = 0
        for rec, prob in self._scan(validate_crcs=True):
            if rec is None:
                if prob:
                    raise BagReadError(f'{self.path}: {prob}')
                break
            if isinstance(rec, Message):
                n += 1
        if self._damaged:
            raise BagReadError(next(iter(self._damaged.values())).describe(self.path))
        return n

    def damage_report(self):
        """One line per corrupt chunk (empty if none); call after :meth:`summary`."""
        return [d.describe(self.path) for d in self.summary().damaged]


def _describe_read_error(exc, offset):
    name = type(exc).__name__
    if name == 'EndOfFile':
        return f'file ends in the middle of a record (no MCAP footer; cut at byte {offset})'
    if name == 'CRCValidationError':
        return f'CRC mismatch: {exc}'
    return f'unreadable record near byte {offset} ({name}: {exc})' if str(exc) else \
        f'unreadable record near byte {offset} ({name})'


class _FallBack(Exception):
    pass


def iter_messages(path, topics=None) -> Iterator[BagMessage]:
    """Messages of the bag at ``path`` in log-time order (truncated files: the readable part)."""
    return BagReader(path).messages(topics=topics)


def salvage(src, dst, overwrite=False):
    """
    Copy every readable message of a truncated or damaged file into a new, finished ``dst``.

    Returns ``(messages copied, summary of src)``; the summary's ``truncated``/``problem`` and
    ``damaged`` say what was dropped. Raises :class:`BagReadError` if nothing is readable. The
    file is written under a temporary name and renamed at the end, so a failed repair leaves no
    half-written ``dst`` and never touches an existing one. The recovery path of ``auv bag info``
    does not need this (it scans), but rosbags needs a footer: salvage first, then open ``dst``.
    """
    reader = BagReader(src)
    s = reader.summary()
    if not s.message_count:
        why = s.problem or 'it holds no messages'
        if s.damaged:
            why = '; '.join(d.describe(src) for d in s.damaged)
        raise BagReadError(f'{src}: no readable message to copy ({why})')
    from auv_bringup_scripts.paths import output_problem
    problem = output_problem(dst, overwrite) or _suffix_problem(str(dst))
    if problem:
        raise BagWriteError(problem)
    tmp = os.path.join(os.path.dirname(os.path.abspath(dst)),
                       f'.{os.path.basename(dst)}.{os.getpid()}.partial.mcap')
    n = 0
    try:
        with BagWriter(tmp, overwrite=True, chunk_flush_s=1e9) as w:
            for name, ts in s.topics.items():
                w.add_topic(name, ts.type, qos_yaml=ts.qos_yaml, topic_type_hash=ts.type_hash,
                            schema=(ts.schema_encoding, ts.schema_data))
            for m in reader.messages():
                w.write(m.topic, m.data, m.log_time, m.publish_time)
                n += 1
        os.replace(tmp, dst)
    except BaseException:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        raise
    return n, s


def statistics_of(path) -> Optional[Statistics]:
    from mcap.reader import make_reader
    with open(path, 'rb') as f:
        return make_reader(f).get_summary().statistics
