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
The plant's shell logic, without ROS: fixed publish period, command merging, timeouts.

:class:`PlantRuntime` is what the ``plant`` node and the headless simulator ``auv sim`` both run,
so a lockstep ROS run and ``auv sim`` execute the same arithmetic in the same order:

1. state ``k`` is published with stamp ``k * period_ns`` (integer nanoseconds, so stamps never
   drift by floating-point accumulation);
2. commands arrive per joint (``stern_plane``, ``rudder``, ``propeller``) and are *merged by name*
   into the held command; out-of-range values are saturated to the actuator limits and counted;
3. :meth:`PlantRuntime.advance` holds the merged command constant (zero-order hold) over one
   publish period, integrating ``period / dt`` fixed RK4 steps of the plant core.

A joint whose last command is older than ``cmd_timeout`` goes to neutral -- fins at 0 rad, shaft
speed 0 rad/s -- so a dead controller leaves a buoyant vehicle that surfaces, the REMUS failsafe
(Prestero 2001, Sec. 2: the vehicle is ballasted positively buoyant).
"""
from dataclasses import dataclass, field
import math

from auv_model.state import ActuatorCommand
from auv_msgs_py.frames import ALL_JOINTS, JOINT_PROPELLER, JOINT_RUDDER, JOINT_STERN_PLANE

__all__ = ['PlantRuntime', 'CommandReport', 'RealTimePace', 'periods_due']


@dataclass
class CommandReport:
    """What happened to one incoming command message."""

    accepted: dict = field(default_factory=dict)   # joint -> value actually held
    saturated: dict = field(default_factory=dict)  # joint -> (requested, held)


class PlantRuntime:
    """
    Publish-period stepping of a :class:`auv_model.plant.Plant` with held, timed-out commands.

    Parameters
    ----------
    plant : auv_model.plant.Plant
        The physics core (its ``dt`` is the integration step).
    publish_period_ns : int
        Period between two published states [ns]; must be a whole multiple of the plant's dt.
    cmd_timeout : float
        Age [s] after which a joint's command is replaced by neutral. ``<= 0`` disables it.

    """

    def __init__(self, plant, publish_period_ns, cmd_timeout):
        dt_ns = round(plant.dt * 1e9)
        if publish_period_ns <= 0 or publish_period_ns % dt_ns:
            raise ValueError(f'publish period {publish_period_ns} ns must be a positive multiple '
                             f'of the integration step dt = {dt_ns} ns')
        if not math.isfinite(cmd_timeout):
            raise ValueError(f'cmd_timeout must be finite, got {cmd_timeout}')
        self.plant = plant
        self.period_ns = int(publish_period_ns)
        self.substeps = self.period_ns // dt_ns
        self.cmd_timeout = float(cmd_timeout)
        p = plant.params
        self.limits = {j: (-p.joint_limit(j), p.joint_limit(j)) for j in ALL_JOINTS}
        self.k = 0
        self.held = dict.fromkeys(ALL_JOINTS, 0.0)
        self.received_at = dict.fromkeys(ALL_JOINTS, -math.inf)
        self.saturation_count = dict.fromkeys(ALL_JOINTS, 0)
        self.timed_out = set()
        self.answered_ns = dict.fromkeys(ALL_JOINTS)  # stamp the last command answered

    @property
    def stamp_ns(self):
        """Stamp of the current state, ``k * period`` [ns] since the start."""
        return self.k * self.period_ns

    @property
    def t(self):
        """Simulation time of the current state [s]."""
        return self.stamp_ns * 1e-9

    def command(self, values, now):
        """Merge a command ``{joint: value}`` received at time ``now`` [s]; saturate and report."""
        report = CommandReport()
        for joint, value in values.items():
            if joint not in self.limits:
                raise ValueError(f'unknown joint {joint!r}; expected one of '
                                 f'{", ".join(ALL_JOINTS)}')
            value = float(value)
            if not math.isfinite(value):
                raise ValueError(f'{joint}: {value} is not finite')
            low, high = self.limits[joint]
            held = min(max(value, low), high)
            if held != value:
                report.saturated[joint] = (value, held)
                self.saturation_count[joint] += 1
            self.held[joint] = held
            self.received_at[joint] = now
            report.accepted[joint] = held
        return report

    def note_answer(self, joints, stamp_ns):
        """Record that a command for ``joints`` answered the state stamped ``stamp_ns``."""
        for joint in joints:
            if joint in self.answered_ns:
                prev = self.answered_ns[joint]
                self.answered_ns[joint] = stamp_ns if prev is None else max(prev, stamp_ns)

    def lagging(self, joints, max_lead_ns):
        """
        Joints (of ``joints``) whose controller has answered before but whose last answer is
        more than ``max_lead_ns`` behind the current state: stepping on would outrun it.
        """
        return {j for j in joints if self.answered_ns.get(j) is not None
                and self.stamp_ns - self.answered_ns[j] > max_lead_ns}

    def effective_command(self, now):
        """The command applied over the next period: held values, stale joints at neutral."""
        self.timed_out = set()
        values = dict(self.held)
        if self.cmd_timeout > 0:
            for joint in ALL_JOINTS:
                if now - self.received_at[joint] > self.cmd_timeout:
                    values[joint] = 0.0
                    self.timed_out.add(joint)
        return ActuatorCommand(stern_plane=values[JOINT_STERN_PLANE], rudder=values[JOINT_RUDDER],
                               propeller=values[JOINT_PROPELLER])

    def advance(self, now):
        """Integrate one publish period with the command effective at ``now`` [s]."""
        cmd = self.effective_command(now)
        for _ in range(self.substeps):
            self.plant.step(cmd)
        self.k += 1
        return cmd


class RealTimePace:
    """
    How many publish periods a real-time plant integrates at each timer tick.

    In real time the stamps are the wall clock, so the model must keep its pace: ``k`` periods
    done at ``now`` [s, monotonic] since the base owe :func:`periods_due` periods. A stall longer
    than ``max_catch_up_s`` is not integrated at once: the rest is skipped (the base moves on by
    it) and counted. ``caught_up`` counts the periods integrated beyond one per tick and
    ``skipped_s`` the model time skipped [s], for the node's ``/diagnostics``.
    """

    def __init__(self, period_s, now, k, max_catch_up_s=1.0):
        if not (math.isfinite(period_s) and period_s > 0):
            raise ValueError(f'period must be a positive number of seconds, got {period_s}')
        self.period_s = float(period_s)
        self.max_catch_up_s = float(max_catch_up_s)
        self.limit = max(1, round(self.max_catch_up_s / self.period_s))
        self.base = (float(now), int(k))
        self.caught_up = 0
        self.skipped_s = 0.0

    def due(self, now, k):
        """``(periods to integrate now, model time skipped by this tick [s])`` at ``now``."""
        base_now, base_k = self.base
        n, skipped = periods_due(now - base_now, k - base_k, self.period_s, self.limit)
        if skipped:
            self.base = (base_now + skipped * self.period_s, base_k)
            self.skipped_s += skipped * self.period_s
        self.caught_up += n - 1
        return n, skipped * self.period_s


def periods_due(elapsed_s, done, period_s, limit):
    """
    ``(to integrate now, skipped)`` periods for a real-time plant: ``done`` periods have been
    integrated in the ``elapsed_s`` wall seconds since the base, so the model keeps pace with
    the wall clock its stamps come from. A timer tick that comes late (a busy machine skips timer
    periods; rcl does not call a timer twice) owes the periods it missed: at least 1, at most
    ``limit``; the rest of a longer stall is ``skipped`` (not integrated, reported).
    """
    due = int(math.floor(elapsed_s / period_s + 0.5)) - done
    return max(1, min(due, limit)), max(0, due - limit)
