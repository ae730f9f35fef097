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
Check node parameters given on the command line (``--set``) or in a system file against what
the nodes declare, before any process starts (``auv bringup``, its ``--dry-run``, ``auv sim``).

The tables are the nodes' own (no copy): :data:`auv_model.parameters.PLANT_PARAMETERS`,
:data:`auv_adrc_controller.runtime.COMMON_PARAMETERS` and
:func:`auv_adrc_controller.runtime.loop_parameters`, rows ``(name, default, description, low,
high, read_only)``. A value is held to what :func:`auv_msgs_py.nodes.shell.declare` and rclpy
enforce at start (the default's type, an integer accepted for a float, ``auto`` or a finite number
for a controller's design value, the inclusive range;
:func:`auv_msgs_py.param_table.check_value`) and to what the node refuses after that (a
non-finite number; a controller's loop must build, which
:func:`~auv_adrc_controller.runtime.build_loop` decides). Without this a typo
(``depth_controller.omega_cc:=0.3``) was ignored by rclpy and ``omega_c:=nan`` made the node
exit at start, three respawns in a row. No rclpy is imported here.
"""
import re

from auv_bringup_scripts.argtypes import did_you_mean
from auv_bringup_scripts.launch.processes import SystemFileError
from auv_bringup_scripts.yaml_lines import load_yaml_with_lines
from auv_msgs_py.param_table import check_value
from auv_msgs_py.yaml_numbers import FileReadError, read_text

__all__ = ['declarations', 'check_value', 'check_node', 'check_files', 'LOOP_KINDS',
           'ParameterFileError', 'read_parameter_file', 'read_parameter_files', 'key_matches',
           'sections', 'node_parameters']

LOOP_KINDS = ('speed', 'depth', 'heading')
#: Every rclpy node has it.
_BUILTIN = [('use_sim_time', False, 'use /clock as the node clock', None, None, False)]
_LAYOUT = 'expected "<node or /**>: ros__parameters: ..."'


class ParameterFileError(SystemFileError):
    """A ROS parameter file is invalid (``file:line: key: message`` for every problem)."""


def declarations(package, executable):
    """
    ``{name: row}`` of a project node's parameters, or None for a node this does not know
    (its parameters are then left to the node).
    """
    if (package, executable) == ('auv_model', 'plant'):
        from auv_model.parameters import PLANT_PARAMETERS
        rows = PLANT_PARAMETERS
    elif package == 'auv_adrc_controller' and executable in loop_executables():
        from auv_adrc_controller.runtime import COMMON_PARAMETERS, loop_parameters
        rows = COMMON_PARAMETERS + loop_parameters(executable.rsplit('_', 1)[0])
    else:
        return None
    return {row[0]: row for row in list(rows) + _BUILTIN}


def loop_executables():
    return tuple(f'{k}_controller' for k in LOOP_KINDS)


# ---------------------------------------------------------------------- ROS parameter files

def read_parameter_file(path):
    """
    A ROS parameter file (``<node or /**>: ros__parameters: {...}``), parsed with the line of
    every key (:func:`auv_bringup_scripts.yaml_lines.load_yaml_with_lines`; ``1e9`` is a
    number, as rcl reads it). :class:`ParameterFileError` ``path:line: reason`` if it cannot be
    read, is not YAML or has not that layout.
    """
    try:
        text = read_text(path)
    except FileReadError as err:
        raise ParameterFileError(path, [(0, '', err.reason)]) from None
    doc = load_yaml_with_lines(text, path, error=ParameterFileError)
    if not isinstance(doc, dict) or not doc:
        raise ParameterFileError(path, [(0, '', f'not a ROS parameter file ({_LAYOUT})')])
    lines = getattr(doc, 'key_lines', {})
    bad = [(lines.get(k, 0), str(k), f'not a ROS parameter section ({_LAYOUT})')
           for k, v in doc.items() if not isinstance(v, dict)
           or not isinstance(v.get('ros__parameters'), dict)]
    if bad:
        raise ParameterFileError(path, bad)
    return doc


def key_matches(key, full_name):
    """
    Whether a parameter-file node key (``/**``, ``/*/plant``, ``plant``, ``/auv1/plant``)
    names the node ``full_name``, as rcl matches it (``*`` one name token, ``**`` any).
    """
    key = key if key.startswith('/') else '/' + key
    rx = ''.join('.*' if tok == '**' else '[^/]*' if tok == '*' else re.escape(tok)
                 for tok in re.split(r'(\*\*|\*)', key))
    return re.fullmatch(rx, full_name) is not None


def _with_lines(mapping, prefix=''):
    """``{dotted name: (value, line)}`` of a nested ``ros__parameters`` mapping."""
    out = {}
    for k, v in mapping.items():
        line = getattr(mapping, 'key_lines', {}).get(k, 0)
        if isinstance(v, dict):
            out.update(_with_lines(v, f'{prefix}{k}.'))
        else:
            out[f'{prefix}{k}'] = (v, line)
    return out


def sections(doc, full_name, use_wildcard=True):
    """
    ``[(key, wildcard, {name: (value, line)})]``: the sections of a parsed parameter file that
    apply to node ``full_name``, wildcard ones (``/**``, ``/*/x``) first and the node's own after
    them, which is the order in which a later value overrides an earlier one.
    """
    keys = [k for k in doc if '*' in str(k)] if use_wildcard else []
    keys += [k for k in doc if '*' not in str(k)]
    return [(k, '*' in str(k), _with_lines(doc[k]['ros__parameters'])) for k in keys
            if key_matches(str(k), full_name)]


def node_parameters(doc, full_name, use_wildcard=True):
    """
    ``{name: (value, line)}`` that node ``full_name`` takes from a parsed parameter file (its own
    section overrides a wildcard one; ``{}`` when none applies); what ``--params-file`` gives it.
    """
    out = {}
    for _, _, values in sections(doc, full_name, use_wildcard):
        out.update(values)
    return out


def read_parameter_files(paths):
    """
    ``{path: parsed file, or the ParameterFileError it raised}`` for ``paths``, in their order,
    each file read once: what :func:`check_files` and :func:`check_node` take.
    """
    out = {}
    for path in paths:
        if path not in out:
            try:
                out[path] = read_parameter_file(path)
            except ParameterFileError as err:
                out[path] = err
    return out


def _file_values(files, full_names):
    """
    ``{name: (value, (path, line))}`` the nodes ``full_names`` take from ``files``
    (:func:`read_parameter_files`; later files and own sections override); unreadable files are
    left out (:func:`check_files` reports them).
    """
    out = {}
    for path, doc in files.items():
        if isinstance(doc, ParameterFileError):
            continue
        for full_name in full_names:
            out.update({name: (value, (path, line))
                        for name, (value, line) in node_parameters(doc, full_name).items()})
    return out


def check_files(package, executable, full_names, files):
    """
    Problems ``[(path, line, parameter, message)]`` of the values the parameter files ``files``
    (:func:`read_parameter_files`) give the nodes ``full_names`` (one node's names in every
    namespace it runs in): an unreadable or
    malformed file, a name the node does not declare in a section of its own (rclpy would ignore
    it; a wildcard section may hold other nodes' parameters), a value the declaration refuses.
    Empty for a node :func:`declarations` does not know.
    """
    table = declarations(package, executable)
    problems = []
    for path, doc in files.items():
        if isinstance(doc, ParameterFileError):
            problems += [(path, line, key, msg) for line, key, msg in doc.errors]
            continue
        if table is None:
            continue
        seen = set()
        for full_name in full_names:
            for key, wildcard, values in sections(doc, full_name):
                for name, (value, line) in values.items():
                    if (key, name) in seen:
                        continue
                    seen.add((key, name))
                    row = table.get(name)
                    if row is None:
                        if not wildcard:
                            problems.append((path, line, name, f'not a parameter of {full_name}'
                                             + did_you_mean(name, table)))
                        continue
                    problem = check_value(row, value)[1]
                    if problem:
                        problems.append((path, line, name, problem))
    order = list(files)
    return sorted(problems, key=lambda p: (order.index(p[0]), p[1]))


def check_node(package, executable, node_name, given, files=None, wildcard=(),
               full_names=None):
    """
    Problems ``[(parameter, message, where)]`` of the parameters ``given`` ({name: value}) to
    one node; names in ``wildcard`` came from ``*.name`` and may be undeclared (rclpy ignores an
    override nobody declares). The loop (or plant) the node would build is checked with the
    values the parameter files ``files`` (:func:`read_parameter_files`) give ``full_names``
    (default ``/node_name``) under ``given``;
    ``where`` is the ``(path, line)`` of a refused value that came from a file, else None (the
    files' own values are :func:`check_files`' to report). Empty for a node
    :func:`declarations` does not know.
    """
    full_names = full_names or ['/' + node_name]
    table = declarations(package, executable)
    if table is None:
        return []
    problems = []
    held = {}
    for name, value in given.items():
        row = table.get(name)
        if row is None:
            if name not in wildcard:
                problems.append((name, f'not a parameter of {node_name}'
                                 + did_you_mean(name, table), None))
            continue
        held[name], problem = check_value(row, value)
        if problem:
            problems.append((name, problem, None))
    if problems:
        return problems
    located = _file_values(files or {}, full_names)
    from_files = {k: v for k, (v, _) in located.items() if k in table and k not in held}
    if executable in loop_executables():
        refused = _loop_builds(executable.rsplit('_', 1)[0], table, held, from_files)
    elif executable == 'plant':
        from auv_model.parameters import check_plant_values
        values = {n: row[1] for n, row in table.items()}
        values.update(from_files)
        values.update(held)
        refused = _refusal(check_plant_values, values, {**from_files, **held})
    else:
        refused = []
    return [(name, msg, located[name][1] if name in from_files else None)
            for name, msg in refused]


def _refusal(check, values, held):
    """
    ``[(parameter or '', reason)]`` of ``check(values)`` raising ValueError, else []; the
    parameter is the one of ``held`` (the values given, not defaults) the reason names first.
    """
    try:
        check(values)
    except ValueError as err:
        text = str(err)
        first = re.split(r'[\s:]', text, maxsplit=1)[0]
        if first in held:  # 'omega_c: nan is not finite'
            return [(first, text[len(first):].lstrip(': ') if text.startswith(first + ':')
                     else text)]
        named = [n for n, v in held.items() if isinstance(v, str) and v and v in text]
        return [(named[0] if named else '', text)]  # '/x.yaml: No such file' names its value
    return []


def _loop_builds(kind, table, held, from_files):
    """The loop the node builds at start from its files and these values, or its refusal."""
    from auv_adrc_controller.runtime import build_loop, loop_parameters
    names = [row[0] for row in loop_parameters(kind)]
    values = {n: table[n][1] for n in names}
    values.update({k: v for k, v in from_files.items() if k in values})
    values.update({k: v for k, v in held.items() if k in values})
    for k, v in values.items():
        if isinstance(v, int) and not isinstance(v, bool) and isinstance(table[k][1], float):
            values[k] = float(v)
    return _refusal(lambda v: build_loop(kind, v), values, {**from_files, **held})
