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
``auv topic list|info|echo|hz|pub``: look at and publish on the running graph (like
``ros2 topic``).

* ``list`` (``-t`` types, ``-c`` count, ``-v`` publisher/subscriber counts), ``info`` (``-v``:
  every endpoint with node, type hash, GID and QoS, as ``ros2 topic info -v``).
* ``echo`` prints each message as YAML and ``---`` (``--once``, ``--field a.b``, ``--timeout``);
  it subscribes with the QoS that matches every publisher (best effort if one is, transient local
  only if all are -- so a latched setpoint is received), starting from ros2cli's ``sensor_data``
  depth.
* ``hz`` prints, once a second, ``average rate`` and the ``min``/``max``/``std dev`` of the
  intervals over the last ``--window`` messages (``--duration S`` stops after S seconds).
* ``pub`` fills a message from YAML (``"{data: 10.0}"``) and publishes it once (``--once``), N
  times (``-t``) or until Ctrl-C at ``-r`` Hz. Contract topics (``setpoint/depth`` ...) get the
  contract's QoS (:func:`auv_msgs_py.qos.qos_for_topic`) and must carry the contract's type;
  others ros2cli's ``default`` profile (reliable, volatile, keep last 10).
"""
from collections import deque
import math
import sys
import time

from auv_bringup_scripts.argtypes import nonnegative_float, positive_float, positive_int
from auv_bringup_scripts.introspect import CliError, CliNode, in_namespace, run_verb, \
    subcommands

DESCRIPTION = 'List, inspect, echo, measure and publish topics (like ros2 topic).'
EPILOG = """examples:
  auv topic list -t
  auv topic info /odom -v
  auv topic echo /odom --once --field pose.pose.position
  auv topic hz /odom
  auv topic pub setpoint/depth std_msgs/msg/Float64 "{data: 10.0}" --once
  auv topic echo odom --ns /auv1 --once        # relative names resolve in --ns"""

DEFAULT_WINDOW = 10000
DEFAULT_TRUNCATE = 128


# ---------------------------------------------------------------------------------- pure core

class RateStats:
    """
    Arrival intervals of the last ``window`` messages and their statistics (``ros2 topic
    hz``: rate = 1 / mean interval; min, max and population std dev of the intervals).
    """

    def __init__(self, window=DEFAULT_WINDOW):
        self.intervals = deque(maxlen=window)
        self.last = None
        self.count = 0

    def add(self, t_s):
        """One arrival at ``t_s`` (s, monotonic)."""
        if self.last is not None and t_s >= self.last:
            self.intervals.append(t_s - self.last)
        self.last = t_s
        self.count += 1

    def stats(self):
        """(rate [Hz], min [s], max [s], std dev [s], window) or ``None`` before 2 messages."""
        n = len(self.intervals)
        if n == 0:
            return None
        mean = sum(self.intervals) / n
        std = math.sqrt(sum((x - mean) ** 2 for x in self.intervals) / n)
        return (1.0 / mean if mean > 0 else 0.0, min(self.intervals), max(self.intervals), std,
                n)


def format_rate(stats):
    """``ros2 topic hz``'s two lines."""
    rate, lo, hi, std, n = stats
    return f'average rate: {rate:.3f}\n\tmin: {lo:.3f}s max: {hi:.3f}s std dev: {std:.5f}s ' \
           f'window: {n}'


def format_list(names_and_types, show_types=False):
    """``ros2 topic list`` lines."""
    return [f'{n} [{", ".join(t)}]' if show_types else n for n, t in names_and_types]


# ------------------------------------------------------------------------------ rclpy shell

def _resolve(node, name):
    from rclpy.expand_topic_name import expand_topic_name
    from rclpy.validate_full_topic_name import validate_full_topic_name
    try:
        full = expand_topic_name(name, node.get_name(), node.get_namespace())
        validate_full_topic_name(full)
    except Exception as exc:  # rclpy raises several types for a bad name; all mean the same
        raise CliError(f'{name!r} is not a valid topic name: {exc}') from None
    return full


