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
``auv setpoint depth|speed|heading VALUE``: publish a validated setpoint and confirm it.

The message is what ``ros2 topic pub setpoint/depth std_msgs/msg/Float64 "{data: 10.0}"`` sends: a
``std_msgs/Float64`` in SI units (heading: degrees on the command line, radians on the topic), here
with the contract's SETPOINT QoS (reliable, transient local, depth 1), so a controller whose
subscription matches while this command still runs receives it too. Values are validated by the
argparse ``type=`` functions, so a bad value exits 2 before any node exists.

The command succeeds (exit 0) only when the targeted controller, ``<ns>/<kind>_controller``,
reports the new value on ``<kind>_controller/active_setpoint`` within ``--confirm-timeout``
(:mod:`auv_bringup_scripts.setpoint_link`, shared with the mission player); otherwise it exits 1
and names what is missing: no such controller in the domain, a refusal with the controller's
reason, or a controller that is up but did not confirm. Other subscribers (a recorder) count for
nothing.
"""
import argparse
import math
import sys
import time

from auv_bringup_scripts.argtypes import nonnegative_float, positive_float
from auv_bringup_scripts.mission import DEFAULT_TOL, measured_value, setpoint_error
from auv_msgs_py import qos, topics
from auv_msgs_py.nodes import shell
from auv_msgs_py.validate import SETPOINT_UNITS, validate_setpoint, ValidationError

DESCRIPTION = ('Publish a depth, speed or heading setpoint (like ros2 topic pub, validated) and '
               'wait until the controller confirms it.')
EPILOG = """examples:
  auv setpoint depth 10                      # m, positive down
  auv setpoint speed 1.5 --ns /auv1          # m/s
  auv setpoint heading 90 --wait --tol 3     # degrees on the command line, radians on the topic
  auv setpoint depth 15 --ramp 0.5 --wait    # ramp at 0.5 m/s from the current depth, then wait"""

KINDS = ('depth', 'speed', 'heading')
#: Seconds without odom after which --wait and --ramp give up: the plant is not running.
ODOM_TIMEOUT = 5.0
#: Units as typed on the command line.
CLI_UNITS = {'depth': 'm', 'speed': 'm/s', 'heading': 'deg'}


def setpoint_value(kind):
    """The argparse ``type=`` for VALUE of ``kind``: the SI value, or exit 2 with the reason."""
    def parse(text):
        try:
            x = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f'{text!r} is not a number') from None
        if kind == 'heading':
            if not math.isfinite(x):
                raise argparse.ArgumentTypeError(f'setpoint/heading: {x!r} is not finite')
            x = math.radians(x)
        try:
            return validate_setpoint(kind, x)
        except ValidationError as e:
            if kind == 'heading':
                raise argparse.ArgumentTypeError(
                    f'heading {text} deg is outside [-360, 360] deg') from None
            raise argparse.ArgumentTypeError(str(e)) from None
    parse.__name__ = f'{kind} setpoint'
    return parse


def namespace(text):
    """The argparse ``type=`` of a ROS namespace such as ``/auv1``; '' or '/' is the root."""
    import re
    ns = text.strip()
    if ns and not ns.startswith('/'):
        ns = '/' + ns
    if not re.match(r'^(/[A-Za-z][A-Za-z0-9_]*)*/?$', ns):
        raise argparse.ArgumentTypeError(f'{text!r} is not a ROS namespace such as /auv1')
    return ns.rstrip('/') or '/'


