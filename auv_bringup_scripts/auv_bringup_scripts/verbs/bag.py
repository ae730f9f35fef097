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
"""``auv bag``: record, play, inspect and repair rosbag2-compatible MCAP files (``ros2 bag``)."""
import datetime
import os
import sys

DESCRIPTION = 'Record, play and inspect rosbag2-compatible MCAP files (like ros2 bag).'
EPILOG = """examples:
  auv bag record -o run.mcap -a                 record every topic until Ctrl-C
  auv bag record -o run.mcap odom setpoint/depth --max-duration 60
  auv bag info run.mcap
  auv bag play run.mcap --rate 2 --topics /odom --clock
  auv bag repair killed.mcap -o fixed.mcap      finish a file a killed recorder left behind
  auv bag play run.mcap --foxglove              replay it to Foxglove too (ws://localhost:8765)
"""


def add_arguments(parser):
    from auv_bringup_scripts import recorder
    from auv_bringup_scripts.nodes import player
    sub = parser.add_subparsers(dest='bag_verb', metavar='<record|play|info|repair>')
    p = sub.add_parser('record', help='record topics into an MCAP file',
                       description='Record topics into an MCAP file until Ctrl-C / SIGTERM.')
    recorder.add_record_arguments(p)
    p = sub.add_parser('play', help='replay an MCAP file with the recorded timing',
                       description='Republish the serialized messages of an MCAP file.')
    player.add_play_arguments(p)
    from auv_bringup_scripts.verbs.bringup import add_foxglove_arguments
    add_foxglove_arguments(p)
    p = sub.add_parser('info', help='summarise an MCAP file',
                       description='Duration, start/end, size, compression, per-topic '
                       'type/count/rate. Exit code 1 if the file is truncated.')
    p.add_argument('path', help='the .mcap file')
    p = sub.add_parser('repair', help='rewrite the readable part of a truncated file',
                       description='Copy every readable message of a truncated MCAP file '
                       '(killed recorder) into a new, finished file.')
    p.add_argument('path', help='the truncated .mcap file')
    p.add_argument('-o', '--output', required=True, help='the repaired .mcap file')
    p.add_argument('--overwrite', action='store_true')
    parser.set_defaults(_bag_parser=parser)


def main(args):
    verb = getattr(args, 'bag_verb', None)
    ros_args = list(getattr(args, 'ros_args', []) or [])
    if verb is None:
        args._bag_parser.print_help(sys.stderr)
        return 2
    if verb == 'record':
        from auv_bringup_scripts import recorder
        return recorder.run_from_args(args, ros_args, 'auv bag record')
    if verb == 'play':
        from auv_bringup_scripts.nodes import player
        config = player.config_from_args(args)
        if getattr(args, 'foxglove', None) is None:
            return player.play(config, ros_args=ros_args)
        return play_with_foxglove(config, args, ros_args)
    if verb == 'info':
        return info(args.path)
    if verb == 'repair':
        return repair(args.path, args.output, args.overwrite)
    return 2


def play_with_foxglove(config, args, ros_args):
    """
    ``auv bag play --foxglove [PORT]``: the bridge node beside the player (its own process, in
    this environment and domain); the replay starts once the server is up, and the bridge is
    stopped after it. Exit code 1 if the bridge cannot serve (e.g. the port is in use).
    """
    import signal
    import subprocess
    import threading
    import time

    from auv_bringup_scripts.foxglove_bridge import DEFAULT_HOST
    from auv_bringup_scripts.nodes import player
    from auv_bringup_scripts.launch.procutil import start_process, stop_process
    argv = [sys.executable, '-P', '-m', 'auv_bringup_scripts.nodes.foxglove_bridge',
            '--port', str(args.foxglove), '--host', args.foxglove_host or DEFAULT_HOST]
    bridge = start_process(argv, stdout=subprocess.PIPE, parent_death_signal=signal.SIGTERM)
    up = threading.Event()

    def echo():  # the bridge's lines on our stdout; the first "serving" line means it is up
        for raw in bridge.stdout:
            line = raw.decode(errors='replace')
            sys.stdout.write(line)
            sys.stdout.flush()
            if 'serving ws://' in line:
                up.set()
    reader = threading.Thread(target=echo, daemon=True)
    reader.start()
    try:
        deadline = time.monotonic() + 60.0
        while not up.wait(0.1):
            if bridge.poll() is not None or time.monotonic() > deadline:
                print('auv bag play: the Foxglove bridge did not start (see above)',
                      file=sys.stderr)
                return 1
        return player.play(config, ros_args=ros_args)
    finally:
        stop_process(bridge)
        reader.join(timeout=2)


