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
from auv_msgs_py.param_table import check_value, flatten

__all__ = ['declarations', 'check_value', 'check_node', 'LOOP_KINDS']

LOOP_KINDS = ('speed', 'depth', 'heading')
#: Every rclpy node has it.
_BUILTIN = [('use_sim_time', False, 'use /clock as the node clock', None, None, False)]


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


def _file_values(params_files, node_name):
    """
    Parameters of ``node_name`` in ROS parameter files (``/**`` and the node's own section),
    flattened with dots; unreadable files are skipped (the node reports them itself).
    """
    import yaml

    from auv_msgs_py.yaml_numbers import safe_load
    out = {}
    for path in params_files:
        try:
            with open(path, encoding='utf-8') as f:
                doc = safe_load(f)
        except (OSError, yaml.YAMLError, UnicodeDecodeError):
            continue
        if not isinstance(doc, dict):
            continue
        for key, section in doc.items():
            if not isinstance(section, dict) or not isinstance(key, str):
                continue
            if key not in ('/**', node_name) and not key.endswith('/' + node_name):
                continue
            params = section.get('ros__parameters')
            if isinstance(params, dict):
                out.update(flatten(params))  # nested ROS groups -> dotted names
    return out


def check_node(package, executable, node_name, given, params_files=(), wildcard=()):
    """
    Problems ``[(parameter, message)]`` of the parameters ``given`` ({name: value}) to one
    node; names in ``wildcard`` came from ``*.name`` and may be undeclared (rclpy ignores an
    override nobody declares). Empty for a node :func:`declarations` does not know.
    """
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
                                 + did_you_mean(name, table)))
            continue
        held[name], problem = check_value(row, value)
        if problem:
            problems.append((name, problem))
    if not problems and executable in loop_executables():
        problems += _loop_builds(executable.rsplit('_', 1)[0], table, held,
                                 _file_values(params_files, node_name))
    elif not problems and executable == 'plant':
        from auv_model.parameters import check_plant_values
        values = {n: row[1] for n, row in table.items()}
        values.update(_file_values(params_files, node_name))
        values.update(held)
        problems += _refusal(check_plant_values, values, held)
    return problems


def _refusal(check, values, held):
    """``[(parameter or '', reason)]`` of ``check(values)`` raising ValueError, else []."""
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
    return _refusal(lambda v: build_loop(kind, v), values, held)
