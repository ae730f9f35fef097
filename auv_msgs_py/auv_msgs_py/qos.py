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
QoS profiles of the auv-adrc graph, decided in one place (like ros2topic's short keys).

* state and commands (``odom``, ``actuators/*``): reliable, volatile, keep last 10 -- a controller
  wants the newest state, a short queue bounds latency;
* setpoints (``setpoint/*``): reliable, **transient local**, keep last 1 -- a controller that
  starts late still receives the last setpoint (a latched topic in ROS 1 terms). The controllers
  subscribe twice, :data:`SETPOINT_SUBSCRIPTIONS`: transient local, and volatile (reliable,
  volatile, keep last 10 is ros2cli's ``default`` preset, what ``ros2 topic pub`` offers), because
  a transient-local subscription does not match a volatile publisher;
* active setpoints (``<loop>_controller/active_setpoint``): reliable, transient local, keep last 1
  -- whoever subscribes, at any time, gets what the controller applies now;
* debug and diagnostics: reliable, volatile, keep last 10;
* ``/clock``: best effort, keep last 1, as rclpy's own ``ClockQoS``.

Profiles are plain data (:class:`QosSpec`) so pure code and the MCAP writer can use them without
rclpy; :func:`auv_msgs_py.nodes.shell.to_qos_profile` makes the rclpy object,
:func:`rosbag2_qos_yaml` the text rosbag2 stores in a channel's ``offered_qos_profiles`` metadata.
"""
from dataclasses import dataclass

from auv_msgs_py import topics

__all__ = ['QosSpec', 'STATE', 'COMMAND', 'SETPOINT', 'SETPOINT_SUBSCRIPTIONS', 'ACTIVE_SETPOINT',
           'DEBUG', 'DIAGNOSTICS', 'CLOCK', 'TF', 'qos_for_topic', 'rosbag2_qos_yaml']


@dataclass(frozen=True)
class QosSpec:
    """
    A QoS profile as data. ``reliability``: reliable|best_effort; ``durability``:
    volatile|transient_local; history is always keep-last ``depth``.
    """

    reliability: str
    durability: str
    depth: int

    def __post_init__(self):
        if self.reliability not in ('reliable', 'best_effort'):
            raise ValueError('reliability must be reliable or best_effort, got '
                             f'{self.reliability!r}')
        if self.durability not in ('volatile', 'transient_local'):
            raise ValueError('durability must be volatile or transient_local, got '
                             f'{self.durability!r}')
        if not isinstance(self.depth, int) or self.depth < 1:
            raise ValueError(f'depth must be an integer >= 1, got {self.depth!r}')


STATE = QosSpec('reliable', 'volatile', 10)
COMMAND = QosSpec('reliable', 'volatile', 10)
SETPOINT = QosSpec('reliable', 'transient_local', 1)
#: The controllers' two setpoint subscriptions: transient local (the project's latched publishers,
#: late joiners) and volatile (``ros2 topic pub``). Both keep the same 10 samples, so a sample that
#: reaches both is in both queues in the same order (see auv_adrc_controller.setpoint_inbox).
SETPOINT_SUBSCRIPTIONS = (QosSpec('reliable', 'transient_local', 10),
                          QosSpec('reliable', 'volatile', 10))
ACTIVE_SETPOINT = QosSpec('reliable', 'transient_local', 1)
DEBUG = QosSpec('reliable', 'volatile', 10)
DIAGNOSTICS = QosSpec('reliable', 'volatile', 10)
CLOCK = QosSpec('best_effort', 'volatile', 1)
#: ``/tf``: as tf2_ros' TransformBroadcaster (reliable, volatile, keep last 100).
TF = QosSpec('reliable', 'volatile', 100)

_BY_TOPIC = {
    topics.ODOM: STATE, topics.ODOM_GROUND_TRUTH: STATE, topics.ODOM_ENU: STATE,
    topics.ACTUATORS_CMD: COMMAND, topics.ACTUATORS_STATE: STATE,
    topics.SETPOINT_DEPTH: SETPOINT, topics.SETPOINT_SPEED: SETPOINT,
    topics.SETPOINT_HEADING: SETPOINT,
    topics.CLOCK: CLOCK, topics.DIAGNOSTICS: DIAGNOSTICS,
    **{topics.debug_topic(loop): DEBUG for loop in topics.LOOPS},
    **{topics.active_setpoint_topic(loop): ACTIVE_SETPOINT for loop in topics.LOOPS},
}


def qos_for_topic(name):
    """The profile of a contract topic, given its relative or namespaced name."""
    if name in _BY_TOPIC:
        return _BY_TOPIC[name]
    for rel, spec in _BY_TOPIC.items():
        if not rel.startswith('/') and name.endswith('/' + rel):
            return spec
    raise KeyError(f'{name!r} is not a topic of the auv-adrc contract')


def rosbag2_qos_yaml(specs):
    """
    YAML list of offered QoS profiles in rosbag2's (Jazzy, metadata version 9) layout.

    One entry per publisher, the ten keys in rosbag2's order, enums as the strings of rmw's
    ``rmw_qos_*_policy_to_str``; unset deadline/lifespan/lease are RMW_DURATION_INFINITE
    (see ``reference/mcap_ros2_conventions.md`` Section 2). An empty list gives ``""``, which
    rosbag2 and rosbags read as "no profiles".
    """
    inf = '    sec: 9223372036\n    nsec: 854775807\n'
    out = []
    for s in specs:
        out.append(
            f'- history: keep_last\n  depth: {s.depth}\n  reliability: {s.reliability}\n'
            f'  durability: {s.durability}\n  deadline:\n{inf}  lifespan:\n{inf}'
            f'  liveliness: automatic\n  liveliness_lease_duration:\n{inf}'
            '  avoid_ros_namespace_conventions: false\n')
    return ''.join(out)