def _names_and_types(node, include_hidden=False, ns=None):
    from rclpy.topic_or_service_is_hidden import topic_or_service_is_hidden
    return sorted((n, t) for n, t in node.get_topic_names_and_types()
                  if (include_hidden or not topic_or_service_is_hidden(n))
                  and in_namespace(n, ns))


def _topic_types(node, full):
    return dict(node.get_topic_names_and_types()).get(full)


def _wait(node, predicate, timeout):
    """Spin until ``predicate()`` is truthy or ``timeout`` s (``None``: forever) pass."""
    import rclpy
    end = None if timeout is None else time.monotonic() + timeout
    while True:
        value = predicate()
        if value or (end is not None and time.monotonic() >= end):
            return value
        rclpy.spin_once(node, timeout_sec=0.05)


def _type_of(node, full, timeout, explicit=None):
    """The message class of ``full``: ``explicit`` if given, else the one type in the graph."""
    from auv_bringup_scripts.msgtypes import message_class
    if explicit:
        try:
            return message_class(explicit)
        except LookupError as exc:
            raise CliError(str(exc)) from None
    types = _wait(node, lambda: _topic_types(node, full), min(1.0, timeout))
    if not types and timeout > 1.0:  # as ros2 topic echo/hz: say so, then keep waiting
        print(f'WARNING: topic [{full}] does not appear to be published yet', file=sys.stderr,
              flush=True)
        types = _wait(node, lambda: _topic_types(node, full), timeout - 1.0)
    if not types:
        raise CliError(f'topic {full} does not appear to be published (waited {timeout:g} s); '
                       'give its type as the second argument to subscribe anyway')
    if len(types) > 1:
        raise CliError(f"topic {full} has more than one type: [{', '.join(types)}]")
    try:
        return message_class(types[0])
    except LookupError as exc:
        raise CliError(str(exc)) from None


def _profile(reliability, durability, depth):
    from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
    return QoSProfile(
        history=HistoryPolicy.KEEP_LAST, depth=depth,
        reliability=(ReliabilityPolicy.RELIABLE if reliability == 'reliable'
                     else ReliabilityPolicy.BEST_EFFORT),
        durability=(DurabilityPolicy.TRANSIENT_LOCAL if durability == 'transient_local'
                    else DurabilityPolicy.VOLATILE))


def _subscription_qos(node, full, args):
    """The QoS that matches every publisher of ``full`` (recorder's rule), overridable."""
    from auv_msgs_py.nodes.shell import policy_strings as _policy_strings
    from auv_bringup_scripts.recorder import match_qos
    rel, dur = match_qos([_policy_strings(p.qos_profile)
                          for p in node.get_publishers_info_by_topic(full)])
    return _profile(args.qos_reliability or rel, args.qos_durability or dur,
                    args.qos_depth or 5)


def cmd_list(node, args):
    items = _names_and_types(node, args.include_hidden_topics, args.ns)
    if args.count_topics:
        print(len(items))
    elif args.verbose:
        for title, count, what in (('Published topics:', node.count_publishers, 'publisher'),
                                   ('Subscribed topics:', node.count_subscribers, 'subscriber')):
            print(title)
            for n, t in items:
                c = count(n)
                if c:
                    print(f' * {n} [{", ".join(t)}] {c} {what}{"s" if c > 1 else ""}')
            print()
    else:
        for line in format_list(items, args.show_types):
            print(line)
    return 0


def cmd_info(node, args):
    full = _resolve(node, args.topic_name)
    types = _wait(node, lambda: _topic_types(node, full), args.timeout)
    if not types:
        raise CliError(f"Unknown topic '{full}'")
    end = '\n\n' if args.verbose else '\n'
    print(f'Type: {types[0] if len(types) == 1 else types}', end=end)
    print(f'Publisher count: {node.count_publishers(full)}', end=end)
    if args.verbose:
        for info in node.get_publishers_info_by_topic(full):
            print(info, end=end)
    print(f'Subscription count: {node.count_subscribers(full)}', end=end)
    if args.verbose:
        for info in node.get_subscriptions_info_by_topic(full):
            print(info, end=end)
    return 0


