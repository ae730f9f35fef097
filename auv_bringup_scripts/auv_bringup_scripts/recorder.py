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
The MCAP recorder: raw subscriptions written through :mod:`auv_bringup_scripts.bag`.

Functional core (topic selection, QoS matching, options) is pure and lives here; the rclpy shell,
:class:`auv_bringup_scripts.nodes.recorder.RecorderNode` and the process-level driver
:func:`auv_bringup_scripts.nodes.recorder.run`, is in ``nodes/`` (:func:`run_from_args` is what
``auv bag record`` and the ``recorder`` node call).

* Topics: explicit names (relative names resolve against the node namespace), or ``-a`` (every
  topic, including ones that appear while recording; ``/rosout`` and ``/parameter_events`` are
  left out unless named), filtered by ``--regex`` / ``--exclude``.
* A topic is subscribed once a publisher is discovered, with QoS matched to the publishers like
  rosbag2 does: best effort if any publisher is best effort, transient local if all are (so
  latched setpoints are recorded too), keep-last with a deep queue so bursts are not dropped.
* ``log_time`` = rmw receive time, ``publish_time`` = rmw source time (rosbag2 Jazzy); with
  ``use_sim_time`` both are the ``/clock`` time at arrival, as ``ros2 bag record --use-sim-time``.
* SIGINT / SIGTERM finish the file; a write error (disk full, ...) stops the recording with a
  clear message and a non-zero exit code.
