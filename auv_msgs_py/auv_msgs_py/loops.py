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
The control loops of the graph: one registry entry per loop (``../shared/DESIGN.md``).

Each loop names the actuator joint it commands, its controller node, its setpoint and debug
topics, and the settling band every metric (``auv sim``, ``auv report``, tuning, benchmarks) uses
for it. The actuator limits are the vehicle's (``auv_model.params.Remus100Params.joint_limit``).
Nothing else in the project keeps a loop -> joint / node / topic map: import it from here.
"""
from dataclasses import dataclass
import math

from . import frames, topics

__all__ = ['Loop', 'LOOPS', 'REGISTRY', 'LOOP_JOINT', 'JOINT_LOOP', 'JOINT_NODE', 'loop']


@dataclass(frozen=True)
class Loop:
    """One control loop of the contract."""

    name: str                #: 'speed' | 'depth' | 'heading'
    joint: str               #: actuator joint it commands (``frames.JOINT_*``)
    node: str                #: controller node name
    setpoint_topic: str      #: std_msgs/Float64 setpoint topic
    debug_topic: str         #: std_msgs/Float64MultiArray debug topic
    settle_band: float       #: settling band of the metrics [SI unit of the loop]
    angle: bool              #: the controlled value is an angle (errors wrapped to [-pi, pi))
    unit: str                #: unit of setpoint and measurement


#: Loop order of every table and packed array (speed, depth, heading).
LOOPS = topics.LOOPS
REGISTRY = {
    'speed': Loop('speed', frames.JOINT_PROPELLER, 'speed_controller', topics.SETPOINT_SPEED,
                  topics.debug_topic('speed'), 0.02, False, 'm/s'),
    'depth': Loop('depth', frames.JOINT_STERN_PLANE, 'depth_controller', topics.SETPOINT_DEPTH,
                  topics.debug_topic('depth'), 0.05, False, 'm'),
    'heading': Loop('heading', frames.JOINT_RUDDER, 'heading_controller',
                    topics.SETPOINT_HEADING, topics.debug_topic('heading'), math.radians(1.0),
                    True, 'rad'),
}
#: loop -> joint it commands, joint -> loop, joint -> node that commands it.
LOOP_JOINT = {k: v.joint for k, v in REGISTRY.items()}
JOINT_LOOP = {v.joint: k for k, v in REGISTRY.items()}
JOINT_NODE = {v.joint: v.node for v in REGISTRY.values()}


def loop(name):
    """The registry entry of loop ``name`` (ValueError naming the loops otherwise)."""
    try:
        return REGISTRY[name]
    except KeyError:
        raise ValueError(f'unknown loop {name!r}; expected one of {", ".join(LOOPS)}') from None
