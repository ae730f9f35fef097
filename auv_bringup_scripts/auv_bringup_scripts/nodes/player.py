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
``player``: replay an MCAP file's serialized messages at the recorded timing (``auv bag play``).

Timing: message ``i`` is published when the wall clock reaches
``t_start + (log_time_i - bag_start - offset) / rate``; the wait is a sleep to ~1.5 ms before the
deadline, then a short spin, so the median error is well under a millisecond. QoS per topic comes
from the channel's ``offered_qos_profiles`` (rosbag2's rule: if the recorded publishers agree,
their reliability/durability with keep-last depth; otherwise reliable/volatile/10). ``--clock HZ``
publishes ``/clock`` with the bag time (the recorded ``/clock`` is then not replayed).
The pure helpers (:func:`parse_remaps`, :func:`qos_from_metadata`, :func:`plan`) import no rclpy.
"""
import argparse
import dataclasses
import importlib
import signal
import sys
import time
from typing import Dict, List, Optional, Sequence

from auv_bringup_scripts.argtypes import node_main, nonnegative_float

__all__ = ['PlayConfig', 'parse_remaps', 'qos_from_metadata', 'plan', 'play',
           'add_play_arguments', 'config_from_args']


@dataclasses.dataclass
class PlayConfig:
    path: str
    rate: float = 1.0
    loop: bool = False
    topics: Optional[Sequence[str]] = None
    start_offset_s: float = 0.0
    clock_hz: Optional[float] = None
    remaps: Dict[str, str] = dataclasses.field(default_factory=dict)
    delay_s: float = 0.0
    progress: Optional[bool] = None   # None: only on a TTY
    quiet: bool = False


# ---------------------------------------------------------------------------------- pure core

def parse_remaps(items):
    """``['a:=b', ...]`` -> ``{'/a': '/b'}`` (names made absolute). ValueError on bad syntax."""
    out = {}
    for item in items or ():
        old, sep, new = item.partition(':=')
        if not sep or not old or not new:
            raise ValueError(f'bad remap {item!r}: expected old:=new')
        out['/' + old.lstrip('/')] = '/' + new.lstrip('/')
    return out


_REL = {'1': 'reliable', '2': 'best_effort', 'reliable': 'reliable', 'best_effort': 'best_effort'}
_DUR = {'1': 'transient_local', '2': 'volatile', 'transient_local': 'transient_local',
        'volatile': 'volatile'}


def qos_from_metadata(text):
    """(reliability, durability, depth) for a replay publisher from ``offered_qos_profiles``."""
    import yaml
    default = ('reliable', 'volatile', 10)
    if not text or not text.strip():
        return default
    try:
        profiles = yaml.safe_load(text)
    except yaml.YAMLError:
        return default
    if not isinstance(profiles, list) or not profiles:
        return default
    rels, durs, depths = set(), set(), []
    for p in profiles:
        if not isinstance(p, dict):
            return default
        rels.add(_REL.get(str(p.get('reliability')).lower()))
        durs.add(_DUR.get(str(p.get('durability')).lower()))
        d = p.get('depth')
        if str(p.get('history')).lower() in ('keep_last', '1') and isinstance(d, int) and d > 0:
            depths.append(d)
    if len(rels) != 1 or len(durs) != 1 or None in rels or None in durs:
        return default
    return rels.pop(), durs.pop(), (max(depths) if depths else 10)


def plan(log_times, start_ns, offset_s=0.0, rate=1.0):
    """
    Wall-clock offsets (ns from playback start) of each message; None = skipped (before the
    start offset). ``log_times`` sorted ascending.
    """
    if rate <= 0:
        raise ValueError('rate must be > 0')
    t0 = start_ns + int(offset_s * 1e9)
    return [None if t < t0 else int((t - t0) / rate) for t in log_times]


# ------------------------------------------------------------------------------- rclpy shell

def _import_type(type_name):
    pkg, sep, name = type_name.partition('/msg/')
    if not sep:
        raise ImportError(type_name)
    return getattr(importlib.import_module(f'{pkg}.msg'), name)


def _bar(done_s, total_s, rate, width=30):
    frac = 0.0 if total_s <= 0 else min(1.0, done_s / total_s)
    n = int(frac * width)
    return (f'\r[{"#" * n}{"-" * (width - n)}] {done_s:7.1f}/{total_s:.1f} s '
            f'{100 * frac:5.1f}%  x{rate:g} ')


def play(config, ros_args=(), err=None):
    """Replay ``config.path``. Returns 0 (done or Ctrl-C), 1 (runtime failure)."""
    from auv_bringup_scripts.bag.errors import BagError
    from auv_bringup_scripts.bag.reader import BagReader
    err = err or sys.stderr
    try:
        reader = BagReader(config.path)
        summary = reader.summary()
    except BagError as exc:
        print(f'auv bag play: {exc}', file=err)
        return 1
    if summary.damaged:  # a hole in the middle: replaying across it would jump in time
        from auv_bringup_scripts.verbs.bag import damage_message
        print(damage_message('auv bag play', summary, 'nothing played'), file=err)
        return 1
    if summary.truncated and not config.quiet:
        print(f'auv bag play: warning: {config.path} is truncated ({summary.problem}); '
              'playing its readable part', file=err)
    names = list(summary.topics)
    if config.topics:
        wanted = {'/' + t.lstrip('/') for t in config.topics}
        missing = wanted - set(names)
        if missing:
            print(f'auv bag play: warning: not in the bag: {", ".join(sorted(missing))}', file=err)
        names = [n for n in names if n in wanted]
        if not names:
            print(f'auv bag play: none of --topics is in {config.path} (it has: '
                  f'{", ".join(sorted(summary.topics)) or "no topics"})', file=err)
            return 1
    if config.clock_hz:
        names = [n for n in names if n != '/clock']
    classes = {}
    for n in names:
        ts = summary.topics[n]
        try:
            classes[n] = _import_type(ts.type)
        except (ImportError, AttributeError, ValueError):
            print(f'auv bag play: warning: skipping {n}: message type {ts.type or "(none)"} '
                  'is not installed', file=err)
    if not classes:
        print('auv bag play: nothing to play (no topic with a known message type)', file=err)
        return 1
    topic_list = list(classes)
    index = {n: i for i, n in enumerate(topic_list)}
    msgs = [(m.log_time, index[m.topic], m.data)
            for m in reader.messages(topics=topic_list)]
    if not msgs:
        print('auv bag play: the selected topics hold no messages', file=err)
        return 1
    bag_start = summary.start_ns if summary.start_ns is not None else msgs[0][0]
    bag_start = min(bag_start, msgs[0][0])
    offsets = plan([m[0] for m in msgs], bag_start, config.start_offset_s, config.rate)
    first = next((i for i, o in enumerate(offsets) if o is not None), None)
    if first is None:
        print(f'auv bag play: --start-offset {config.start_offset_s} s is past the end of the '
              f'bag ({(msgs[-1][0] - bag_start) / 1e9:.3f} s)', file=err)
        return 1
    msgs, offsets = msgs[first:], offsets[first:]

    import rclpy
    from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
    from rclpy.signals import SignalHandlerOptions

    stop = {'v': False}

    def handler(signum, _frame):
        stop['v'] = True
    old = {s: signal.signal(s, handler) for s in (signal.SIGINT, signal.SIGTERM)}
    context = rclpy.Context()
    node = None
    errors: List[int] = []
    played = 0
    try:
        rclpy.init(args=['player', *ros_args], context=context,
                   signal_handler_options=SignalHandlerOptions.NO)
        node = rclpy.create_node('rosbag2_player', context=context,
                                 start_parameter_services=False)
        pubs = []
        for n in topic_list:
            rel, dur, depth = qos_from_metadata(summary.topics[n].qos_yaml)
            prof = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=max(depth, 10),
                              reliability=(ReliabilityPolicy.RELIABLE if rel == 'reliable'
                                           else ReliabilityPolicy.BEST_EFFORT),
                              durability=(DurabilityPolicy.TRANSIENT_LOCAL
                                          if dur == 'transient_local'
                                          else DurabilityPolicy.VOLATILE))
            pubs.append(node.create_publisher(classes[n], config.remaps.get(n, n), prof).publish)
        clock_pub = None
        if config.clock_hz:
            from rclpy.qos import qos_profile_system_default  # noqa: F401
            from rosgraph_msgs.msg import Clock
            clock_pub = node.create_publisher(Clock, '/clock', QoSProfile(
                depth=1, reliability=ReliabilityPolicy.BEST_EFFORT))
            clock_msg = Clock()
            clock_period = int(1e9 / config.clock_hz)
        show = config.progress if config.progress is not None else err.isatty()
        total_s = offsets[-1] / 1e9
        if config.delay_s > 0:
            _sleep_until(time.perf_counter_ns() + int(config.delay_s * 1e9), stop)
        perf = time.perf_counter_ns
        t_bag0 = bag_start + int(config.start_offset_s * 1e9)
        while not stop['v']:
            t_wall0 = perf()
            next_clock = t_wall0
            next_bar = t_wall0
            for (log_time, ti, data), off in zip(msgs, offsets):
                target = t_wall0 + off
                while True:
                    now = perf()
                    if clock_pub is not None and now >= next_clock:
                        bag_now = t_bag0 + int((now - t_wall0) * config.rate)
                        clock_msg.clock.sec, clock_msg.clock.nanosec = divmod(bag_now, 10 ** 9)
                        clock_pub.publish(clock_msg)
                        next_clock += clock_period
                    if show and now >= next_bar:
                        err.write(_bar((now - t_wall0) / 1e9, total_s, config.rate))
                        err.flush()
                        next_bar = now + 100_000_000
                    if now >= target or stop['v']:
                        break
                    wake = target if clock_pub is None else min(target, next_clock)
                    gap = wake - now
                    if gap > 2_000_000:
                        time.sleep((gap - 1_500_000) / 1e9)
                    elif gap > 200_000:
                        time.sleep(0)
                if stop['v']:
                    break
                pubs[ti](data)
                errors.append(perf() - target)
                played += 1
            if not config.loop:
                break
        if show:
            err.write(_bar(total_s if not stop['v'] else (perf() - t_wall0) / 1e9,
                           total_s, config.rate) + '\n')
        # give reliable readers a moment to take the last samples before the writers vanish
        time.sleep(0.2)
    except Exception as exc:  # noqa: B902 - report rclpy/runtime failures without a traceback
        print(f'auv bag play: {type(exc).__name__}: {exc}', file=err)
        return 1
    finally:
        for s, h in old.items():
            signal.signal(s, h)
        if node is not None:
            node.destroy_node()
        context.try_shutdown()
    if not config.quiet:
        errs = sorted(errors)
        med = errs[len(errs) // 2] / 1e6 if errs else 0.0
        p99 = errs[min(len(errs) - 1, int(0.99 * len(errs)))] / 1e6 if errs else 0.0
        state = 'interrupted after' if stop['v'] else 'played'
        print(f'auv bag play: {state} {played} messages on {len(topic_list)} topics; '
              f'publish timing error median {med:.3f} ms, p99 {p99:.3f} ms', file=err)
    return 0


def _sleep_until(t_ns, stop):
    while not stop['v']:
        gap = t_ns - time.perf_counter_ns()
        if gap <= 0:
            return
        time.sleep(min(gap / 1e9, 0.05))


# ----------------------------------------------------------------------------------- argparse

def _rate(text):
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f'not a number: {text!r}') from None
    if not v > 0 or v != v or v == float('inf'):
        raise argparse.ArgumentTypeError(f'must be a finite number > 0, got {text}')
    return v


def _remap(text):
    try:
        parse_remaps([text])
    except ValueError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None
    return text


def add_play_arguments(parser):
    parser.add_argument('path', help='the .mcap file')
    parser.add_argument('-r', '--rate', type=_rate, default=1.0, help='speed factor (default 1)')
    parser.add_argument('-l', '--loop', action='store_true', help='repeat until Ctrl-C')
    parser.add_argument('--topics', nargs='+', metavar='topic', help='play only these topics')
    parser.add_argument('--start-offset', type=nonnegative_float, default=0.0, metavar='S',
                        help='start S seconds into the bag')
    parser.add_argument('--clock', type=_rate, nargs='?', const=40.0, default=None, metavar='HZ',
                        help='publish /clock with the bag time at HZ (default 40)')
    parser.add_argument('--remap', nargs='+', type=_remap, default=[], metavar='old:=new',
                        help='publish topic old as new')
    parser.add_argument('-d', '--delay', type=nonnegative_float, default=0.0, metavar='S',
                        help='wait S seconds after creating the publishers (discovery)')
    parser.add_argument('--progress', action='store_true', default=None,
                        help='show the progress bar even when stderr is not a TTY')
    parser.add_argument('-q', '--quiet', action='store_true')


def config_from_args(args):
    return PlayConfig(path=args.path, rate=args.rate, loop=args.loop, topics=args.topics,
                      start_offset_s=args.start_offset, clock_hz=args.clock,
                      remaps=parse_remaps(args.remap), delay_s=args.delay,
                      progress=args.progress, quiet=args.quiet)


def main(argv=None):
    return node_main('player', __doc__, add_play_arguments,
                     lambda args, ros_args: play(config_from_args(args), ros_args=ros_args), argv)


if __name__ == '__main__':
    sys.exit(main())
