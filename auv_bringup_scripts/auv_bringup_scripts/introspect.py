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
What ``auv param``, ``auv topic`` and ``auv node`` share: their common options, the hidden
rclpy node they look at the graph through, and the graph queries (like ros2cli's ``DirectNode``
and ``ros2node.api``; there is no daemon here, so each command discovers the graph itself).

* Common options, added in one place by :func:`add_common_arguments`: ``--ns`` (relative node and
  topic names resolve in it; ``list`` verbs show only what lies under it), ``--domain-id``
  (default: ``ROS_DOMAIN_ID`` of the shell) and ``--spin-time`` (how long to discover first).
* Isolation as every ``auv`` verb that starts nodes: Fast DDS and localhost-only discovery
  (:data:`auv_bringup_scripts.launch.procutil.ISOLATION`) are forced before rclpy starts.
* The CLI node is hidden (``_auv_cli_<pid>``) and offers no parameter services, so it does not
  appear in ``auv node list`` or ``auv param list``.
"""
import argparse
import os
import time

from auv_bringup_scripts.argtypes import domain_id, nonnegative_float
from auv_bringup_scripts.recorder import resolve_topic
from auv_msgs_py import transport

__all__ = ['add_common_arguments', 'CliNode', 'CliError', 'node_names', 'full_node_name',
           'split_node_name', 'in_namespace', 'wait_for_node', 'call_service', 'run_verb',
           'subcommands']

#: Seconds a list verb discovers before it answers (ros2cli's DirectNode: 0.5 s, but ros2cli
#: usually asks its daemon; a busy machine here needs more).
DEFAULT_SPIN_TIME = 2.0
#: After ``--spin-time``, discovery goes on until the graph has been unchanged this long ...
QUIET_TIME = 0.75
#: ... or this much longer.
EXTRA_TIME = 3.0


class CliError(Exception):
    """A user-facing failure of a verb: printed as ``auv <verb>: error: <text>``, exit 1."""


def _namespace(text):
    from auv_bringup_scripts.verbs.setpoint import namespace
    return namespace(text)


def add_common_arguments(parser):
    """``--ns``, ``--domain-id`` and ``--spin-time`` of every param/topic/node verb."""
    parser.add_argument('--ns', type=_namespace, default=None, metavar='NS',
                        help='namespace that relative node and topic names resolve in, e.g. '
                             '/auv1; list verbs show only what is under it (default: /)')
    parser.add_argument('--domain-id', type=domain_id, default=None, metavar='N',
                        help='ROS_DOMAIN_ID to look at (default: inherited)')
    parser.add_argument('--spin-time', type=nonnegative_float, default=DEFAULT_SPIN_TIME,
                        metavar='S', help='seconds to discover the graph before listing it '
                        f'(there is no daemon; default {DEFAULT_SPIN_TIME:g}), longer while it '
                        f'still changes (up to {EXTRA_TIME:g} s more); verbs that name a node '
                        'or topic wait for it instead (--timeout)')


def full_node_name(name, ns=None):
    """``/ns/name`` of a node given absolutely (``/auv1/plant``) or relative to ``ns``."""
    return resolve_topic(name, ns or '/')


def split_node_name(full):
    """(namespace, name) of a fully qualified node name."""
    ns, _, name = full.rpartition('/')
    return ns or '/', name


def in_namespace(full, ns):
    """Whether the fully qualified ``full`` lies in ``ns`` (``None`` or ``/``: everything)."""
    if ns in (None, '', '/'):
        return True
    return full == ns or full.startswith(ns.rstrip('/') + '/')


def node_names(node, include_hidden=False):
    """Fully qualified names of the nodes in the graph (hidden ones only if asked), sorted."""
    from rclpy.node import HIDDEN_NODE_PREFIX
    out = []
    for name, ns in node.get_node_names_and_namespaces():
        if not name or (name.startswith(HIDDEN_NODE_PREFIX) and not include_hidden):
            continue
        out.append(ns.rstrip('/') + '/' + name)
    return sorted(out)


def wait_for_node(node, full, timeout):
    """Spin ``node`` until ``full`` is in the graph or ``timeout`` s pass; whether it is."""
    import rclpy
    end = time.monotonic() + timeout
    while True:
        if full in node_names(node, include_hidden=True):
            return True
        if time.monotonic() >= end:
            return False
        rclpy.spin_once(node, timeout_sec=0.05)


def call_service(node, request, timeout, what, retry_every=1.5):
    """
    ``request()`` returns a future; spin until it is done and return its result, sending it
    again every ``retry_every`` s without an answer (a server that has not yet matched our
    response reader drops the response -- a race of freshly discovered services; every call of
    these verbs may be repeated). :class:`CliError` naming ``what`` after ``timeout`` s.
    """
    import rclpy
    end = time.monotonic() + timeout
    while True:
        future = request()
        rclpy.spin_until_future_complete(
            node, future, timeout_sec=max(0.0, min(retry_every, end - time.monotonic())))
        if future.done():
            break
        if time.monotonic() >= end:
            raise CliError(f'no answer from {what} within {timeout:g} s')
    if future.exception() is not None:
        raise CliError(f'{what} failed: {future.exception()}')
    return future.result()


def graph_signature(node):
    """What discovery has found so far: nodes, topics with types and endpoint counts."""
    tops = node.get_topic_names_and_types()
    return (tuple(sorted(node.get_node_names_and_namespaces())),
            tuple((n, tuple(t), node.count_publishers(n), node.count_subscribers(n))
                  for n, t in sorted(tops)))


def discover(node, spin_time, quiet=QUIET_TIME, extra=EXTRA_TIME):
    """
    Spin ``spin_time`` s, then on while the graph still changes: until it has been unchanged
    for ``quiet`` s or ``extra`` s more have passed. Fast DDS finds participants first and their
    endpoints a little later, and on a busy machine both trickle in over seconds. A graph with no
    other node yet gets the whole ``extra`` (seen: an empty ``node list`` after 2 s at load 7).
    """
    import rclpy
    t0 = time.monotonic()
    last = graph_signature(node)
    changed = t0
    own = (node.get_name(), node.get_namespace())
    while True:
        now = time.monotonic()
        alone = all((n, ns) == own for n, ns in last[0])
        if now - t0 >= spin_time and ((now - changed >= quiet and not alone)
                                      or now - t0 >= spin_time + extra):
            return
        rclpy.spin_once(node, timeout_sec=0.05)
        sig = graph_signature(node)
        if sig != last:
            last, changed = sig, time.monotonic()


class CliNode:
    """
    ``with CliNode(args) as node:`` -- rclpy up on the chosen domain, a hidden node that has
    spun ``args.spin_time`` s to discover the graph (``discover=False``: not at all, the verb
    waits for what it needs); shut down on exit.
    """

    def __init__(self, args, name=None, discover=True):
        self.args = args
        self.discover = discover
        self.name = name or f'_auv_cli_{os.getpid()}'
        self.node = None

    def __enter__(self):
        import rclpy
        from rclpy.parameter import Parameter

        from auv_bringup_scripts.launch.procutil import ISOLATION
        domain = getattr(self.args, 'domain_id', None)
        os.environ.update(ISOLATION)
        transport.use_loopback()  # (auv_msgs_py.transport)
        if domain is not None:
            os.environ['ROS_DOMAIN_ID'] = str(domain)
        rclpy.init(args=['auv', *(getattr(self.args, 'ros_args', None) or [])])
        try:
            self.node = rclpy.create_node(
                self.name, namespace=getattr(self.args, 'ns', None) or '/',
                start_parameter_services=False,
                parameter_overrides=[Parameter('start_type_description_service', value=False)],
                automatically_declare_parameters_from_overrides=True)
            if self.discover:
                discover(self.node, getattr(self.args, 'spin_time', DEFAULT_SPIN_TIME))
        except BaseException:
            self.__exit__(None, None, None)
            raise
        return self.node

    def __exit__(self, *exc):
        import rclpy
        if self.node is not None:
            self.node.destroy_node()
            self.node = None
        rclpy.try_shutdown()
        return False


def run_verb(label, fn, args):
    """
    Call ``fn(args)``; a :class:`CliError` is printed as ``label: error: ...`` and gives 1,
    Ctrl-C gives 130 (no traceback).
    """
    import sys

    from rclpy.executors import ExternalShutdownException
    try:
        return int(fn(args) or 0)
    except CliError as exc:
        print(f'{label}: error: {exc}', file=sys.stderr)
        return 1
    except (KeyboardInterrupt, ExternalShutdownException):
        return 130


def subcommands(parser, dest, verbs):
    """
    Add one sub-parser per ``(name, help, add_arguments)`` of ``verbs`` (each with the common
    options); returns ``{name: parser}``.
    """
    sub = parser.add_subparsers(dest=dest, metavar='{' + ','.join(v[0] for v in verbs) + '}')
    sub.required = True
    out = {}
    for name, help_text, add in verbs:
        p = sub.add_parser(name, help=help_text, description=help_text,
                           formatter_class=argparse.RawDescriptionHelpFormatter)
        add(p)
        add_common_arguments(p)
        out[name] = p
    return out
