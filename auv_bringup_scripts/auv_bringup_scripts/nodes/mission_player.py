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
``mission_player`` node: runs a mission file (see :mod:`auv_bringup_scripts.mission`).

Publishes the mission's setpoints on ``setpoint/{depth,speed,heading}`` (std_msgs/Float64, the
contract's transient-local SETPOINT QoS) through :mod:`auv_bringup_scripts.setpoint_link`, the
confirmed path of ``auv setpoint``: every setpoint must be confirmed by its controller
(``<ns>/<loop>_controller`` on ``<loop>_controller/active_setpoint``) within ``--confirm-timeout``,
or the mission fails naming the step, the value and what is missing (no such controller, a
refusal with its reason, no answer). It reads ``odom`` for the "wait until reached" steps and logs
each step as it starts and ends. With ``--exit-when-done`` it exits when the mission finishes (exit
0: every step done and every setpoint confirmed) or fails (exit 1), which ends ``auv bringup
--exit-when-done``; without it, it keeps the last setpoints latched until stopped::

    mission_player demo.yaml --exit-when-done --ros-args -r __ns:=/auv1

A ``plant:`` step sets run-time parameters of ``<ns>/plant`` (the current, the sensor noise)
through its SetParametersAtomically service (:class:`PlantLink`): the plant must accept them
within ``--confirm-timeout``, or the mission fails naming the step, the values and the plant's
reason (or that there is no such plant / no answer).