def _printable(value, truncate):
    """A message or a selected field as ``ros2 topic echo`` prints it (YAML; a scalar bare)."""
    import yaml
    from auv_bringup_scripts.msgtypes import is_message, message_to_yaml, value_to_plain
    if is_message(value):
        return message_to_yaml(value, truncate).rstrip('\n')
    v = value_to_plain(value, truncate)
    if isinstance(v, list):
        return yaml.safe_dump(v, default_flow_style=False, width=1 << 30).rstrip('\n')
    return str(v)


def cmd_echo(node, args):
    import rclpy
    from auv_bringup_scripts.msgtypes import select_field
    full = _resolve(node, args.topic_name)
    deadline = None if args.timeout is None else time.monotonic() + args.timeout
    cls = _type_of(node, full, args.timeout if args.timeout is not None else math.inf,
                   args.message_type)
    if args.field is not None:
        try:
            select_field(cls(), args.field)
        except ValueError as exc:
            raise CliError(str(exc)) from None
    # wait for a publisher so the QoS can match it (a transient-local one needs that)
    left = None if deadline is None else max(0.0, deadline - time.monotonic())
    _wait(node, lambda: node.count_publishers(full) > 0, left)
    truncate = None if args.full_length else args.truncate_length
    got = []

    def on_msg(msg):
        value = select_field(msg, args.field) if args.field else msg
        print(_printable(value, truncate), end='\n---\n', flush=True)
        got.append(1)
    node.create_subscription(cls, full, on_msg, _subscription_qos(node, full, args))
    while rclpy.ok() and not (args.once and got):
        if deadline is not None and time.monotonic() >= deadline:
            if not got:
                raise CliError(f'no message on {full} within {args.timeout:g} s')
            break
        rclpy.spin_once(node, timeout_sec=0.1)
    return 0


def cmd_hz(node, args):
    import rclpy
    from rclpy.qos import qos_profile_sensor_data
    full = _resolve(node, args.topic_name)
    cls = _type_of(node, full, args.duration if args.duration else math.inf)
    rs = RateStats(args.window)
    node.create_subscription(cls, full, lambda _m: rs.add(time.monotonic()),
                             qos_profile_sensor_data)
    t0 = time.monotonic()
    next_print = t0 + 1.0
    printed_at = -1
    while rclpy.ok():
        now = time.monotonic()
        done = args.duration is not None and now - t0 >= args.duration
        if now >= next_print or done:
            next_print += 1.0
            st = rs.stats()
            if st is not None and rs.count != printed_at:
                printed_at = rs.count
                print(format_rate(st), flush=True)
        if done:
            if rs.stats() is None:
                raise CliError(f'fewer than 2 messages on {full} in {args.duration:g} s')
            return 0
        rclpy.spin_once(node, timeout_sec=0.02)
    return 0


def _publish_qos(full, cls, args):
    """The contract's QoS (and type check) for contract topics, else ros2cli's default."""
    from auv_msgs_py import qos, topics
    try:
        spec = qos.qos_for_topic(full)
    except KeyError:  # not a contract topic
        base = ('reliable', 'volatile', 10)
    else:
        want = next((t for r, t in topics.TOPIC_TYPES.items()
                     if full == r or (not r.startswith('/') and full.endswith('/' + r))), None)
        have = f'{cls.__module__.split(".")[0]}/msg/{cls.__name__}'
        if want is not None and have != want:
            raise CliError(f'{full} carries {want} in the auv-adrc contract, not {have}')
        base = (spec.reliability, spec.durability, spec.depth)
    return _profile(args.qos_reliability or base[0], args.qos_durability or base[1],
                    args.qos_depth or base[2])


