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
Event trace of the plant node, for measurements done outside it (benchmarks).

With the ``trace_dir`` parameter set, the plant node appends one text line per event to
``<trace_dir>/<node name>.trace`` (the fully qualified name with ``/`` -> ``.``, e.g.
``auv1.plant.trace``), with the system-wide monotonic clock (``CLOCK_MONOTONIC``, the clock of
``time.monotonic_ns()`` in every process of the machine):

* ``s STAMP_NS MONO_NS`` -- a state was published (``odom``, ``odom/ground_truth``,
  ``actuators/state``) with header stamp ``STAMP_NS``;
* ``c STAMP_NS MONO_NS`` -- a valid ``actuators/cmd`` answering the state ``STAMP_NS`` arrived.

The node only writes (buffered; flushed at each diagnostics period and at shutdown): statistics,
warm-up cut-off and matching are computed by the reader after the run (:func:`read_trace`,
:func:`loop_latencies`), so the measured process does no sorting and holds no sample history.
Pure Python, no rclpy.
"""
import os

__all__ = ['TraceWriter', 'trace_path', 'read_trace', 'loop_latencies', 'states_in',
           'latency_summary_ms']


def trace_path(trace_dir, node_name):
    """File of node ``node_name`` (e.g. ``/auv1/plant``) in ``trace_dir``."""
    return os.path.join(trace_dir, node_name.strip('/').replace('/', '.') + '.trace')


class TraceWriter:
    """Append-only writer of the plant's events (see the module docstring)."""

    def __init__(self, path):
        self._f = open(path, 'a', buffering=1 << 16)  # a respawned plant appends
        self.path = path

    def state(self, stamp_ns, mono_ns):
        self._f.write(f's {stamp_ns} {mono_ns}\n')

    def command(self, stamp_ns, mono_ns):
        self._f.write(f'c {stamp_ns} {mono_ns}\n')

    def flush(self):
        self._f.flush()

    def close(self):
        if not self._f.closed:
            self._f.close()


def read_trace(path):
    """
    (states, commands) of a trace file: ``states`` = [(stamp_ns, mono_ns)] in publish order,
    ``commands`` = [(stamp_ns, mono_ns)] in arrival order. A torn last line is ignored.
    """
    states, commands = [], []
    with open(path) as f:
        for line in f:
            parts = line.split()
            if len(parts) != 3 or parts[0] not in ('s', 'c'):
                continue
            try:
                item = (int(parts[1]), int(parts[2]))
            except ValueError:
                continue
            (states if parts[0] == 's' else commands).append(item)
    return states, commands


def states_in(states, t0_ns, t1_ns):
    """The states published in the monotonic window ``[t0_ns, t1_ns]``."""
    return [s for s in states if t0_ns <= s[1] <= t1_ns]


def loop_latencies(states, commands, t0_ns, t1_ns):
    """
    Loop latency [s] of every command answering a state published in ``[t0_ns, t1_ns]``:
    command arrival minus the publish time of the state whose stamp it carries (what the plant
    itself measures for its diagnostics).
    """
    sent = dict(states_in(states, t0_ns, t1_ns))
    return [(mono - sent[stamp]) * 1e-9 for stamp, mono in commands if stamp in sent]


def latency_summary_ms(latencies_s):
    """
    ``{median, p99, samples}`` in ms of latencies given in s (None when there are none); the
    statistics the plant's diagnostics report and the benchmarks compute from the trace.
    """
    lat = sorted(latencies_s)
    if not lat:
        return {'median': None, 'p99': None, 'samples': 0}
    return {'median': 1e3 * lat[len(lat) // 2],
            'p99': 1e3 * lat[min(len(lat) - 1, int(0.99 * len(lat)))], 'samples': len(lat)}
