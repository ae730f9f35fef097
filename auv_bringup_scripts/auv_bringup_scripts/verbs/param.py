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
``auv param list|get|set|describe|dump|load``: a running node's parameters (``ros2 param``).

Through the standard parameter services of the node (``rcl_interfaces/srv`` ListParameters,
GetParameters, SetParameters, DescribeParameters, via ``rclpy``'s ``AsyncParameterClient``),
with ros2cli's output: ``Double value is: 0.3``, ``Set parameter successful``, ``Setting
parameter failed: <the node's reason>``, ``describe``'s type/description/constraints, and
``dump`` in the ``/<node>: ros__parameters:`` layout that ``load`` and ``--params-file`` read.

Unlike ``ros2 param``, every failure exits 1 (an unknown node, an undeclared parameter, a value
the node refuses), and a value is converted to the declared type where nothing is lost: ``3``
for a double parameter is sent as 3.0, ``nan``/``inf`` as the float (so the node's own check
answers), a dumped file loads back even though it lists read-only parameters (unchanged
read-only values are skipped, not refused).
"""
import math
import re
import sys

from auv_bringup_scripts.argtypes import did_you_mean, positive_float
from auv_bringup_scripts.introspect import call_service, CliError, CliNode, full_node_name, \
    in_namespace, node_names, run_verb, subcommands, wait_for_node

DESCRIPTION = "List, get, set, describe, dump and load a running node's parameters (like ros2 " \
              'param).'
EPILOG = """examples:
  auv param list /depth_controller
  auv param get /depth_controller omega_c
  auv param set /depth_controller omega_c 0.4     # the node's reason and exit 1 if refused
  auv param describe /depth_controller omega_c
  auv param dump /depth_controller > depth.yaml
  auv param load /depth_controller depth.yaml
  auv param get depth_controller omega_c --ns /auv1   # relative names resolve in --ns"""

SERVICE_TIMEOUT = 5.0

#: rcl_interfaces/msg/ParameterType -> ros2 param's type names (describe, list --param-type).
TYPE_NAMES = {0: 'not set', 1: 'boolean', 2: 'integer', 3: 'double', 4: 'string',
              5: 'byte array', 6: 'boolean array', 7: 'integer array', 8: 'double array',
              9: 'string array'}
#: ros2 param get's labels.
_GET_LABELS = {1: 'Boolean value is:', 2: 'Integer value is:', 3: 'Double value is:',
               4: 'String value is:', 5: 'Byte values are:', 6: 'Boolean values are:',
               7: 'Integer values are:', 8: 'Double values are:', 9: 'String values are:'}
_DOUBLE, _STRING, _DOUBLE_ARRAY = 3, 4, 8


# ---------------------------------------------------------------------------------- pure core

def python_value(pv):
    """The Python value of a ``ParameterValue`` (``None`` if not set)."""
    from rclpy.parameter import parameter_value_to_python
    v = parameter_value_to_python(pv)
    return [bytes(b)[0] if isinstance(b, bytes) else b for b in v] if pv.type == 5 else v


def format_get(pv, hide_type=False):
    """``ros2 param get``'s line for a ``ParameterValue``."""
    v = python_value(pv)
    if hide_type:
        return str(v)
    if pv.type == 0:
        return 'Parameter not set.'
    return f'{_GET_LABELS[pv.type]} {v}'


def format_descriptor(d):
    """``ros2 param describe``'s block for a ``ParameterDescriptor``."""
    lines = [f'Parameter name: {d.name}', f'  Type: {TYPE_NAMES.get(d.type, d.type)}']
    if d.description:
        lines.append(f'  Description: {d.description}')
    lines.append('  Constraints:')
    if d.read_only:
        lines.append('    Read only: true')
    ranges = list(d.floating_point_range) + list(d.integer_range)
    if ranges:
        r = ranges[0]
        lines += [f'    Min value: {r.from_value}', f'    Max value: {r.to_value}']
        if r.step:
            lines.append(f'    Step: {r.step}')
    if d.additional_constraints:
        lines.append(f'    Additional constraints: {d.additional_constraints}')
    return '\n'.join(lines)


def parse_value(text):
    """
    A command-line value as YAML (``0.4`` float, ``3`` int, ``true``, ``[1, 2]``), else the
    text itself, as ``ros2 param set`` reads it.
    """
    import yaml
    try:
        v = yaml.safe_load(text)
    except yaml.YAMLError:
        return text
    if v is None or isinstance(v, dict):
        return text
    if isinstance(v, list):
        kinds = {type(x) for x in v}
        if not kinds <= {bool, int, float, str} or (len(kinds) > 1 and kinds != {int, float}):
            return text  # a mixed list is no parameter type: the text, as ros2 param does
    return v


def _non_finite(value):
    """``nan``/``inf`` text (``.nan``, ``-inf``, ``Infinity``) as the float; else ``value``."""
    if isinstance(value, str) and value.strip().lower().lstrip('+-.') in ('nan', 'inf',
                                                                          'infinity'):
        return float(value.strip().replace('.', ''))
    return value


def coerce(value, declared_type, text=None, dynamic=False):
    """
    ``value`` converted to the declared parameter type where nothing is lost.

    int -> float and ``nan``/``inf`` text -> float for doubles (so the node, not a type error,
    answers a NaN); ints -> floats in double arrays; for a string parameter the typed ``text``
    as it was written (``auv param set /n name 12`` sets ``'12'``). Anything else is returned
    unchanged, and the node refuses a wrong type with its reason. A ``dynamic`` (dynamically
    typed) parameter, e.g. a controller gain that takes ``auto`` or a number, keeps the type the
    value was read with (its declared type is only the current value's), ``nan``/``inf`` text
    as the float.
    """
    if dynamic:
        return _non_finite(value)
    if declared_type == _DOUBLE:
        if isinstance(value, int) and not isinstance(value, bool):
            return float(value)
        value = _non_finite(value)
    if declared_type == _DOUBLE_ARRAY and isinstance(value, list) and all(
            isinstance(x, (int, float)) and not isinstance(x, bool) for x in value):
        return [float(x) for x in value]
    if declared_type == _STRING and text is not None and not isinstance(value, str):
        return text
    return value


def parameter_msg(name, value, declared_type=None):
    """
    An ``rcl_interfaces/msg/Parameter`` for a Python value (empty lists take the declared
    array type); ``CliError`` for a value no parameter can hold.
    """
    from rclpy.parameter import Parameter
    try:
        if value == [] and declared_type in (5, 6, 7, 8, 9):
            return Parameter(name, Parameter.Type(declared_type), []).to_parameter_msg()
        return Parameter(name, value=value).to_parameter_msg()
    except (TypeError, ValueError) as exc:
        raise CliError(f'{name}: {value!r} is not a parameter value ({exc})') from None


def insert_dotted(tree, name, value):
    """``tree['a']['b'] = value`` for the parameter ``a.b`` (ros2 param dump's nesting)."""
    head, dot, rest = name.partition('.')
    if dot:
        insert_dotted(tree.setdefault(head, {}), rest, value)
    else:
        tree[name] = value


def dump_text(full_name, values):
    """The ``/<node>: ros__parameters:`` YAML of ``{name: value}`` (sorted, as ros2 param dump)."""
    import yaml
    tree = {}
    for name in sorted(values):
        insert_dotted(tree, name, values[name])
    return yaml.safe_dump({full_name: {'ros__parameters': tree}}, default_flow_style=False)


# ------------------------------------------------------------------------------ rclpy shell

def _target(node, args):
    """Fully qualified name of ``args.node_name``, waited for; ``CliError`` 'Node not found'."""
    full = full_node_name(args.node_name, args.ns)
    if not wait_for_node(node, full, args.timeout):
        known = ', '.join(node_names(node)) or 'none'
        raise CliError(f'Node not found: {full} (nodes: {known})')
    return full


def _client(node, full):
    from rclpy.parameter_client import AsyncParameterClient
    client = AsyncParameterClient(node, full)
    if not client.wait_for_services(timeout_sec=SERVICE_TIMEOUT):
        raise CliError(f'{full} offers no parameter services (waited {SERVICE_TIMEOUT:g} s)')
    return client


def _call(node, request, full, service):
    return call_service(node, request, SERVICE_TIMEOUT, f'{full}/{service}')


def _list_names(node, client, full):
    resp = _call(node, lambda: client.list_parameters(), full, 'list_parameters')
    return sorted(resp.result.names)


def _describe(node, client, full, names):
    """{name: descriptor}; ``CliError`` for names the node has not declared."""
    declared = set(_list_names(node, client, full))
    missing = [n for n in names if n not in declared]
    if missing:
        raise CliError(f"parameter {', '.join(repr(n) for n in missing)} is not declared on "
                       f'{full} (see: auv param list {full})')
    resp = _call(node, lambda: client.describe_parameters(list(names)), full,
                 'describe_parameters')
    return {d.name: d for d in resp.descriptors}


def _values(node, client, full, names):
    resp = _call(node, lambda: client.get_parameters(list(names)), full, 'get_parameters')
    return dict(zip(names, resp.values))


def cmd_list(node, args):
    rx = re.compile(args.filter) if args.filter else None
    if args.node_name:
        targets = [_target(node, args)]
    else:
        targets = [n for n in node_names(node) if in_namespace(n, args.ns)]
    for full in targets:
        try:
            client = _client(node, full)
            names = _list_names(node, client, full)
        except CliError as exc:
            if args.node_name:
                raise
            print(f'{full}: {exc}', file=sys.stderr)
            continue
        names = [n for n in names if rx is None or rx.search(n)]
        if not args.node_name and names:
            print(f'{full}:')
        types = {}
        if args.param_type and names:
            types = {n: TYPE_NAMES.get(d.type, d.type)
                     for n, d in _describe(node, client, full, names).items()}
        for n in names:
            print(f'  {n} (type: {types[n]})' if args.param_type else f'  {n}')
    return 0


def cmd_get(node, args):
    full = _target(node, args)
    client = _client(node, full)
    _describe(node, client, full, [args.parameter_name])
    print(format_get(_values(node, client, full, [args.parameter_name])[args.parameter_name],
                     args.hide_type))
    return 0


def cmd_set(node, args):
    full = _target(node, args)
    client = _client(node, full)
    d = _describe(node, client, full, [args.parameter_name])[args.parameter_name]
    value = coerce(parse_value(args.value), d.type, text=args.value, dynamic=d.dynamic_typing)
    msg = parameter_msg(args.parameter_name, value, d.type)
    result = _call(node, lambda: client.set_parameters([msg]), full,
                   'set_parameters').results[0]
    if result.successful:
        print('Set parameter successful' + (f': {result.reason}' if result.reason else ''))
        return 0
    print('Setting parameter failed' + (f': {result.reason}' if result.reason else ''),
          file=sys.stderr)
    return 1


def cmd_describe(node, args):
    full = _target(node, args)
    client = _client(node, full)
    descs = _describe(node, client, full, args.parameter_names)
    print('\n'.join(format_descriptor(descs[n]) for n in args.parameter_names))
    return 0


def cmd_dump(node, args):
    full = _target(node, args)
    client = _client(node, full)
    names = _list_names(node, client, full)
    values = {n: python_value(v) for n, v in _values(node, client, full, names).items()}
    print(dump_text(full, values), end='')
    return 0


def _same(a, b):
    """Equal parameter values, NaN equal to NaN (a dumped ``.nan`` loads back unchanged)."""
    if isinstance(a, float) and isinstance(b, float) and math.isnan(a) and math.isnan(b):
        return True
    return a == b


def cmd_load(node, args):
    from auv_bringup_scripts.launch.param_check import (node_parameters, ParameterFileError,
                                                        read_parameter_file)
    try:
        data = read_parameter_file(args.parameter_file)
    except ParameterFileError as exc:
        raise CliError(str(exc)) from None
    full = _target(node, args)
    located = node_parameters(data, full, use_wildcard=not args.no_use_wildcard)
    if not located:
        raise CliError(f'{args.parameter_file}: no section for {full} (sections: '
                       f'{", ".join(map(str, data))})')
    wanted = {name: value for name, (value, _) in located.items()}
    client = _client(node, full)
    declared = set(_list_names(node, client, full))
    known = [n for n in wanted if n in declared]
    descs = _describe(node, client, full, known) if known else {}
    current = _values(node, client, full, known) if known else {}
    failed = 0
    msgs = []
    for name, value in wanted.items():
        if name not in declared:
            print(f'Set parameter {name} failed: not declared on {full}'
                  f'{did_you_mean(name, declared)} ({args.parameter_file}:{located[name][1]})',
                  file=sys.stderr)
            failed += 1
            continue
        value = coerce(value, descs[name].type, dynamic=descs[name].dynamic_typing)
        if descs[name].read_only:
            if _same(value, python_value(current[name])):
                print(f'Set parameter {name} skipped: read-only, value unchanged')
            else:
                print(f'Set parameter {name} failed: read-only (it is '
                      f'{python_value(current[name])!r}, the file says {value!r})',
                      file=sys.stderr)
                failed += 1
            continue
        msgs.append(parameter_msg(name, value, descs[name].type))
    if msgs:
        results = _call(node, lambda: client.set_parameters(msgs), full, 'set_parameters').results
        for m, r in zip(msgs, results):
            tail = f': {r.reason}' if r.reason else ''
            if r.successful:
                print(f'Set parameter {m.name} successful{tail}')
            else:
                print(f'Set parameter {m.name} failed{tail}', file=sys.stderr)
                failed += 1
    return 1 if failed else 0


def _node_arg(p, optional=False):
    p.add_argument('node_name', nargs='?' if optional else None, metavar='NODE',
                   help='node name, e.g. /depth_controller (relative names resolve in --ns)')
    p.add_argument('--timeout', type=positive_float, default=5.0, metavar='S',
                   help='seconds to wait for the node to appear (default 5)')


def _add_list(p):
    _node_arg(p, optional=True)
    p.add_argument('--filter', metavar='REGEX', help='only parameters matching REGEX')
    p.add_argument('--param-type', action='store_true', help='print the type of each parameter')


def _add_get(p):
    _node_arg(p)
    p.add_argument('parameter_name', metavar='PARAM', help='parameter name')
    p.add_argument('--hide-type', action='store_true', help='print the value only')


def _add_set(p):
    _node_arg(p)
    p.add_argument('parameter_name', metavar='PARAM', help='parameter name')
    p.add_argument('value', metavar='VALUE', help='the value, read as YAML (0.4, 3, true, '
                   '[1.0, 2.0], nan, text)')


def _add_describe(p):
    _node_arg(p)
    p.add_argument('parameter_names', nargs='+', metavar='PARAM', help='parameter names')


def _add_load(p):
    _node_arg(p)
    p.add_argument('parameter_file', metavar='FILE',
                   help='YAML in the "/<node>: ros__parameters:" layout (e.g. from dump)')
    p.add_argument('--no-use-wildcard', action='store_true',
                   help="ignore the file's /** (wildcard) sections")


VERBS = {
    'list': ('list the parameters of one node or of every node', _add_list, cmd_list),
    'get': ('print the value of a parameter', _add_get, cmd_get),
    'set': ("set a parameter (the node's reason and exit 1 if it refuses)", _add_set, cmd_set),
    'describe': ('type, description and range of parameters', _add_describe, cmd_describe),
    'dump': ('every parameter of a node as a parameter file (stdout)', _node_arg, cmd_dump),
    'load': ('set the parameters of a parameter file on a running node', _add_load, cmd_load),
}


def add_arguments(parser):
    subcommands(parser, 'param_verb', [(n, h, a) for n, (h, a, _) in VERBS.items()])


def main(args):
    fn = VERBS[args.param_verb][2]

    def run(a):
        with CliNode(a, discover=not a.node_name) as node:
            return fn(node, a)
    return run_verb(f'auv param {args.param_verb}', run, args)
