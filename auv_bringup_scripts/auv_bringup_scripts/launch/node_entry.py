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
One ``nodes.NAME`` section of a system file -> a validated :class:`NodeEntry` (pure).

:func:`read_node` reads what a node section says (what to run, its run policy, its parameters,
parameter files, remaps and readiness) into a :class:`NodeEntry`, every problem going to the
file's :class:`~auv_bringup_scripts.yaml_lines.Checker` with its key and line; the simple keys
are the rows of :data:`~auv_bringup_scripts.launch.system_file.NODE`.
:func:`check_parameters` then checks the parameters of every entry, with the command line's
``--set``, against the node's declarations. Turning entries into processes, per vehicle and
namespace, is :mod:`auv_bringup_scripts.launch.processes`' business.
"""
from dataclasses import dataclass, field
import math
import os
import re
import sys

from auv_bringup_scripts.launch import system_file as sf
from auv_bringup_scripts.yaml_lines import LineMap, LineSeq

import yaml

__all__ = ['NodeEntry', 'read_node', 'read_policy', 'check_parameters', 'format_param']

_SUBST_RE = re.compile(r'\$\(find-pkg-share ([A-Za-z][A-Za-z0-9_]*)\)')
_TOPIC_RE = re.compile(r'^/?[A-Za-z~][\w/]*$')
_FIELD_RE = re.compile(r'^[a-z_][a-z0-9_]*(\.[a-z_][a-z0-9_]*)*$')
_PARAM_RE = re.compile(r'^[A-Za-z_][\w.]*$')
_ENV_RE = re.compile(r'^[A-Za-z_][A-Za-z0-9_]*$')


@dataclass
class NodeEntry:
    """What one ``nodes.NAME`` section asks for, validated (``None`` fields were refused)."""

    name: str                   #: the section's key, the process label
    line: int                   #: its line in the system file
    node_name: str              #: ROS node name (``node_name``, default ``name``)
    package: str = ''
    executable: str = ''
    prefix: list = None         #: argv of the program (resolved entry point or ``command``)
    policy: dict = field(default_factory=dict)   #: :data:`system_file.POLICY` values, ``env``
    scope: str = 'vehicle'      #: ``vehicle`` (one per vehicle namespace) or ``global``
    namespace: str = ''         #: fixed namespace of a global node
    initial_position: bool = False
    ready_topic: str = ''
    ready_match: tuple = ()     #: ``((field, value), ...)``
    args: list = field(default_factory=list)
    params_files: list = field(default_factory=list)      #: resolved paths, in order
    params_file_keys: list = field(default_factory=list)  #: ``(line, key)`` naming each file
    parameters: dict = field(default_factory=dict)        #: ``parameters:`` (then ``--set``)
    parameter_lines: dict = field(default_factory=dict)   #: parameter -> its line
    remaps: list = field(default_factory=list)            #: ``[(from, to), ...]``


def format_param(value):
    """A ``-p name:=value`` value written as rcl parses it (YAML), e.g. ``1.0``, ``'10'``."""
    if isinstance(value, bool):
        return 'true' if value else 'false'
    if isinstance(value, float):
        return repr(value)
    if isinstance(value, int):
        return str(value)
    text = yaml.safe_dump(_plain(value), default_flow_style=True, width=10 ** 6).strip()
    if text.endswith('\n...'):
        text = text[:-4]
    return text.removesuffix('...').strip()


def _plain(v):
    if isinstance(v, dict):
        return {k: _plain(x) for k, x in v.items()}
    if isinstance(v, list):
        return [_plain(x) for x in v]
    return v


def _expand(text, share_dir):
    """``$(find-pkg-share pkg)`` -> the package's share directory (LookupError if unknown)."""
    return _SUBST_RE.sub(lambda m: share_dir(m.group(1)), text)


