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
:class:`BagReader`: an MCAP file written by us, rosbag2 or anyone else; summaries
(:class:`BagSummary`, :class:`TopicSummary`), messages (:class:`BagMessage`) and per-topic message
arrays (:class:`MessageArrays`). Corrupt chunks are skipped and listed
(:class:`DamagedChunk`); a file without a valid footer is scanned record by record.
"""
import dataclasses
import os
from typing import Dict, Iterator, List, Optional

from auv_bringup_scripts.bag.chunks import (_chunk_data, _chunk_records, _chunks_holding,
                                            _corrupt, _CorruptChunk, _index_entries, _read_chunk,
                                            _read_record_at, _table_from_index, _table_from_walk)
from auv_bringup_scripts.bag.errors import BagReadError

from mcap.exceptions import McapError
from mcap.records import (Channel, Chunk, Footer, Header, Message, MessageIndex, Schema,
                          Statistics)
from mcap.stream_reader import StreamReader
import numpy as np

__all__ = ['BagReader', 'BagSummary', 'TopicSummary', 'BagMessage', 'MessageArrays',
           'DamagedChunk', 'iter_messages', 'statistics_of', 'MAGIC']


MAGIC = b'\x89MCAP0\r\n'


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


def statistics_of(path) -> Optional[Statistics]:
    from mcap.reader import make_reader
    with open(path, 'rb') as f:
        return make_reader(f).get_summary().statistics
