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
Topic names of the auv-adrc graph (``../shared/DESIGN.md``, "Topics").

Vehicle topics are *relative* names, so a namespace such as ``/auv1``
(``--ros-args -r __ns:=/auv1``) isolates a whole vehicle. ``/clock`` and ``/diagnostics`` are
absolute, as in every ROS 2 system. Nothing else in the project spells a topic name: import it from
here.
"""
__all__ = [
    'ODOM', 'ODOM_GROUND_TRUTH', 'ODOM_ENU', 'ACTUATORS_CMD', 'ACTUATORS_STATE', 'SETPOINT_DEPTH',
    'SETPOINT_SPEED', 'SETPOINT_HEADING', 'SETPOINT_TOPICS', 'CLOCK', 'DIAGNOSTICS', 'TF',
    'LOOPS', 'debug_topic', 'active_setpoint_topic', 'controller_node', 'TOPIC_TYPES',
    'vehicle_topics',
]

#: nav_msgs/msg/Odometry, measured state (with the sensor-noise model), published by the plant.
ODOM = 'odom'
#: nav_msgs/msg/Odometry, noise-free state, for evaluation only.
ODOM_GROUND_TRUTH = 'odom/ground_truth'
#: nav_msgs/msg/Odometry, ``odom`` seen in REP-103 frames (``world_enu`` / ``<ns>/base_link``,
#: FLU), for ENU tools; published only with the plant's ``publish_enu`` parameter.
ODOM_ENU = 'odom/enu'
#: sensor_msgs/msg/JointState, each controller publishes its own joint.
ACTUATORS_CMD = 'actuators/cmd'
#: sensor_msgs/msg/JointState, actual fin angles and shaft speed after actuator dynamics.
ACTUATORS_STATE = 'actuators/state'
#: std_msgs/msg/Float64 setpoints: depth [m, positive down], surge speed [m/s], heading [rad, NED].
SETPOINT_DEPTH = 'setpoint/depth'
SETPOINT_SPEED = 'setpoint/speed'
SETPOINT_HEADING = 'setpoint/heading'
SETPOINT_TOPICS = {'depth': SETPOINT_DEPTH, 'speed': SETPOINT_SPEED, 'heading': SETPOINT_HEADING}
#: rosgraph_msgs/msg/Clock (sim time, published by the plant).
CLOCK = '/clock'
#: diagnostic_msgs/msg/DiagnosticArray (every node).
DIAGNOSTICS = '/diagnostics'
#: tf2_msgs/msg/TFMessage: world_ned -> <ns>/base_link_frd of every plant, when tf2_msgs is
#: installed (``make tf2``; the PyPI wheels lack it). Not in :data:`TOPIC_TYPES`: optional.
TF = '/tf'

#: The three control loops; each has a ``<loop>_controller`` node.
LOOPS = ('speed', 'depth', 'heading')


def debug_topic(loop):
    """``<loop>_controller/debug`` (std_msgs/msg/Float64MultiArray) of one loop."""
    if loop not in LOOPS:
        raise ValueError(f'unknown loop {loop!r}; expected one of {", ".join(LOOPS)}')
    return f'{loop}_controller/debug'


def active_setpoint_topic(loop):
    """
    ``<loop>_controller/active_setpoint`` (std_msgs/msg/Float64, SI as ``setpoint/<loop>``):
    the setpoint the loop's controller applies, published by that controller on every accepted
    change (latched). ``auv setpoint`` and the mission player succeed only when it reports their
    value.
    """
    if loop not in LOOPS:
        raise ValueError(f'unknown loop {loop!r}; expected one of {", ".join(LOOPS)}')
    return f'{loop}_controller/active_setpoint'


def controller_node(loop, namespace=''):
    """
    Fully qualified name of the controller node of ``loop`` in ``namespace``
    (``/auv1/speed_controller``; ``/speed_controller`` in the root namespace).
    """
    if loop not in LOOPS:
        raise ValueError(f'unknown loop {loop!r}; expected one of {", ".join(LOOPS)}')
    ns = namespace.strip('/')
    return f'/{ns}/{loop}_controller' if ns else f'/{loop}_controller'


#: ROS type of every topic (``pkg/msg/Type``), used by the recorder, bag tools and tests.
TOPIC_TYPES = {
    ODOM: 'nav_msgs/msg/Odometry',
    ODOM_GROUND_TRUTH: 'nav_msgs/msg/Odometry',
    ODOM_ENU: 'nav_msgs/msg/Odometry',
    ACTUATORS_CMD: 'sensor_msgs/msg/JointState',
    ACTUATORS_STATE: 'sensor_msgs/msg/JointState',
    SETPOINT_DEPTH: 'std_msgs/msg/Float64',
    SETPOINT_SPEED: 'std_msgs/msg/Float64',
    SETPOINT_HEADING: 'std_msgs/msg/Float64',
    **{debug_topic(loop): 'std_msgs/msg/Float64MultiArray' for loop in LOOPS},
    **{active_setpoint_topic(loop): 'std_msgs/msg/Float64' for loop in LOOPS},
    CLOCK: 'rosgraph_msgs/msg/Clock',
    DIAGNOSTICS: 'diagnostic_msgs/msg/DiagnosticArray',
}


def vehicle_topics(namespace=''):
    """Fully qualified names of every topic of one vehicle in ``namespace`` (e.g. ``/auv1``)."""
    ns = namespace.rstrip('/')
    if ns and not ns.startswith('/'):
        ns = '/' + ns
    return {name: (name if name.startswith('/') else f'{ns}/{name}') for name in TOPIC_TYPES}