def read_policy(ck, m, prefix, base):
    """
    The run policy that mapping ``m`` (``defaults`` or a node) gives over ``base``: the
    :data:`system_file.POLICY` rows, and ``env`` merged over the base's.
    """
    out = sf.read_simple(sf.POLICY, ck, m, prefix)
    env = ck.mapping(m, 'env', prefix)
    if env is not None:
        good = {}
        for k, val in env.items():
            where = (ck.line_of(env, k), f'{prefix}env.{k}')
            if not isinstance(k, str) or not _ENV_RE.match(k):
                ck.fail(*where, 'not a valid variable name')
            elif k in ('ROS_DOMAIN_ID', 'ROS_AUTOMATIC_DISCOVERY_RANGE'):
                ck.fail(*where, 'set by bringup (use --domain-id); discovery stays on localhost')
            elif isinstance(val, (dict, list)) or val is None:
                ck.fail(*where, f'must be a scalar, got {val!r}')
            else:
                good[k] = format_param(val) if isinstance(val, bool) else str(val)
        out['env'] = {**base.get('env', {}), **good}
    return out


def read_node(ck, nodes, name, defaults, resolver, share_dir, base_dir):
    """
    The :class:`NodeEntry` of ``nodes[name]``, or None when the section is disabled or not a
    node at all. ``defaults`` is the run policy of the ``defaults`` section; ``resolver``,
    ``share_dir`` and ``base_dir`` as :func:`~auv_bringup_scripts.launch.processes.build_specs`
    takes them.
    """
    node = nodes[name]
    line = ck.line_of(nodes, name)
    prefix = f'nodes.{name}.'
    if not isinstance(name, str) or not sf.NAME_RE.match(name):
        ck.fail(line, f'nodes.{name}',
                'node names are letters, digits and _, starting with a letter')
        return None
    if not isinstance(node, dict):
        ck.fail(line, f'nodes.{name}',
                f'must be a mapping with package and executable, got {node!r}')
        return None
    ck.unknown_keys(node, sf.names(sf.NODE), prefix)
    own = {k.name: k for k in sf.NODE_OWN}
    if own['enabled'].read(ck, node, prefix) is False:
        return None
    entry = NodeEntry(name=name, line=line,
                      node_name=own['node_name'].read(ck, node, prefix, name))
    _read_program(ck, node, prefix, entry, own, resolver, share_dir, base_dir)
    entry.policy = {**defaults, **read_policy(ck, node, prefix, defaults)}
    entry.scope = own['scope'].read(ck, node, prefix)
    entry.namespace = own['namespace'].read(ck, node, prefix)
    if entry.namespace and entry.scope != 'global':
        ck.fail(ck.line_of(node, 'namespace'), f'{prefix}namespace',
                'only global nodes have a fixed namespace (vehicle nodes take --ns)')
    entry.initial_position = own['initial_position'].read(ck, node, prefix)
    _read_readiness(ck, node, prefix, entry)
    args = node.get('args', [])
    if not isinstance(args, list) or not all(isinstance(a, (str, int, float)) and
                                             not isinstance(a, bool) for a in args):
        ck.fail(ck.line_of(node, 'args'), f'{prefix}args',
                f'must be a list of strings, got {args!r}')
        args = []
    entry.args = [str(a) for a in args]
    _read_params_files(ck, node, prefix, entry, share_dir, base_dir)
    _read_parameters(ck, node, prefix, entry)
    _read_remaps(ck, node, prefix, entry)
    return entry