The mission clock is the node's clock (sim time when ``use_sim_time`` is true), starting when the
first odom arrives, so a mission does not run ahead of a plant that is still starting.
"""
import argparse
import sys

from auv_bringup_scripts.argtypes import doc_summary, positive_float
from auv_bringup_scripts.mission import load_mission, measured_value, MissionError, \
    MissionRunner, show_plant, show_value
from auv_bringup_scripts.setpoint_link import SetpointLinks
from auv_msgs_py import qos, topics, transport
from auv_msgs_py.convert import parse_odometry
from auv_msgs_py.nodes import shell
from auv_msgs_py.validate import ValidationError

import rclpy
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node
from rclpy.utilities import remove_ros_args

#: Default seconds for a controller to confirm a mission setpoint (from the publish, or from the
#: controller's appearance on the graph if it starts later than the mission).
CONFIRM_TIMEOUT = 10.0


class PlantLink:
    """
    Run-time parameter changes of ``<ns>/plant``, one at a time, each confirmed by the node.

    :meth:`send` queues ``(step label, {name: value})``; :meth:`poll` (every tick) sends the head
    of the queue once the plant's parameter services are up and returns the finished changes as
    ``(label, values, ok, text)``: accepted, refused with the node's reason, or failed after
    ``timeout`` s without a plant service or without an answer.
    """

    def __init__(self, node, timeout):
        from rclpy.parameter_client import AsyncParameterClient
        ns = node.get_namespace().strip('/')
        self.name = f'/{ns}/plant' if ns else '/plant'
        self.client = AsyncParameterClient(node, self.name)
        self.timeout = timeout
        self.queue = []            # [(label, values)]
        self._future = None
        self._since = None         # monotonic time the head of the queue started waiting

    @property
    def pending(self):
        return bool(self.queue)

    def send(self, label, values):
        self.queue.append((label, dict(values)))

    def poll(self):
        import time
        from rclpy.parameter import Parameter
        if not self.queue:
            return []
        label, values = self.queue[0]
        now = time.monotonic()
        if self._since is None:
            self._since = now
        if self._future is None:
            if self.client.services_are_ready():
                self._future = self.client.set_parameters_atomically(
                    [Parameter(k, value=v) for k, v in values.items()])
                self._since = now
            elif now - self._since >= self.timeout:
                return [self._finish(False, f'no {self.name} parameter service within '
                                            f'{self.timeout:g} s (is the plant running in this '
                                            'ROS domain and namespace?)')]
            return []
        if self._future.done():
            result = self._future.result().result
            if result.successful:
                return [self._finish(True, f'accepted by {self.name}')]
            return [self._finish(False, f'refused by {self.name}: '
                                        f'{result.reason or "no reason given"}')]
        if now - self._since >= self.timeout:
            return [self._finish(False, f'{self.name} did not answer within {self.timeout:g} s')]
        return []

    def _finish(self, ok, text):
        label, values = self.queue.pop(0)
        self._future, self._since = None, None
        return label, values, ok, text


class MissionPlayer(Node):
    """
    Feeds odom and the clock to a :class:`MissionRunner`, sends what it returns and follows
    the controllers' confirmations.
    """

    def __init__(self, mission, exit_when_done=False, period=0.1,
                 confirm_timeout=CONFIRM_TIMEOUT, **node_kwargs):
        super().__init__('mission_player', **node_kwargs)
        from nav_msgs.msg import Odometry
        self.runner = MissionRunner(mission)
        self.exit_when_done = exit_when_done
        self.confirm_timeout = confirm_timeout
        self.links = SetpointLinks(self, topics.SETPOINT_TOPICS, show_value)
        self.pending = {}  # kind -> the step that set the value awaiting confirmation
        self.plant = PlantLink(self, confirm_timeout)
        self.create_subscription(Odometry, topics.ODOM, self._on_odom,
                                 shell.to_qos_profile(qos.STATE))
        self.measured = {}
        self.t0 = None
        self.finished = None  # None while running, else the exit code
        self.create_timer(period, self._tick)
        self.get_logger().info(f'mission {mission.name!r}: {len(mission.steps)} steps; '
                               'starting at the first odom')

    def _on_odom(self, msg):
        try:
            state = parse_odometry(msg)
        except ValidationError as e:
            self.get_logger().warn(f'ignoring invalid odom: {e}', throttle_duration_sec=5.0)
            return
        for kind in topics.SETPOINT_TOPICS:
            self.measured[kind] = measured_value(kind, state)
        if self.t0 is None and self.get_clock().now().nanoseconds:
            # the first odom on a started clock: with sim time, odom can match before /clock,
            # and a clock read as 0 then would run the mission ahead by the simulation's time
            self.t0 = self.get_clock().now()
            self.get_logger().info(f'mission {self.runner.mission.name!r} started at '
                                   f'{self.t0.nanoseconds * 1e-9:.3f} s (node clock) by the first '
                                   'odom; step times are counted from it')

    def _tick(self):
        if self.t0 is None or self.finished is not None:
            return
        t = (self.get_clock().now() - self.t0).nanoseconds * 1e-9
        for kind, value in self.runner.update(t, self.measured):
            self.links[kind].send(value)
            self.pending[kind] = self.runner.set_by[kind]
        for label, values in self.runner.pop_plant_changes():
            self.plant.send(label, values)
        self._check_confirmations(t)
        for line in self.runner.pop_events():
            if self.runner.status == 'failed' and 'failed' in line:
                self.get_logger().error(line)
            else:
                self.get_logger().info(line)
        # done means every step ran and every setpoint and plant change was confirmed
        if self.runner.status == 'failed' or (self.runner.status == 'done' and not self.pending
                                              and not self.plant.pending):
            self.finished = 0 if self.runner.status == 'done' else 1

    def _check_confirmations(self, t):
        for kind, step in list(self.pending.items()):
            link = self.links[kind]
            outcome = link.outcome(self.confirm_timeout)
            if outcome.state == 'pending':
                continue
            del self.pending[kind]
            what = f'{kind} {show_value(kind, link.value)}'
            if outcome.state == 'confirmed':
                self.get_logger().info(f'{step}: {what} {outcome.text}')
            else:
                self.runner.fail(t, f'{step}: {what} not applied: {outcome.text}')
        for step, values, ok, text in self.plant.poll():
            what = f'plant {show_plant(values)}'
            if ok:
                self.get_logger().info(f'{step}: {what} {text}')
            else:
                self.runner.fail(t, f'{step}: {what} not applied: {text}')


def main(args=None):
    argv = list(sys.argv if args is None else args)
    parser = argparse.ArgumentParser(prog='mission_player', description=doc_summary(__doc__))
    parser.add_argument('mission', help='mission YAML file')
    parser.add_argument('--exit-when-done', action='store_true',
                        help='exit when the mission ends (0 done, 1 failed)')
    parser.add_argument('--confirm-timeout', type=positive_float, default=CONFIRM_TIMEOUT,
                        metavar='S', help='seconds for a controller to confirm a setpoint (and '
                        'for the plant to accept a plant: step) before the mission fails '
                        f'(default {CONFIRM_TIMEOUT:g})')
    opts = parser.parse_args(remove_ros_args(argv)[1:])
    try:
        mission = load_mission(opts.mission)
    except MissionError as e:
        print(f'mission_player: error:\n{e}', file=sys.stderr)
        return 2
    transport.use_loopback()  # before the participant (auv_msgs_py.transport)
    rclpy.init(args=argv)
    node = None
    code = 0
    try:
        node = MissionPlayer(mission, exit_when_done=opts.exit_when_done,
                             confirm_timeout=opts.confirm_timeout)
        while rclpy.ok():
            rclpy.spin_once(node, timeout_sec=0.1)
            if node.finished is not None and opts.exit_when_done:
                code = node.finished  # the controllers confirmed the last setpoints already
                break
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
    return code


if __name__ == '__main__':
    sys.exit(main())