def cmd_pub(node, args):
    import rclpy
    import yaml
    from rclpy.duration import Duration
    from auv_bringup_scripts.msgtypes import fill_message, message_class
    try:
        cls = message_class(args.message_type)
    except LookupError as exc:
        raise CliError(str(exc)) from None
    try:
        values = yaml.safe_load(args.values)
    except yaml.YAMLError as exc:
        raise CliError(f'the values are not valid YAML: {exc}') from None
    if values is not None and not isinstance(values, dict):
        raise CliError('The passed value needs to be a dictionary in YAML format, e.g. '
                       '"{data: 10.0}"')
    try:
        msg = fill_message(cls(), values)
    except ValueError as exc:
        raise CliError(f'Failed to populate field: {exc}') from None
    full = _resolve(node, args.topic_name)
    pub = node.create_publisher(cls, full, _publish_qos(full, cls, args))
    times = 1 if args.once else args.times
    wait_n = args.wait_matching_subscriptions
    if wait_n is None:
        wait_n = 1 if times else 0
    t0 = time.monotonic()
    last_note = None
    while pub.get_subscription_count() < wait_n:
        now = time.monotonic()
        if args.max_wait_time_secs is not None and now - t0 >= args.max_wait_time_secs:
            raise CliError(f'Timed out waiting for subscribers: expected {wait_n}, got '
                           f'{pub.get_subscription_count()}')
        if last_note is None or now - last_note >= 1.0:
            last_note = now
            print(f'Waiting for at least {wait_n} matching subscription(s)...', flush=True)
        rclpy.spin_once(node, timeout_sec=0.1)
    print('publisher: beginning loop', flush=True)
    period = 1.0 / args.rate
    count = 0
    next_t = time.monotonic()
    while rclpy.ok() and (not times or count < times):
        count += 1
        if args.print and count % args.print == 0:
            print(f'publishing #{count}: {msg!r}\n', flush=True)
        pub.publish(msg)
        if times and count >= times:
            break
        next_t += period
        while rclpy.ok() and time.monotonic() < next_t:
            rclpy.spin_once(node, timeout_sec=max(0.0, next_t - time.monotonic()))
    # reliable: until every matched reader has the messages; then keep-alive as ros2cli
    pub.wait_for_all_acked(Duration(seconds=2.0))
    end = time.monotonic() + args.keep_alive
    while time.monotonic() < end:
        rclpy.spin_once(node, timeout_sec=max(0.0, end - time.monotonic()))
    return 0


# ------------------------------------------------------------------------------ arguments

def _topic_arg(p, help_text='topic name, e.g. /odom (relative names resolve in --ns)'):
    p.add_argument('topic_name', metavar='TOPIC', help=help_text)


def _qos_args(p, what):
    p.add_argument('--qos-reliability', choices=('reliable', 'best_effort'),
                   help=f'reliability to {what} with (default: {DEFAULT_QOS_HELP[what]})')
    p.add_argument('--qos-durability', choices=('volatile', 'transient_local'),
                   help=f'durability to {what} with (default: {DEFAULT_QOS_HELP[what]})')
    p.add_argument('--qos-depth', type=positive_int, metavar='N',
                   help=f'history depth to {what} with')


DEFAULT_QOS_HELP = {'subscribe': 'compatible with the publishers',
                    'publish': "the contract's for contract topics, else reliable, volatile, "
                               'depth 10'}


def _add_list(p):
    p.add_argument('-t', '--show-types', action='store_true', help='show the type of each topic')
    p.add_argument('-c', '--count-topics', action='store_true', help='print the count only')
    p.add_argument('-v', '--verbose', action='store_true',
                   help='publishers and subscribers per topic')
    p.add_argument('--include-hidden-topics', action='store_true', help='hidden topics too')