def _read_program(ck, node, prefix, entry, own, resolver, share_dir, base_dir):
    """``package`` + ``executable`` (an installed entry point), or a ``command`` list."""
    if 'command' in node:
        # any program, like launch's ExecuteProcess; $(python), $(dirname), $(find-pkg-share p)
        cmd = node['command']
        cline = ck.line_of(node, 'command')
        for key in ('package', 'executable'):
            if key in node:
                ck.fail(ck.line_of(node, key), prefix + key, 'give either command or '
                        'package/executable, not both')
        if not isinstance(cmd, list) or not cmd or not all(isinstance(a, str) and a for a in cmd):
            ck.fail(cline, prefix + 'command', f'must be a non-empty list of strings, got {cmd!r}')
            return
        try:
            entry.prefix = [_expand(a.replace('$(python)', sys.executable)
                                    .replace('$(dirname)', base_dir), share_dir) for a in cmd]
        except LookupError as e:
            ck.fail(cline, prefix + 'command', str(e))
        entry.executable = os.path.basename(cmd[0])
        return
    for key in ('package', 'executable'):
        if key not in node:
            ck.fail(node.line, f'{prefix}{key}', 'missing (or give a command list)')
    entry.package = own['package'].read(ck, node, prefix)
    entry.executable = own['executable'].read(ck, node, prefix)
    if entry.package and entry.executable:
        try:
            entry.prefix = list(resolver(entry.package, entry.executable))
        except LookupError as e:
            ck.fail(ck.line_of(node, 'executable'), f'{prefix}executable', str(e))


def _read_readiness(ck, node, prefix, entry):
    """``ready_topic`` and ``ready_match``: what the node must publish to count as ready."""
    rt = node.get('ready_topic', '')
    if rt is None:
        rt = ''
    if not isinstance(rt, str) or (rt and not _TOPIC_RE.match(rt)):
        ck.fail(ck.line_of(node, 'ready_topic'), f'{prefix}ready_topic',
                f'must be a topic name, got {rt!r}')
        rt = ''
    entry.ready_topic = rt
    match = ck.mapping(node, 'ready_match', prefix, LineMap())
    good = []
    for fname, val in (match or {}).items():
        where = (ck.line_of(match, fname), f'{prefix}ready_match.{fname}')
        if not isinstance(fname, str) or not _FIELD_RE.match(fname):
            ck.fail(*where, 'not a message field name')
        elif isinstance(val, (dict, list)) or val is None:
            ck.fail(*where, f'must be a scalar, got {val!r}')
        else:
            good.append((fname, val))
    if good and not rt:
        ck.fail(ck.line_of(node, 'ready_match'), f'{prefix}ready_match', 'needs a ready_topic')
    entry.ready_match = tuple(good)


def _read_params_files(ck, node, prefix, entry, share_dir, base_dir):
    """``params_file`` / ``params_files``: paths (or ``{path, optional}``) resolved and found."""
    if 'params_file' in node and 'params_files' in node:
        ck.fail(ck.line_of(node, 'params_file'), f'{prefix}params_file',
                'give either params_file or params_files, not both')
    key = 'params_files' if 'params_files' in node else 'params_file'
    raw = node.get(key, [])
    if isinstance(raw, (str, dict)):
        raw = LineSeq([raw])
        raw.item_lines = [ck.line_of(node, key)]
    if not isinstance(raw, list):
        ck.fail(ck.line_of(node, key), prefix + key,
                f'must be a path or a list of paths, got {raw!r}')
        raw = []
    item_lines = getattr(raw, 'item_lines', None) or [ck.line_of(node, key)] * len(raw)
    for i, item in enumerate(raw):
        iline = item_lines[i] if i < len(item_lines) else ck.line_of(node, key)
        ikey = f'{prefix}{key}[{i}]'
        optional = False
        if isinstance(item, dict):
            ck.unknown_keys(item, {'path', 'optional'}, f'{ikey}.')
            optional = ck.boolean(item, 'optional', f'{ikey}.', False)
            item = item.get('path')
        if not isinstance(item, str) or not item:
            ck.fail(iline, ikey, f'must be a file path, got {item!r}')
            continue
        try:
            path = _expand(item, share_dir)
        except LookupError as e:
            ck.fail(iline, ikey, str(e))
            continue
        path = os.path.normpath(os.path.join(base_dir, os.path.expanduser(path)))
        if not os.path.isfile(path):
            if not optional:
                ck.fail(iline, ikey, f'parameter file not found: {path}')
            continue
        entry.params_files.append(path)
        entry.params_file_keys.append((iline, ikey))


