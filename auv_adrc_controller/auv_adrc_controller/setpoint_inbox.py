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
The setpoint side of a controller node as pure logic (no rclpy): duplicates, changes, logging.

A controller subscribes to ``setpoint/<loop>`` twice (``loop_base``): transient-local, so a
controller that starts late gets the last setpoint of the project's tools, and volatile, because
ros2cli's ``ros2 topic pub`` offers a volatile profile that a transient-local subscription does not
match. A transient-local publisher matches both subscriptions, so its every sample arrives twice.
:class:`SetpointInbox` drops the second copy by the sample's identity, ``(source timestamp,
publication sequence number)`` from the DDS sample info, before anything else looks at it: one
log line, one refusal, one change per sample.

Each subscription delivers in publication order and both keep the same number of samples, so the
*first* copy of every sample normally comes in publication order too, whichever subscription it
arrives on. Should one subscription lack a sample the other has (a sample lost on one path and
overwritten in the publisher's history before the repair), its older copy could arrive after a
newer sample of the same publisher; such a sample -- older than the newest one handled by both
source timestamp and sequence number, and published less than ``stale_window`` before it -- is
dropped too, so the last value of a ramp cannot be replaced by the one before it. (Samples of
two different publishers within that window are ordered by source timestamp, as DDS's
BY_SOURCE_TIMESTAMP destination order would.)

A setpoint is state, not an event: a sample carrying the active value changes nothing and is not
logged again (``ros2 topic pub`` repeats its message every second by default).

Logging: an isolated change is logged at INFO; a change that follows the previous one by less
than ``burst_gap`` (a ``--ramp`` at 10 Hz, a mission setting values in quick succession) is logged
at DEBUG, and when the changes stop for ``burst_gap`` one INFO line gives the final value with the
number of changes, so a ramp logs two INFO lines instead of ten a second.
"""
import collections

__all__ = ['SetpointInbox']


class SetpointInbox:
    """Duplicate filter, active value and log-rate decisions of one loop's setpoints."""

    def __init__(self, kind, memory=64, burst_gap=0.5, stale_window=1.0):
        self.kind = kind
        self.stale_window_ns = int(stale_window * 1e9)
        self._newest = None      # (source timestamp, sequence number) of the newest sample
        self.burst_gap = float(burst_gap)
        self.active = None
        self._seen = set()
        self._order = collections.deque()
        self._memory = int(memory)
        self._last_change = None
        self._burst = None       # [first value of the burst, number of changes, start time]

    def admit(self, source_ns, seq):
        """
        True if the sample with DDS source timestamp ``source_ns`` and publication sequence
        number ``seq`` is to be handled; False for the copy of one already handled or a stale one.
        """
        key = (source_ns, seq)
        if key in self._seen:
            return False
        self._seen.add(key)
        self._order.append(key)
        if len(self._order) > self._memory:
            self._seen.discard(self._order.popleft())
        newest = self._newest
        if newest is not None and seq is not None and newest[1] is not None \
                and source_ns < newest[0] and seq < newest[1] \
                and newest[0] - source_ns < self.stale_window_ns:
            return False
        if newest is None or source_ns >= newest[0]:
            self._newest = key
        return True

    def apply(self, value, now):
        """
        Make ``value`` (validated, SI) active at ``now`` [s, steady clock].

        Returns ``(changed, lines)``: ``changed`` is False when ``value`` is already active
        (nothing to do, nothing to log); ``lines`` are the ``(level, text)`` to log, ``level``
        ``'info'`` or ``'debug'``.
        """
        value = float(value)
        if self.active is not None and value == self.active:
            return False, []
        rapid = self._last_change is not None and now - self._last_change < self.burst_gap
        lines = [] if rapid else [('info', t) for t in [self._close_burst()] if t]
        self.active = value
        self._last_change = now
        text = f'new {self.kind} setpoint {value:g}'
        if rapid and self._burst is not None:
            self._burst[1] += 1
            return True, lines + [('debug', text)]
        self._burst = [value, 1, now]
        return True, lines + [('info', text)]

    def summary(self, now):
        """The INFO line that closes a burst of rapid changes once they stopped, else None."""
        if self._burst is None or now - self._last_change < self.burst_gap:
            return None
        return self._close_burst()

    def _close_burst(self):
        if self._burst is None:
            return None
        first, n, t0 = self._burst
        self._burst = None
        if n < 2:
            return None
        return (f'new {self.kind} setpoint {self.active:g} (last of {n} changes in '
                f'{self._last_change - t0:.1f} s from {first:g}; the intermediate ones at DEBUG)')
