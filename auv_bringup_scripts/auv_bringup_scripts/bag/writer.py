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
:class:`BagWriter`: raw CDR messages into a rosbag2-compatible MCAP file (the layout of
:mod:`auv_bringup_scripts.bag`). Chunks are closed and flushed to the OS at least every
``chunk_flush_s`` seconds, so a killed writer loses at most that much and the rest stays readable
by the fallback scan of :class:`~auv_bringup_scripts.bag.reader.BagReader` (and by ``ros2 bag``'s
own scan).
"""
import dataclasses
import os
import time
from typing import Dict, List, Optional

from auv_bringup_scripts.bag.definitions import message_definition, type_hash
from auv_bringup_scripts.bag.errors import BagError, BagWriteError
from auv_msgs_py import qos as qos_mod

from mcap.writer import CompressionType, IndexType, Writer

__all__ = ['BagWriter', 'split_path', 'LIBRARY']


LIBRARY = 'auv-adrc-mcap_io/0.1.0'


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
    after one, the writer refuses further writes (nothing is dropped silently). ``final_name``:
    the file name the rosbag2 metadata records, for a file written under a temporary name and
    renamed when finished (default: the name written).
    """

    def __init__(self, path, overwrite=False, chunk_flush_s=1.0, chunk_size=768 * 1024,
                 compression='zstd', max_duration_s=None, max_size=None, library=LIBRARY,
                 clock=time.monotonic, final_name=None):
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
        self.final_name = final_name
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
        from auv_bringup_scripts.bag.cdr import serialize_message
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

    def _recorded_name(self):
        return self.final_name if self.final_name and not self._split else os.path.basename(
            self.path)

    def _finish_file(self):
        self._files_meta.append({
            'path': self._recorded_name(),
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
            'relative_file_paths': [self._recorded_name()],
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