def _read_parameters(ck, node, prefix, entry):
    """``parameters:``: name -> a number, bool, string or list (checked against the node later)."""
    params = ck.mapping(node, 'parameters', prefix, LineMap())
    for pname, val in (params or {}).items():
        where = (ck.line_of(params, pname), f'{prefix}parameters.{pname}')
        if not isinstance(pname, str) or not _PARAM_RE.match(pname):
            ck.fail(*where, 'not a valid parameter name')
        elif val is None or isinstance(val, dict):
            ck.fail(*where, f'must be a number, bool, string or list, got {val!r}')
        elif isinstance(val, float) and not math.isfinite(val):
            ck.fail(*where, f'must be finite, got {val!r}')
        else:
            entry.parameters[pname] = val
            entry.parameter_lines[pname] = where[0]


def _read_remaps(ck, node, prefix, entry):
    """``remaps:``: topic -> topic (the node's name and namespace have their own keys)."""
    remaps = ck.mapping(node, 'remaps', prefix, LineMap())
    for src, dst in (remaps or {}).items():
        where = (ck.line_of(remaps, src), f'{prefix}remaps.{src}')
        if not isinstance(src, str) or not isinstance(dst, str) or not src or not dst:
            ck.fail(*where, f'must map a topic name to a topic name, got {src!r}: {dst!r}')
        elif src.startswith('__'):
            ck.fail(*where, 'set namespace/node name with --ns, scope/namespace and node_name')
        else:
            entry.remaps.append((src, dst))


def check_parameters(ck, entries, overrides, namespaces):
    """
    The file's ``parameters:``, the node's parameter files and the ``--set`` overrides of every
    entry, checked against the node's declared parameters
    (:mod:`auv_bringup_scripts.launch.param_check`) before anything runs. A problem in a
    parameter file names the file and its line after the system file's line that lists it.
    """
    from auv_bringup_scripts.launch import param_check
    from auv_bringup_scripts.recorder import resolve_topic
    parsed = param_check.read_parameter_files(  # each file once, however many nodes use it
        [path for entry in entries for path in entry.params_files])
    for entry in entries:
        given, origin, wildcard = {}, {}, set()
        for pname, value in entry.parameters.items():
            given[pname] = value
            origin[pname] = (entry.parameter_lines.get(pname, 0),
                             f'nodes.{entry.name}.parameters.{pname}')
        for node, pname, value in overrides:
            if node in ('*', entry.name):
                given[pname], origin[pname] = value, (0, f'--set {node}.{pname}')
                if node == '*':
                    wildcard.add(pname)
                else:
                    wildcard.discard(pname)
        if entry.scope == 'global':
            full_names = [resolve_topic(entry.node_name, entry.namespace or '/')]
        else:
            full_names = [resolve_topic(entry.node_name, ns) for ns in namespaces]
        where = dict(zip(entry.params_files, entry.params_file_keys))
        files = {path: parsed[path] for path in entry.params_files}
        in_files = param_check.check_files(entry.package, entry.executable, full_names, files)
        for path, line, pname, msg in in_files:
            fline, fkey = where[path]
            ck.fail(fline, fkey, f'{path}:{line}: {pname}: {msg}' if line else f'{path}: {msg}')
        files = {} if in_files else files  # the loop is judged on good files
        for pname, msg, in_file in param_check.check_node(
                entry.package, entry.executable, entry.node_name, given, files,
                wildcard, full_names):
            if in_file:   # a value of a parameter file that the loop refuses
                path, line = in_file
                fline, fkey = where[path]
                ck.fail(fline, fkey, f'{path}:{line}: {pname}: {msg}')
            else:
                ck.fail(*origin.get(pname, (0, f'nodes.{entry.name}')), msg)
    tables = [t for t in (param_check.declarations(e.package, e.executable)
                          for e in entries) if t is not None]
    for node, pname, _ in overrides:
        if node == '*' and tables and not any(pname in t for t in tables):
            ck.fail(0, f'--set *.{pname}', 'no node of this system declares it')
