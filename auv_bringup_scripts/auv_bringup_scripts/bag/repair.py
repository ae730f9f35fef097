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
:func:`salvage`: every readable message of a truncated or damaged bag into a new, finished file
(``auv bag repair``).
"""
import os

from auv_bringup_scripts.bag.errors import BagReadError, BagWriteError
from auv_bringup_scripts.bag.reader import BagReader
from auv_bringup_scripts.bag.writer import _suffix_problem, BagWriter

__all__ = ['salvage']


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
        with BagWriter(tmp, overwrite=True, chunk_flush_s=1e9,
                       final_name=os.path.basename(dst)) as w:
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
