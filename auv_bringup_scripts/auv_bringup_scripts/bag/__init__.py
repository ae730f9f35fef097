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
Bags: rosbag2-compatible MCAP files, written by the recorder and ``auv sim``, read by ``auv bag
play|info|repair`` and ``auv report``.

Files follow ``shared/reference/mcap_ros2_conventions.md``: profile ``ros2``; one schema per type,
encoding ``ros2msg`` with the full concatenated definition built from the installed ``.msg`` files
(``ros2idl`` fallback, ``""`` when nothing is found); one channel per topic with ``cdr`` encoding
and ``offered_qos_profiles`` / ``topic_type_hash`` metadata; zstd chunks with message indexes,
statistics and summary; a complete ``rosbag2`` metadata record at close.

* :mod:`.errors` -- :class:`~.errors.BagError` and its write / read kinds (printed without a
  traceback).
* :mod:`.definitions` -- a type's MCAP schema (message definition) and REP-2011 type hash.
* :mod:`.writer` -- :class:`~.writer.BagWriter` (chunk flushing, splitting, rosbag2 metadata).
* :mod:`.chunks` -- the records inside one chunk: walking, checking against the message
  indexes, why a corrupt chunk is unreadable.
* :mod:`.reader` -- :class:`~.reader.BagReader`: summaries, messages, message arrays, damaged
  chunks, the fallback scan of truncated files.
* :mod:`.repair` -- :func:`~.repair.salvage`: the readable part of a damaged file into a new one.
* :mod:`.cdr` -- exact CDR bytes of an rclpy message, and the report's fast field readers.

Nothing here imports rclpy except :func:`.cdr.serialize_message` (so
:meth:`~.writer.BagWriter.write_message`).
"""
