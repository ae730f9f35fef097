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
argparse ``type=`` validators shared by every ``auv`` verb and node CLI (like ros2cli's
``positive_int``/``positive_float``): a bad value fails at parse time, before any node exists,
with a message that says what was expected. :func:`node_main` is the command line of the node
executables that have options of their own (recorder, player, foxglove_bridge).
"""
import argparse
import math
import re
import sys

__all__ = ['ArgumentParser', 'positive_int', 'positive_float', 'nonnegative_float', 'domain_id',
           'port_number', 'did_you_mean', 'assignment', 'yaml_value', 'split_ros_args',
           'node_main', 'doc_summary']

#: What argparse should read as a negative number, not an option: ``-5``, ``-0.5``, ``-.5``,
#: ``-1e6``, ``-2.5E-3``, ``-inf``, ``-Infinity``, ``-nan`` (argparse itself knows only ``-5`` and
#: ``-0.5``, so ``auv setpoint heading -inf`` ended in "the following arguments are required").
NEGATIVE_NUMBER = re.compile(r'^-(?:(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?|inf|infinity|nan)$',
                             re.IGNORECASE)


class ArgumentParser(argparse.ArgumentParser):
    """
    ``argparse.ArgumentParser`` that takes every float spelling of a negative number
    (:data:`NEGATIVE_NUMBER`) as a value wherever a value is expected; sub-parsers inherit it.
    The value then meets its ``type=`` validator, which gives the real reason ("not finite").
    """

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        # argparse has no public hook for this; the attribute exists in 3.8 .. 3.13
        self._negative_number_matcher = NEGATIVE_NUMBER


def _number(text, kind=float):
    try:
        return kind(text)
    except ValueError:
        what = 'an integer' if kind is int else 'a number'
        raise argparse.ArgumentTypeError(f'{text!r} is not {what}') from None


def positive_int(text):
    """An integer >= 1."""
    n = _number(text, int)
    if n < 1:
        raise argparse.ArgumentTypeError(f'must be >= 1, got {n}')
    return n


def positive_float(text):
    """A finite number > 0."""
    x = _number(text)
    if not math.isfinite(x) or x <= 0.0:
        raise argparse.ArgumentTypeError(f'must be a finite number > 0, got {text}')
    return x


def nonnegative_float(text):
    """A finite number >= 0."""
    x = _number(text)
    if not math.isfinite(x) or x < 0.0:
        raise argparse.ArgumentTypeError(f'must be a finite number >= 0, got {text}')
    return x


def domain_id(text):
    """A ROS domain id, 0..232."""
    n = _number(text, int)
    if not 0 <= n <= 232:
        raise argparse.ArgumentTypeError(f'ROS domain ids are 0..232, got {n}')
    return n


def port_number(text):
    """A TCP port, 0..65535 (0: any free port)."""
    n = _number(text, int)
    if not 0 <= n <= 65535:
        raise argparse.ArgumentTypeError(f'ports are 0..65535, got {n}')
    return n


def did_you_mean(word, choices):
    """`` (did you mean X?)`` for the closest of ``choices`` to a mistyped ``word``, else ''."""
    import difflib
    choices = [str(c) for c in choices]
    close = difflib.get_close_matches(str(word), choices, n=1, cutoff=0.6) or sorted(
        c for c in choices if c.startswith(str(word) + '_'))[:1]  # depth -> depth_controller
    return f' (did you mean {close[0]}?)' if close else ''


def yaml_value(text):
    """
    A command-line value read as YAML, as ``--ros-args -p`` does (numbers like ``1e9``
    included, see :mod:`auv_msgs_py.yaml_numbers`); unparsable YAML is kept as the string.
    """
    import yaml

    from auv_msgs_py.yaml_numbers import safe_load
    if not text.strip():
        return ''
    try:
        return safe_load(text)
    except yaml.YAMLError:
        return text


#: ``SCOPE.PARAM:=VALUE`` (the ROS ``-p`` spelling) or ``SCOPE.PARAM=VALUE``.
_ASSIGNMENT = re.compile(r'^([A-Za-z][A-Za-z0-9_]*|\*)\.([A-Za-z_][\w.]*?)(:=|=)(.*)$')


def assignment(text):
    """
    ``--set`` of every verb: ``SCOPE.PARAM:=VALUE`` or ``SCOPE.PARAM=VALUE`` ->
    ``(scope, param, value)``; SCOPE is a node (``auv bringup``: ``depth_controller``, ``*``)
    or a loop (``auv sim``: ``depth``, also ``depth_controller``). The verb checks the scope and
    the parameter against the declared parameters.
    """
    m = _ASSIGNMENT.match(text)
    if not m:
        raise argparse.ArgumentTypeError(
            f'{text!r} is not NODE.PARAM:=VALUE (e.g. depth_controller.omega_c:=0.3; '
            'PARAM=VALUE works too)')
    value = yaml_value(m.group(4))
    if value is None or isinstance(value, dict):
        raise argparse.ArgumentTypeError(f'{text!r}: the value must be a number, bool, string '
                                         'or list')
    return m.group(1), m.group(2), value


def doc_summary(doc):
    """
    The first line of a docstring's text (the docstrings open with a line break, ament_pep257's
    D213): the ``--help`` description of the project's executables.
    """
    return doc.strip().splitlines()[0]


def split_ros_args(argv):
    """
    ``(own, ros)``: the arguments before ``--ros-args`` and the ROS arguments from it on
    (everything after ``--ros-args`` belongs to rcl: ``auv run pkg exe --ros-args -p x:=1``).
    """
    argv = list(argv)
    if '--ros-args' not in argv:
        return argv, []
    i = argv.index('--ros-args')
    return argv[:i], argv[i:]


def node_main(prog, doc, add_arguments, run, argv=None, **parser_kwargs):
    """
    Parse a node executable's own options and return ``run(args, ros_args)``.

    The arguments before ``--ros-args`` (``argv``, default ``sys.argv[1:]``) go to an
    ``argparse`` parser named ``prog``, described by :func:`doc_summary` of ``doc`` and filled by
    ``add_arguments(parser)`` (``parser_kwargs``: e.g. ``formatter_class``); the rest go to rcl
    (:func:`split_ros_args`). ``--help`` gives 0 and a usage error 2, returned, not raised.
    """
    argv, ros_args = split_ros_args(sys.argv[1:] if argv is None else argv)
    parser = argparse.ArgumentParser(prog=prog, description=doc_summary(doc), **parser_kwargs)
    add_arguments(parser)
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:
        return int(exc.code or 0)
    from auv_msgs_py import transport
    transport.use_loopback()  # before the node's participant: the transport module says why
    return run(args, ros_args)