# ---------------------------------------------------------------------------------- info

def _size(n):
    for unit in ('B', 'KiB', 'MiB', 'GiB'):
        if n < 1024 or unit == 'GiB':
            return f'{n:.1f} {unit}' if unit != 'B' else f'{n} B'
        n /= 1024
    return f'{n} B'


def _stamp(ns):
    if ns is None:
        return 'n/a'
    dt = datetime.datetime.fromtimestamp(ns // 10 ** 9, tz=datetime.timezone.utc)
    return f'{dt:%b %d %Y %H:%M:%S}.{ns % 10 ** 9:09d} UTC ({ns // 10 ** 9}.{ns % 10 ** 9:09d})'


def _status(s):
    parts = []
    if s.damaged:
        lost = s.lost_messages
        parts.append(f'DAMAGED - {len(s.damaged)} corrupt chunk(s) skipped'
                     + ('' if lost is None else f', {lost} messages lost'))
    if s.truncated:
        parts.append(f'TRUNCATED - {s.problem}')
    return '; '.join(parts) + '; summary of the readable part' if parts else 'complete'


def damage_message(verb, s, consequence):
    """
    The stderr lines for a file with corrupt chunks: each chunk, then what happens now and
    how to keep the readable part.
    """
    lines = [f'{verb}: {d.describe(s.path)}' for d in s.damaged]
    lines.append(f'{verb}: {consequence}; `auv bag repair {s.path} -o <fixed.mcap>` copies '
                 'every readable message into a new file')
    return '\n'.join(lines)


def format_info(s):
    """The text of ``auv bag info`` for a :class:`~auv_bringup_scripts.bag.reader.BagSummary`."""
    lines = [
        f'Files:             {s.path}',
        f'Bag size:          {_size(s.size)}',
        f'Storage id:        mcap (profile {s.profile or "?"}, library {s.library or "?"})',
        'Status:            ' + _status(s),
        f'Duration:          {s.duration_ns / 1e9:.9f}s',
        f'Start:             {_stamp(s.start_ns)}',
        f'End:               {_stamp(s.end_ns)}',
        f'Messages:          {s.message_count}',
        f'Compression:       {", ".join(s.compression) or "none"} ({s.chunk_count} chunks)',
    ]
    topics = sorted(s.topics.values(), key=lambda t: t.name)
    if not topics:
        lines.append('Topic information: (none)')
    width = max([len(t.name) for t in topics] + [1])
    twidth = max([len(t.type) for t in topics] + [1])
    for i, t in enumerate(topics):
        head = 'Topic information: ' if i == 0 else ' ' * 19
        lines.append(f'{head}Topic: {t.name:<{width}} | Type: {t.type or "(unknown)":<{twidth}} | '
                     f'Count: {t.count:>7} | Rate: {t.rate_hz:8.2f} Hz | '
                     'Serialization Format: cdr')
    return '\n'.join(lines)


def info(path):
    from auv_bringup_scripts.bag.errors import BagError
    from auv_bringup_scripts.bag.reader import BagReader
    try:
        s = BagReader(path).summary()
    except BagError as exc:
        print(f'auv bag info: {exc}', file=sys.stderr)
        return 1
    print(format_info(s))
    if s.damaged:
        print(damage_message('auv bag info', s, 'the summary above covers the readable chunks '
                             'only'), file=sys.stderr)
        return 1
    if s.truncated:
        print(f'auv bag info: {path} is truncated ({s.problem}); '
              f'run `auv bag repair {path} -o <fixed.mcap>` to finish it', file=sys.stderr)
        return 1
    return 0


def repair(path, output, overwrite):
    from auv_bringup_scripts.bag.errors import BagError
    from auv_bringup_scripts.bag.repair import salvage
    if os.path.abspath(path) == os.path.abspath(output):
        print('auv bag repair: output must differ from the input', file=sys.stderr)
        return 2
    try:
        n, s = salvage(path, output, overwrite=overwrite)
    except (BagError, ValueError) as exc:  # ValueError: a record the writer refuses (log_time 0)
        print(f'auv bag repair: {exc}', file=sys.stderr)
        return 1
    for d in s.damaged:
        print(f'auv bag repair: dropped: {d.describe(path)}', file=sys.stderr)
    if s.truncated:
        print(f'auv bag repair: dropped: everything after the cut ({s.problem})', file=sys.stderr)
    print(f'auv bag repair: wrote {n} messages to {output}')
    return 0
