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
``auv node list|info``: the nodes of the running graph (like ``ros2 node``).

``list`` prints the fully qualified names (``-a`` hidden ones too, ``-c`` the count);
``info NODE`` its subscribers, publishers, service servers and clients, action servers and
clients with their types, in ``ros2 node info``'s layout.
"""
import sys

from auv_bringup_scripts.argtypes import positive_float
from auv_bringup_scripts.introspect import CliError, CliNode, full_node_name, in_namespace, \
    node_names, run_verb, split_node_name, subcommands, wait_for_node

DESCRIPTION = 'List the nodes of the graph and show what each one offers (like ros2 node).'
EPILOG = """examples:
  auv node list
  auv node info /depth_controller
  auv node info plant --ns /auv1"""


def format_section(title, names_and_types, include_hidden=False):
    """One ``ros2 node info`` section: the title, then ``    name: type, type`` lines."""
    from rclpy.topic_or_service_is_hidden import topic_or_service_is_hidden
    lines = [f'  {title}:']
    lines += [f'    {n}: {", ".join(t)}' for n, t in sorted(names_and_types)
              if include_hidden or not topic_or_service_is_hidden(n)]
    return lines


def cmd_list(node, args):
    names = [n for n in node_names(node, include_hidden=args.all) if in_namespace(n, args.ns)]
    if args.count_nodes:
        print(len(names))
        return 0
    if len(set(names)) < len(names):
        print('WARNING: Be aware that there are nodes in the graph that share an exact name, '
              'which can have unintended side effects.', file=sys.stderr)
    for n in names:
        print(n)
    return 0


def cmd_info(node, args):
    from rclpy.action import get_action_client_names_and_types_by_node, \
        get_action_server_names_and_types_by_node
    full = full_node_name(args.node_name, args.ns)
    if not wait_for_node(node, full, args.timeout):
        raise CliError(f"Unable to find node '{full}' (nodes: "
                       f"{', '.join(node_names(node)) or 'none'})")
    count = node_names(node, include_hidden=True).count(full)
    if count > 1:
        print(f'There are {count} nodes in the graph with the exact name "{full}". You are '
              'seeing information about only one of them.', file=sys.stderr)
    ns, name = split_node_name(full)
    hidden = args.include_hidden
    sections = [
        ('Subscribers', node.get_subscriber_names_and_types_by_node(name, ns)),
        ('Publishers', node.get_publisher_names_and_types_by_node(name, ns)),
        ('Service Servers', node.get_service_names_and_types_by_node(name, ns)),
        ('Service Clients', node.get_client_names_and_types_by_node(name, ns)),
        ('Action Servers', get_action_server_names_and_types_by_node(node, name, ns)),
        ('Action Clients', get_action_client_names_and_types_by_node(node, name, ns)),
    ]
    lines = [full]
    for title, items in sections:
        lines += format_section(title, items, hidden)
    print('\n'.join(lines))
    return 0


def _add_list(p):
    p.add_argument('-a', '--all', action='store_true', help='hidden nodes too')
    p.add_argument('-c', '--count-nodes', action='store_true', help='print the count only')


def _add_info(p):
    p.add_argument('node_name', metavar='NODE',
                   help='node name, e.g. /depth_controller (relative names resolve in --ns)')
    p.add_argument('--include-hidden', action='store_true',
                   help='hidden topics, services and actions too')
    p.add_argument('--timeout', type=positive_float, default=5.0, metavar='S',
                   help='seconds to wait for the node to appear (default 5)')


VERBS = {
    'list': ('list the nodes of the graph', _add_list, cmd_list),
    'info': ('subscribers, publishers, services and actions of a node', _add_info, cmd_info),
}


def add_arguments(parser):
    subcommands(parser, 'node_verb', [(n, v[0], v[1]) for n, v in VERBS.items()])


def main(args):
    fn = VERBS[args.node_verb][2]

    def run(a):
        with CliNode(a) as node:
            return fn(node, a)
    return run_verb(f'auv node {args.node_verb}', run, args)