def add_arguments(parser):
    sub = parser.add_subparsers(dest='kind', metavar='{depth,speed,heading}')
    sub.required = True
    helps = {'depth': 'depth [m, positive down, 0..100]', 'speed': 'surge speed [m/s, 0..2.5]',
             'heading': 'heading [deg, NED: 0 north, 90 east]'}
    for kind in KINDS:
        examples = {'depth': 'auv setpoint depth 10 --wait', 'speed': 'auv setpoint speed 1.5',
                    'heading': 'auv setpoint heading 90 --ramp 10 --wait'}
        p = sub.add_parser(kind, help=helps[kind], description=f'Publish setpoint/{kind} '
                           '(std_msgs/msg/Float64, SI units, transient local) and wait until '
                           f'{kind}_controller confirms the value on '
                           f'{kind}_controller/active_setpoint; exit 1 naming what is missing '
                           'otherwise.', epilog=f'example: {examples[kind]}')
        p.add_argument('value', type=setpoint_value(kind), metavar='VALUE', help=helps[kind])
        p.add_argument('--ns', type=namespace, default='/',
                       help='vehicle namespace, e.g. /auv1 (default: root)')
        p.add_argument('--ramp', type=positive_float, metavar='RATE',
                       help=f'ramp from the current value (from odom) at RATE '
                            f'{CLI_UNITS[kind]}/s instead of a step')
        p.add_argument('--wait', action='store_true',
                       help='block until the vehicle (odom) is within --tol of VALUE; fails '
                            f'after {ODOM_TIMEOUT:g} s without odom')
        p.add_argument('--tol', type=positive_float,
                       help=f'tolerance of --wait [{CLI_UNITS[kind]}] (default '
                            f'{_show(kind, DEFAULT_TOL[kind])})')
        p.add_argument('--timeout', type=positive_float, default=120.0,
                       help='seconds to wait for --wait / --ramp (default 120)')
        p.add_argument('--confirm-timeout', type=positive_float, default=5.0, metavar='S',
                       help=f'seconds for {kind}_controller to confirm the value (counted from '
                            'the publish, or from when the controller appears) (default 5)')
        p.add_argument('--keep-alive', type=nonnegative_float, default=0.0, metavar='S',
                       help='stay S seconds after the confirmation so subscribers that join '
                            'late (a recorder) get the setpoint (transient local) (default 0)')


def _show(kind, si):
    """SI value as shown to the user (degrees for heading)."""
    return math.degrees(si) if kind == 'heading' else si


def _fmt(kind, si):
    return f'{_show(kind, si):.2f} {CLI_UNITS[kind]}'


def ramp_values(kind, start, target, rate, dt):
    """
    The ramp from ``start`` to ``target`` at ``rate`` (SI units/s) sampled every ``dt`` s.

    Heading ramps take the shorter way round. The last value is exactly ``target``.
    """
    if kind == 'heading':
        delta = math.remainder(target - start, 2.0 * math.pi)
    else:
        delta = target - start
    n = max(1, int(math.ceil(abs(delta) / (rate * dt))))
    values = [start + delta * (k / n) for k in range(1, n)]
    return values + [target]


def _topic(ns, rel):
    """Fully qualified name of the vehicle topic ``rel`` in namespace ``ns``."""
    return topics.vehicle_topics(ns)[rel]


def main(args):
    kind, target = args.kind, args.value
    tol = args.tol if args.tol is not None else _show(kind, DEFAULT_TOL[kind])
    tol_si = math.radians(tol) if kind == 'heading' else tol
    rate_si = None
    if args.ramp is not None:
        rate_si = math.radians(args.ramp) if kind == 'heading' else args.ramp

    import rclpy
    from rclpy.executors import ExternalShutdownException

    from auv_bringup_scripts.setpoint_link import SetpointLinks

    rclpy.init(args=['auv_setpoint', *(getattr(args, 'ros_args', None) or [])])
    node = None
    try:
        node = rclpy.create_node(f'auv_setpoint_{kind}', namespace=args.ns)
        link = SetpointLinks(node, [kind], _fmt)[kind]
        latest = {}
        if args.wait or rate_si is not None:
            from nav_msgs.msg import Odometry

            from auv_msgs_py.convert import parse_odometry

            def on_odom(msg):
                try:
                    latest['state'] = parse_odometry(msg)
                except ValueError as e:  # ValidationError: refuse, keep the last good one
                    node.get_logger().warn(f'ignoring invalid odom: {e}',
                                           throttle_duration_sec=5.0)
            node.create_subscription(Odometry, topics.ODOM, on_odom,
                                     shell.to_qos_profile(qos.STATE))
        return _run(node, link, kind, target, tol_si, rate_si, args, latest)
    except (KeyboardInterrupt, ExternalShutdownException):
        print('auv setpoint: interrupted', file=sys.stderr)
        return 130
    finally:
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()


