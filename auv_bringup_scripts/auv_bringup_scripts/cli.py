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
The ``auv`` command: verbs that mirror the ros2 CLI (``run``, ``bringup``, ``setpoint``,
``bag``, ``report``, ``sim``).

Each verb lives in ``auv_bringup_scripts/verbs/<verb>.py`` and provides ``DESCRIPTION`` (one line),
``EPILOG`` (an example), ``add_arguments(parser)`` and ``main(args) -> int``. Validation happens in
argparse ``type=`` functions, so a bad value fails before any node exists; ``main`` returns the
exit code (0 success, 1 runtime failure, 2 usage error) and never calls ``sys.exit`` itself.

Two things hold for every verb and are handled here, once: a negative number (``-5``, ``-1e6``,
``-inf``) is a value, not an option (:class:`~auv_bringup_scripts.argtypes.ArgumentParser`); and
a reader that closes the pipe early (``auv bag info f.mcap | head -1``) ends the command quietly
with exit code 141 (128 + SIGPIPE, what a shell reports for a C tool killed by SIGPIPE).
"""
import sys

try:
    import argparse
    import importlib
    import importlib.util
    import os

    from auv_bringup_scripts.argtypes import ArgumentParser, domain_id, split_ros_args
except KeyboardInterrupt:  # Ctrl-C while Python still loads the command (a slow machine)
    print('auv: interrupted', file=sys.stderr)
    sys.exit(130)

#: verb name -> module, in the order ``auv --help`` lists them.
VERBS = ('run', 'bringup', 'setpoint', 'bag', 'report', 'sim', 'param', 'topic', 'node')


def _available_verbs():
    found = {}
    for verb in VERBS:
        name = f'auv_bringup_scripts.verbs.{verb}'
        if importlib.util.find_spec(name) is not None:
            found[verb] = importlib.import_module(name)
    return found


def build_parser():
    """The full ``auv`` argument parser with one sub-parser per installed verb."""
    parser = ArgumentParser(
        prog='auv',
        description='Run, drive, record and analyse the auv-adrc REMUS 100 simulation.',
        epilog='example: auv bringup   (then, in another shell)   auv setpoint depth 10 --wait',
        formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = parser.add_subparsers(dest='verb', metavar='<verb>')
    for verb, module in _available_verbs().items():
        p = sub.add_parser(verb, help=module.DESCRIPTION, description=module.DESCRIPTION,
                           epilog=getattr(module, 'EPILOG', None),
                           formatter_class=argparse.RawDescriptionHelpFormatter)
        module.add_arguments(p)
        p.set_defaults(_main=module.main)
    return parser


def main(argv=None):
    """Entry point of ``auv``; returns the process exit code."""
    try:
        try:
            return _main(sys.argv[1:] if argv is None else argv)
        finally:  # also after --help (SystemExit): a closed pipe fails here, not at exit
            sys.stdout.flush()
    except KeyboardInterrupt:  # between the parser and the verb (parsing, the domain check)
        print('auv: interrupted', file=sys.stderr)
        return 130
    except BrokenPipeError:
        _silence_stdout()
        return EXIT_BROKEN_PIPE


def _main(argv):
    try:
        parser = build_parser()
    except KeyboardInterrupt:  # Ctrl-C while the verbs are imported: nothing has started
        print('auv: interrupted', file=sys.stderr)
        return 130
    argv, ros_args = split_ros_args(argv)
    args = parser.parse_args(argv)
    args.ros_args = ros_args
    if args.verb is None:
        parser.print_help()
        return 2
    problem = _domain_problem(args)
    if problem:
        print(f'auv {args.verb}: {problem}', file=sys.stderr)
        return 2
    try:
        from auv_msgs_py import transport
        transport.use_loopback()  # for the verbs' own participants (auv_msgs_py.transport)
        return int(args._main(args) or 0)
    except KeyboardInterrupt:
        print(f'auv {args.verb}: interrupted', file=sys.stderr)
        return 130


def _domain_problem(args):
    """
    A ``ROS_DOMAIN_ID`` in the environment that rcl would refuse (with a traceback from deep
    inside rclpy) for a verb that joins the ROS graph; None if fine or not used.
    """
    uses_dds = args.verb in ('run', 'bringup', 'setpoint') or \
        getattr(args, 'bag_verb', None) in ('record', 'play')
    text = os.environ.get('ROS_DOMAIN_ID', '').strip()
    if not uses_dds or not text or getattr(args, 'domain_id', None) is not None:
        return None
    try:
        domain_id(text)
    except argparse.ArgumentTypeError as exc:
        return (f'the environment has ROS_DOMAIN_ID={text!r}: {exc} (unset it'
                + (' or pass --domain-id)' if args.verb == 'bringup' else ')'))
    return None


#: Exit code when stdout's reader went away (128 + SIGPIPE).
EXIT_BROKEN_PIPE = 141


def _silence_stdout():
    """
    Point stdout at /dev/null so the interpreter's final flush cannot raise again (the recipe
    of the Python docs, "Note on SIGPIPE").
    """
    try:
        fd = sys.stdout.fileno()
    except (AttributeError, OSError, ValueError):  # not a real file (captured output)
        return
    devnull = os.open(os.devnull, os.O_WRONLY)
    os.dup2(devnull, fd)
    os.close(devnull)


if __name__ == '__main__':
    sys.exit(main())