def _add_info(p):
    _topic_arg(p)
    p.add_argument('-v', '--verbose', action='store_true',
                   help='every publisher and subscriber: node, type hash, GID, QoS')
    p.add_argument('--timeout', type=positive_float, default=5.0, metavar='S',
                   help='seconds to wait for the topic to appear (default 5)')


def _add_echo(p):
    _topic_arg(p)
    p.add_argument('message_type', nargs='?', metavar='TYPE',
                   help='message type (default: the type in the graph)')
    p.add_argument('--once', action='store_true', help='print the first message and exit')
    p.add_argument('--field', metavar='A.B', help='print only this field, e.g. pose.pose.position')
    p.add_argument('--timeout', type=positive_float, default=None, metavar='S',
                   help='give up after S seconds (exit 1 if nothing arrived)')
    p.add_argument('-l', '--truncate-length', type=positive_int, default=DEFAULT_TRUNCATE,
                   metavar='N', help=f'cut arrays and strings after N elements (default '
                   f'{DEFAULT_TRUNCATE})')
    p.add_argument('-f', '--full-length', action='store_true', help='do not cut anything')
    _qos_args(p, 'subscribe')


def _add_hz(p):
    _topic_arg(p)
    p.add_argument('-w', '--window', type=positive_int, default=DEFAULT_WINDOW, metavar='N',
                   help=f'messages the statistics cover (default {DEFAULT_WINDOW})')
    p.add_argument('--duration', type=positive_float, default=None, metavar='S',
                   help='stop after S seconds (default: until Ctrl-C)')


def _add_pub(p):
    _topic_arg(p, 'topic name, e.g. setpoint/depth (relative names resolve in --ns)')
    p.add_argument('message_type', metavar='TYPE', help='message type, e.g. std_msgs/msg/Float64')
    p.add_argument('values', nargs='?', default='{}', metavar='VALUES',
                   help='field values as YAML, e.g. "{data: 10.0}" (default: all defaults)')
    p.add_argument('-r', '--rate', type=positive_float, default=1.0, metavar='HZ',
                   help='publishing rate (default 1)')
    group = p.add_mutually_exclusive_group()
    group.add_argument('-1', '--once', action='store_true', help='publish one message and exit')
    group.add_argument('-t', '--times', type=positive_int, default=0, metavar='N',
                       help='publish N messages and exit')
    p.add_argument('-w', '--wait-matching-subscriptions', type=int, default=None, metavar='N',
                   help='wait for N matching subscriptions first (default 1 with --once/-t, '
                        'else 0)')
    p.add_argument('--max-wait-time-secs', type=positive_float, default=None, metavar='S',
                   help='give up waiting for subscriptions after S seconds (exit 1)')
    p.add_argument('--keep-alive', type=nonnegative_float, default=0.1, metavar='S',
                   help='stay S seconds after the last message (default 0.1)')
    p.add_argument('-p', '--print', type=int, default=1, metavar='N',
                   help='print every N-th message (0: none; default 1)')
    _qos_args(p, 'publish')


VERBS = {
    'list': ('list the topics of the graph', _add_list, cmd_list, True),
    'info': ('type, publishers and subscribers of a topic', _add_info, cmd_info, True),
    'echo': ('print the messages of a topic as YAML', _add_echo, cmd_echo, False),
    'hz': ('measure the publishing rate of a topic', _add_hz, cmd_hz, False),
    'pub': ('publish a message given as YAML', _add_pub, cmd_pub, False),
}


def add_arguments(parser):
    subcommands(parser, 'topic_verb', [(n, v[0], v[1]) for n, v in VERBS.items()])


def main(args):
    _, _, fn, discover = VERBS[args.topic_verb]

    def run(a):
        with CliNode(a, discover=discover) as node:
            return fn(node, a)
    try:
        return run_verb(f'auv topic {args.topic_verb}', run, args)
    except BrokenPipeError:  # auv topic echo /odom | head
        import os
        sys.stdout = open(os.devnull, 'w')
        return 0