def _spin_for(node, seconds, until=None):
    import rclpy
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        rclpy.spin_once(node, timeout_sec=min(0.05, max(0.0, end - time.monotonic())))
        if until is not None and until():
            return True
    return until() if until is not None else True


def _error(text):
    print(f'auv setpoint: error: {text}', file=sys.stderr)
    return 1


def _no_odom(node, args, seconds):
    return (f'no odom on {_topic(args.ns, topics.ODOM)} after {seconds:g} s: is the plant '
            f'running in ROS domain {node.context.get_domain_id()}?')


def _run(node, link, kind, target, tol_si, rate_si, args, latest):
    from rclpy.duration import Duration
    deadline = time.monotonic() + args.timeout
    if rate_si is not None:
        wait = min(args.timeout, ODOM_TIMEOUT)
        if not _spin_for(node, wait, lambda: 'state' in latest):
            return _error(_no_odom(node, args, wait) + f' (no current {kind} to ramp from)')
        if not _spin_for(node, args.confirm_timeout, link.present):
            return _error(link.explain() + f'; nothing was published on {link.topic}')
        start = measured_value(kind, latest['state'])
        dt = 0.1
        values = ramp_values(kind, start, target, rate_si, dt)
        print(f'ramping {link.topic} from {_fmt(kind, start)} to {_fmt(kind, target)} at '
              f'{args.ramp:g} {CLI_UNITS[kind]}/s ({len(values) * dt:.1f} s)', flush=True)
        next_t = time.monotonic()
        for v in values:
            link.send(v)
            next_t += dt
            _spin_for(node, max(0.0, next_t - time.monotonic()))
    else:
        link.send(target)
    print(f'published {link.topic} = {target!r} {SETPOINT_UNITS[kind]}'
          + (f' ({_show(kind, target):g} deg)' if kind == 'heading' else ''), flush=True)
    sent = time.monotonic()
    _spin_for(node, 1e9, lambda: link.outcome(args.confirm_timeout).state != 'pending')
    outcome = link.outcome(args.confirm_timeout)
    if outcome.state != 'confirmed':
        return _error(f'{outcome.text}; the {kind} setpoint is not applied')
    print(f'{outcome.text}: active {kind} setpoint {_fmt(kind, target)} '
          f'({time.monotonic() - sent:.2f} s)', flush=True)
    # the other subscribers already matched (a recorder) get it before this process leaves
    link.pub.wait_for_all_acked(Duration(seconds=0.5))
    code = 0
    if args.wait:
        code = _wait_reached(node, kind, target, tol_si, args, latest, deadline)
    if args.keep_alive > 0:
        _spin_for(node, args.keep_alive)
    return code


def _wait_reached(node, kind, target, tol_si, args, latest, deadline):
    odom = _topic(args.ns, topics.ODOM)
    print(f'waiting until {kind} is within {_show(kind, tol_si):g} {CLI_UNITS[kind]} of '
          f'{_fmt(kind, target)} (timeout {args.timeout:g} s)', flush=True)
    last_print = 0.0
    t0 = time.monotonic()
    while True:
        now = time.monotonic()
        state = latest.get('state')
        if state is not None:
            value = measured_value(kind, state)
            err = setpoint_error(kind, target, value)
            if abs(err) <= tol_si:
                print(f'reached: {kind} {_fmt(kind, value)} (target {_fmt(kind, target)}) '
                      f'after {now - t0:.1f} s')
                return 0
            if now - last_print >= 1.0:
                last_print = now
                print(f'  {now - t0:5.1f} s  {kind} {_fmt(kind, value)}  error '
                      f'{_show(kind, err):+.2f} {CLI_UNITS[kind]}', flush=True)
        elif now - t0 >= min(ODOM_TIMEOUT, args.timeout):
            return _error(_no_odom(node, args, min(ODOM_TIMEOUT, args.timeout)))
        if now >= deadline:
            if state is None:
                return _error(f'timed out after {args.timeout:g} s: no odom on {odom} (is the '
                              'plant running in this namespace/domain?)')
            return _error(f'timed out after {args.timeout:g} s: {kind} is '
                          f'{_fmt(kind, measured_value(kind, state))}, target '
                          f'{_fmt(kind, target)} +- {_show(kind, tol_si):g} {CLI_UNITS[kind]}')
        _spin_for(node, 0.1)