"""
import dataclasses
import re
import signal
import sys
from typing import List, Optional, Sequence

from auv_bringup_scripts.argtypes import positive_float
from auv_msgs_py import qos as qos_mod
from auv_msgs_py import topics as topics_mod

__all__ = ['RecorderConfig', 'select_topics', 'match_qos', 'resolve_topic', 'run_from_args',
           'add_record_arguments', 'config_from_args', 'DEFAULT_EXCLUDED']

#: Left out of ``-a`` (rosbag2 records them; replaying them only confuses the graph).
DEFAULT_EXCLUDED = ('/rosout', '/parameter_events')
SUB_DEPTH = 1000


@dataclasses.dataclass
class RecorderConfig:
    output: str
    topics: Sequence[str] = ()
    all_topics: bool = False
    regex: Optional[str] = None
    exclude: Optional[str] = None
    overwrite: bool = False
    max_duration_s: Optional[float] = None
    max_size: Optional[int] = None
    chunk_flush_s: float = 1.0
    discovery_period_s: float = 0.2
    compression: str = 'zstd'
    quiet: bool = False
    executor: str = 'events'


# ---------------------------------------------------------------------------------- pure core

def resolve_topic(name, namespace='/'):
    """Fully qualified ``name`` in ``namespace`` (``odom`` in ``/auv1`` -> ``/auv1/odom``)."""
    if name.startswith('/'):
        return name
    if name.startswith('~'):
        raise ValueError(f'private topic names are not supported: {name!r}')
    ns = namespace.rstrip('/')
    return f'{ns}/{name}'


def select_topics(available, config, namespace='/'):
    """
    Which of ``available`` ({name: [types]}) to record; returns {name: type}.

    Raises nothing; a topic with several types keeps the first (rosbag2 cannot record two).
    """
    explicit = {resolve_topic(t, namespace) for t in config.topics}
    rx = re.compile(config.regex) if config.regex else None
    ex = re.compile(config.exclude) if config.exclude else None
    chosen = {}
    for name, types in available.items():
        if not types:
            continue
        if name in explicit:
            ok = True
        elif config.all_topics or rx is not None:
            ok = (rx is None or rx.search(name) is not None) and name not in DEFAULT_EXCLUDED
        else:
            ok = False
        if ok and ex is not None and ex.search(name) and name not in explicit:
            ok = False
        if ok:
            chosen[name] = types[0]
    return chosen


def match_qos(publishers):
    """
    Subscription policy for the given publisher QoS (list of (reliability, durability) strs).

    rosbag2's rule: best effort if any publisher is best effort; transient local only if every
    publisher is transient local (a volatile publisher cannot serve a transient-local reader).
    """
    if not publishers:
        return 'reliable', 'volatile'
    rel = 'best_effort' if any(r == 'best_effort' for r, _ in publishers) else 'reliable'
    dur = 'transient_local' if all(d == 'transient_local' for _, d in publishers) else 'volatile'
    return rel, dur


def offered_specs(name, publishers):
    """
    The QosSpec list for the channel metadata (one per publisher). Discovery reports no history
    depth (``unknown``/0), so the depth is the contract's for contract topics, else 10.
    """
    try:
        depth = qos_mod.qos_for_topic(name).depth
    except KeyError:
        depth = 10
    return [qos_mod.QosSpec(r, d, depth) for r, d in publishers]


def run_from_args(args, ros_args=(), label='recorder'):
    """
    Validate parsed ``add_record_arguments`` options and record; the exit code (2 if invalid).

    Shared by the ``recorder`` node entry point and ``auv bag record``.
    """
    config = config_from_args(args)
    problems = validate_config(config)
    if problems:
        for p in problems:
            print(f'{label}: {p}', file=sys.stderr)
        return 2
    ros_args = list(ros_args)
    if getattr(args, 'use_sim_time', False):
        ros_args += ([] if '--ros-args' in ros_args else ['--ros-args']) + \
            ['-p', 'use_sim_time:=true']
    # Signals first: a Ctrl-C while rclpy is imported (slow on a busy machine) or the file is
    # created then ends with a finished file, not a traceback and a file without a footer.
    stop = StopFlag()
    old = {sig: signal.signal(sig, lambda signum, _frame: stop.set(signum))
           for sig in (signal.SIGINT, signal.SIGTERM)}
    try:
        from auv_bringup_scripts.nodes.recorder import run
    except BaseException:
        for sig, h in old.items():
            signal.signal(sig, h)
        raise
    return run(config, ros_args=ros_args, stop=stop, restore=old)


class StopFlag:
    """Set by SIGINT/SIGTERM (or a write error): the recorder finishes its file and ends."""

    def __init__(self):
        self.value = False
        self.signal = None

    def set(self, sig=None):  # noqa: A003 - the threading.Event spelling its callers use
        self.value = True
        self.signal = sig


def _print_stats(state, writer, out, executor_name=None):
    files = ', '.join(writer.paths)
    print(f'recorder: wrote {files}', file=out)
    if executor_name:
        print(f'recorder: executor {executor_name}', file=out)
    width = max([len(n) for n in state] + [5])
    for name, st in sorted(state.items()):
        lost = st.received - st.written
        print(f'  {name:<{width}}  received {st.received:>8}  written {st.written:>8}'
              + (f'  NOT WRITTEN {lost}' if lost else ''), file=out)
    if not state:
        print('  (no topics recorded)', file=out)
    out.flush()


# ----------------------------------------------------------------------------------- argparse


def _size(text):
    units = {'k': 1e3, 'm': 1e6, 'g': 1e9, 'ki': 1024, 'mi': 1024 ** 2, 'gi': 1024 ** 3}
    m = re.fullmatch(r'\s*([0-9.]+)\s*([kKmMgG]i?)?[bB]?\s*', text)
    if not m:
        raise _argparse().ArgumentTypeError(f'not a size: {text!r} (e.g. 1000000, 50M, 1GiB)')
    v = float(m.group(1)) * (units[m.group(2).lower()] if m.group(2) else 1)
    if v < 1:
        raise _argparse().ArgumentTypeError('size must be >= 1 byte')
    return int(v)


def _regex(text):
    try:
        re.compile(text)
    except re.error as exc:
        raise _argparse().ArgumentTypeError(f'bad regular expression {text!r}: {exc}') from None
    return text


def _argparse():
    import argparse
    return argparse


def add_record_arguments(parser):
    parser.add_argument('topics', nargs='*', metavar='topic',
                        help='topics to record (relative names resolve in the node namespace)')
    parser.add_argument('-a', '--all', action='store_true', dest='all_topics',
                        help='record every topic, also ones that appear while recording')
    parser.add_argument('-o', '--output', required=True, help='output .mcap file')
    parser.add_argument('-e', '--regex', type=_regex, help='record topics matching this regex')
    parser.add_argument('-x', '--exclude', type=_regex, help='skip topics matching this regex')
    parser.add_argument('--overwrite', action='store_true', help='replace an existing file')
    parser.add_argument('--max-duration', type=positive_float, metavar='S',
                        help='split into <name>_0.mcap, <name>_1.mcap, ... every S seconds')
    parser.add_argument('--max-size', type=_size, metavar='BYTES',
                        help='split when a file reaches this size (e.g. 100M)')
    parser.add_argument('--flush-period', type=positive_float, default=1.0, metavar='S',
                        help='close and flush a chunk at least every S s (default 1.0)')
    parser.add_argument('--compression', choices=('zstd', 'lz4', 'none'), default='zstd')
    parser.add_argument('--executor', choices=('events', 'single'), default='events',
                        help="rclpy executor: events (default; rclpy's C++ EventsExecutor, "
                        'several times less CPU per message than single, no loss at 5000 msg/s '
                        'here) or single (the Python SingleThreadedExecutor). Either way '
                        'log_time is the rmw receive time and publish_time the source time, as '
                        'rosbag2 (with --use-sim-time both are the /clock time at arrival)')
    parser.add_argument('--use-sim-time', action='store_true',
                        help='log and publish times from /clock (simulation time), as ros2 bag '
                        'record --use-sim-time: use it when the publishers run on /clock (auv '
                        'bag play --clock, auv bringup --sim-time); messages before the first '
                        '/clock get log time 1 ns')
    parser.add_argument('-q', '--quiet', action='store_true', help='no progress lines')


def config_from_args(args):
    return RecorderConfig(output=args.output, topics=list(args.topics),
                          all_topics=args.all_topics, regex=args.regex, exclude=args.exclude,
                          overwrite=args.overwrite, max_duration_s=args.max_duration,
                          max_size=args.max_size, chunk_flush_s=args.flush_period,
                          compression=args.compression, quiet=args.quiet,
                          executor=args.executor)


def validate_config(config) -> List[str]:
    """Usage problems (empty list if fine)."""
    problems = []
    if not config.topics and not config.all_topics and not config.regex:
        problems.append('name topics to record, or pass -a/--all or --regex')
    for t in config.topics:
        try:
            resolve_topic(t)
        except ValueError as exc:
            problems.append(str(exc))
    return problems


_ = topics_mod  # contract import: names are resolved from auv_msgs_py.topics by callers
