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
The system file as data: ``system.yaml`` -> ``[ProcessSpec, ...]`` (pure: no rclpy, no process).

``auv bringup`` is data first, like a launch file without the launch machinery: this module reads
and validates the system file and returns the exact list of processes to start (argv, environment,
parameter files, respawn policy, readiness); :mod:`auv_bringup_scripts.launch.orchestrate` only
runs that list. Every validation error names the key and the line of the file.

Every key of a system file -- its kind, default, range, unit and meaning -- is a row of the
tables in :mod:`auv_bringup_scripts.launch.system_file`; ``docs/system_file.md`` is generated from
them, and ``config/system.yaml`` is the shipped example.
"""
import collections
from dataclasses import dataclass, field
import os
import sys

from auv_bringup_scripts import paths
from auv_bringup_scripts.argtypes import did_you_mean
from auv_bringup_scripts.launch import system_file as sf
from auv_bringup_scripts.launch.node_entry import check_parameters, format_param, read_node, \
    read_policy
from auv_bringup_scripts.yaml_lines import Checker, FileProblems, LineMap, load_yaml_with_lines
from auv_msgs_py.yaml_numbers import FileReadError, read_text

__all__ = ['ProcessSpec', 'SystemFileError', 'load_system', 'build_specs',
           'default_system_file', 'format_param', 'DEFAULTS', 'DEFAULT_COMPOSE']

#: Policy of a node that the system file does not override (:data:`system_file.POLICY`).
DEFAULTS = sf.policy_defaults()
#: Process-per-node unless the system file or ``--compose`` asks for composed vehicles (the
#: README's "Composed vehicles" says why).
DEFAULT_COMPOSE = sf.key(sf.TOP, 'compose').default


class SystemFileError(FileProblems):
    """A system (or mission) file is invalid; ``errors`` holds ``(line, key, message)`` triples."""


# --------------------------------------------------------------------------- the process list

@dataclass(frozen=True)
class ProcessSpec:
    """One process of a bringup: what to run and how to supervise it."""

    name: str                       #: unique label, the log prefix (``plant``, ``auv2/plant``)
    argv: tuple                     #: full command line, ``--ros-args`` included
    env: dict = field(default_factory=dict)   #: extra environment on top of the isolated one
    params_files: tuple = ()        #: resolved parameter files, in --params-file order
    package: str = ''
    executable: str = ''
    node_name: str = ''             #: ROS node name (``-r __node:=``); '' for non-ROS processes
    namespace: str = '/'            #: ROS namespace of the node
    respawn: bool = True
    respawn_delay: float = 1.0      #: s
    max_respawns: int = 3
    required: bool = False
    ready_topic: str = ''           #: relative topic the node must publish to be ready
    #: ``((field, value), ...)``: only messages on ready_topic whose ``field`` equals (or, for a
    #: list field, contains) ``value`` count -- e.g. a controller's own joint on actuators/cmd
    ready_match: tuple = ()
    ready_timeout: float = 30.0     #: s
    stop_timeout: float = 5.0       #: s between SIGINT and SIGTERM at shutdown
    shutdown_on_exit: bool = False  #: the whole bringup ends when this process exits (mission)
    kind: str = 'node'              #: node | recorder | mission | foxglove | container
    #: the node's own arguments (``argv`` without the executable), for a container
    node_args: tuple = ()
    #: ``kind == 'container'``: the node specs it runs (their readiness is the container's)
    members: tuple = ()

    @property
    def params_file(self):
        """The first parameter file (``None`` if there is none)."""
        return self.params_files[0] if self.params_files else None

    @property
    def targets(self):
        """The node specs whose readiness this process stands for (itself, or its members)."""
        return self.members or (self,)

    @property
    def fqn(self):
        """Fully qualified node name, e.g. ``/auv1/plant``."""
        ns = self.namespace.rstrip('/')
        return f'{ns}/{self.node_name}' if self.node_name else ''

    @property
    def ready_topic_fqn(self):
        if not self.ready_topic:
            return ''
        if self.ready_topic.startswith('/'):
            return self.ready_topic
        return f'{self.namespace.rstrip("/")}/{self.ready_topic}'


def default_system_file():
    """Path of the system file shipped with auv_bringup_scripts."""
    return os.path.join(paths.share_dir('auv_bringup_scripts'), 'config', 'system.yaml')


def load_system(path):
    """Read and parse a system file (validation happens in :func:`build_specs`)."""
    try:
        text = read_text(path, 'system file')
    except FileReadError as e:
        raise SystemFileError(path, [(0, '', e.reason)]) from None
    data = load_yaml_with_lines(text, path, error=SystemFileError)
    return data


def _default_resolver(package, executable):
    return paths.find_executable(package, executable)


def _vehicle_namespaces(namespace, vehicles):
    base = (namespace or '').rstrip('/')
    if base and not base.startswith('/'):
        base = '/' + base
    if vehicles is None:
        return [base or '/']
    return [f'{base}/auv{i}' for i in range(1, vehicles + 1)]


def _label(ns, name, multi):
    if not multi:
        return name
    return f'{ns.strip("/")}/{name}'


def build_specs(system, source='system.yaml', *, namespace=None, vehicles=None, record=None,
                mission=None, exit_when_done=False, resolver=None, share_dir=None,
                log_level=None, base_dir=None, overwrite=False, overrides=(), sim_time=False,
                foxglove=None, foxglove_host=None, compose=None,
                compose_if_unset=DEFAULT_COMPOSE):
    """
    Validate a parsed system file and turn it into the ordered list of processes to run.

    Parameters
    ----------
    system : mapping
        The parsed file (from :func:`load_system` /
        :func:`auv_bringup_scripts.yaml_lines.load_yaml_with_lines`).
    source : str
        File name used in error messages; relative parameter files are resolved against its folder
        (or ``base_dir``).
    namespace : str, optional
        Vehicle namespace (``--ns``); overrides the file's ``namespace``.
    vehicles : int, optional
        ``--vehicles N``: N copies of every vehicle-scoped node in ``<ns>/auv1`` ... ``<ns>/auvN``;
        nodes with ``initial_position: true`` get distinct ``initial_north/east/depth``.
    record : str, optional
        Output file of the recorder (``--record``); the recorder starts first and stops last.
    mission : str, optional
        Mission file (``--mission``): one mission player per vehicle, started last.
    exit_when_done : bool
        The mission players end bringup when they finish.
    log_level : str, optional
        ``--log-level``: the log level of every node and mission player (over the file's).
    base_dir : str, optional
        Folder that relative parameter files and ``$(dirname)`` resolve against (default: the
        folder of ``source``).
    overwrite : bool
        Let the recorder replace an existing ``record`` file.
    overrides : sequence of (node, parameter, value)
        ``--set node.param:=value`` on the command line; ``node`` ``*`` means every node. They
        come after the file's ``parameters`` (and so win).
    sim_time : bool
        ``use_sim_time:=true`` for every node and mission player (the plant publishes /clock).
    foxglove : int, optional
        ``--foxglove PORT``: serve the live Foxglove view on PORT (whatever the file's
        ``foxglove.enabled``).
    foxglove_host : str, optional
        ``--foxglove-host``: the address the live view listens on (over the file's host).
    compose : bool, optional
        ``--compose`` / ``--no-compose``: run each vehicle's composable nodes (plant and
        controllers, :data:`auv_bringup_scripts.nodes.vehicle_container.COMPOSABLE`) as one
        ``vehicle_container`` process; None: the file's ``compose`` key (default
        ``compose_if_unset``).
    compose_if_unset : bool
        Whether vehicles are composed when neither ``compose`` nor the file says (the CLI
        passes ``AUV_COMPOSE``'s value here; default :data:`DEFAULT_COMPOSE`).
    resolver : callable, optional
        ``(package, executable) -> argv prefix``; defaults to the installed entry points.
    share_dir : callable, optional
        ``package -> share directory`` for ``$(find-pkg-share pkg)``; defaults to :mod:`paths`.

    Raises
    ------
    SystemFileError
        Listing every problem as ``file:line: key: message``.

    """
    resolver = resolver or _default_resolver
    share_dir = share_dir or paths.share_dir
    base_dir = base_dir or os.path.dirname(os.path.abspath(source))
    ck = Checker(source, error=SystemFileError)
    if not isinstance(system, dict):
        raise SystemFileError(source, [(getattr(system, 'line', 1), '',
                                        'the system file must be a mapping with a "nodes" key')])
    ck.unknown_keys(system, sf.names(sf.TOP), '')
    sf.key(sf.TOP, 'version').read(ck, system, '')
    defaults = dict(DEFAULTS)
    dmap = ck.mapping(system, 'defaults', '', LineMap())
    if dmap is not None:
        ck.unknown_keys(dmap, sf.names(sf.POLICY), 'defaults.')
        defaults.update(read_policy(ck, dmap, 'defaults.', defaults))
    if vehicles is not None and (not isinstance(vehicles, int) or vehicles < 1):
        ck.fail(0, '--vehicles', f'must be an integer >= 1, got {vehicles!r}')
        vehicles = None
    file_compose = sf.key(sf.TOP, 'compose').read(ck, system, '', bool(compose_if_unset))
    compose = file_compose if compose is None else bool(compose)
    file_ns = sf.key(sf.TOP, 'namespace').read(ck, system, '')
    ns_value = namespace if namespace is not None else file_ns
    if namespace is not None and not sf.NS_RE.match(namespace):
        ck.fail(0, '--ns', f'must be a ROS namespace such as /auv1, got {namespace!r}')
        ns_value = ''
    spacing = {k.name: k.default for k in sf.SPACING}
    vmap = ck.mapping(system, 'vehicles', '', LineMap())
    if vmap:
        ck.unknown_keys(vmap, {'spacing'}, 'vehicles.')
        smap = ck.mapping(vmap, 'spacing', 'vehicles.', LineMap())
        if smap:
            ck.unknown_keys(smap, sf.names(sf.SPACING), 'vehicles.spacing.')
            spacing.update(sf.read_simple(sf.SPACING, ck, smap, 'vehicles.spacing.'))

    nodes = system.get('nodes')
    node_entries = []
    if nodes is None:
        ck.fail(getattr(system, 'line', 1), 'nodes',
                'missing: the system file must list its nodes')
    elif not isinstance(nodes, dict) or not nodes:
        ck.fail(ck.line_of(system, 'nodes'), 'nodes',
                'must be a non-empty mapping of node name -> settings')
    else:
        for name in nodes:
            entry = read_node(ck, nodes, name, defaults, resolver, share_dir, base_dir)
            if entry is not None:
                node_entries.append(entry)

    extras = {}
    for key, table in (('recorder', sf.RECORDER), ('mission_player', sf.MISSION_PLAYER)):
        m = ck.mapping(system, key, '', LineMap())
        extras[key] = {k.name: k.default for k in table}
        extras[key]['line'] = ck.line_of(system, key) if key in system else 0
        if m:
            ck.unknown_keys(m, sf.names(table), f'{key}.')
            extras[key].update(sf.read_simple(table, ck, m, f'{key}.'))
            if key == 'recorder':
                t = m.get('topics', 'all')
                if t != 'all' and not (isinstance(t, list) and t and all(
                        isinstance(x, str) and x for x in t)):
                    ck.fail(ck.line_of(m, 'topics'), 'recorder.topics',
                            f'must be "all" or a list of topic names, got {t!r}')
                else:
                    extras[key]['topics'] = t
    names = {e.name for e in node_entries}
    for node_name, pname, value in overrides:
        if node_name != '*' and node_name not in names:
            ck.fail(0, f'--set {node_name}.{pname}', f'no node {node_name!r} in this system'
                    f'{did_you_mean(node_name, names)} (nodes: {", ".join(sorted(names))}, '
                    'or * for all)')
    namespaces = _vehicle_namespaces(ns_value, vehicles)
    check_parameters(ck, node_entries, overrides, namespaces)
    if sim_time:
        overrides = [('*', 'use_sim_time', True)] + list(overrides)
    for entry in node_entries:
        for node_name, pname, value in overrides:
            if node_name in ('*', entry.name):
                entry.parameters[pname] = value
    mission_params = {p: v for n, p, v in overrides if n == '*'}
    viewer = _foxglove_conf(ck, system, foxglove, foxglove_host)
    ck.raise_if_any()

    multi = vehicles is not None and vehicles > 1
    specs = []
    if record:
        specs.append(_recorder_spec(ck, extras['recorder'], record, namespaces, resolver, defaults,
                                    overwrite, sim_time))
    for index, ns in enumerate(namespaces):       # vehicle by vehicle, each in file order
        for entry in node_entries:
            if entry.scope == 'global':
                if index == 0:
                    specs.append(_node_spec(entry, entry.namespace or '/', entry.name, None,
                                            log_level))
                continue
            initial = None
            if entry.initial_position and multi:
                initial = {'initial_north': index * spacing['north'],
                           'initial_east': index * spacing['east'],
                           'initial_depth': index * spacing['depth']}
            specs.append(_node_spec(entry, ns, _label(ns, entry.name, multi), initial,
                                    log_level))
        if compose:
            specs = _compose_vehicle(ck, specs, ns, multi, resolver)
    if viewer is not None:
        specs.append(_foxglove_spec(ck, viewer, resolver, defaults))
    if mission:
        for ns in namespaces:
            specs.append(_mission_spec(ck, extras['mission_player'], mission, ns,
                                       _label(ns, 'mission_player', multi), resolver,
                                       exit_when_done, defaults, log_level, mission_params))
    ck.raise_if_any()
    dup = {n for n, k in collections.Counter(s.name for s in specs).items() if k > 1}
    if dup:
        raise SystemFileError(source, [(0, 'nodes', f'duplicate process names: {sorted(dup)}')])
    return specs


def _node_spec(entry, ns, label, initial, log_level):
    pol = entry.policy
    argv = list(entry.prefix) + entry.args + ['--ros-args', '-r', f'__node:={entry.node_name}']
    if ns and ns != '/':
        argv += ['-r', f'__ns:={ns}']
    for path in entry.params_files:
        argv += ['--params-file', path]
    params = dict(entry.parameters)
    if initial:
        params.update(initial)
    for pname, val in params.items():
        argv += ['-p', f'{pname}:={format_param(val)}']
    for src, dst in entry.remaps:
        argv += ['-r', f'{src}:={dst}']
    level = log_level or pol.get('log_level')
    if level:
        argv += ['--log-level', level]
    return ProcessSpec(
        name=label, argv=tuple(argv), env=dict(pol['env']),
        node_args=tuple(argv[len(entry.prefix):]),
        params_files=tuple(entry.params_files),
        package=entry.package, executable=entry.executable, node_name=entry.node_name,
        namespace=ns or '/', respawn=pol['respawn'], respawn_delay=pol['respawn_delay'],
        max_respawns=pol['max_respawns'], required=pol['required'],
        ready_topic=entry.ready_topic, ready_match=entry.ready_match,
        ready_timeout=pol['ready_timeout'],
        stop_timeout=pol['stop_timeout'], kind='node')


def _compose_vehicle(ck, specs, ns, multi, resolver):
    """
    Replace the composable node specs of vehicle ``ns`` (the last ones of ``specs``) by one
    ``vehicle_container`` spec; nodes that cannot be composed stay processes of their own.

    The container is respawned as a unit: it respawns if any member would, is required if any
    member is, and takes the longest delays and timeouts and the most respawns of its members.
    """
    from auv_bringup_scripts.nodes.vehicle_container import COMPOSABLE
    mine = [s for s in specs if s.kind == 'node' and (s.namespace == (ns or '/'))
            and f'{s.package}/{s.executable}' in COMPOSABLE and s.env == {}]
    if len(mine) < 2:
        return specs
    try:
        prefix = _own_node(resolver, 'auv_bringup_scripts', 'vehicle_container')
    except LookupError as e:
        raise SystemFileError(ck.source, [(0, 'compose', f'needs vehicle_container: {e}')]) \
            from None
    argv = list(prefix)
    for m in mine:
        argv += ['--node', f'{m.package}/{m.executable}', *m.node_args]
    container = ProcessSpec(
        name=_label(ns, 'vehicle', multi), argv=tuple(argv),
        params_files=tuple(p for m in mine for p in m.params_files),
        package='auv_bringup_scripts', executable='vehicle_container', namespace=ns or '/',
        respawn=any(m.respawn for m in mine),
        respawn_delay=max(m.respawn_delay for m in mine),
        max_respawns=max(m.max_respawns for m in mine), required=any(m.required for m in mine),
        ready_timeout=max(m.ready_timeout for m in mine),
        stop_timeout=max(m.stop_timeout for m in mine), kind='container', members=tuple(mine))
    at = specs.index(mine[0])
    rest = [s for s in specs if s not in mine]
    return rest[:at] + [container] + rest[at:]


def _own_node(resolver, package, executable):
    """
    Resolve one of this package's own nodes; before its console_scripts line is installed
    (an editable install not re-run yet), fall back to ``python -m auv_bringup_scripts.nodes.X``.
    """
    try:
        return list(resolver(package, executable))
    except LookupError:
        import importlib.util
        module = f'auv_bringup_scripts.nodes.{executable}'
        if package == 'auv_bringup_scripts' and importlib.util.find_spec(module) is not None:
            return [sys.executable, '-P', '-m', module]
        raise


def _recorder_spec(ck, conf, record, namespaces, resolver, defaults, overwrite=False,
                   sim_time=False):
    try:
        prefix = _own_node(resolver, conf['package'], conf['executable'])
    except LookupError as e:
        raise SystemFileError(ck.source, [(conf['line'], 'recorder', f'--record needs it: {e}')]) \
            from None
    out = os.path.abspath(record)
    argv = prefix + ['-o', out]
    if conf['topics'] == 'all':
        argv += ['-a']
    else:
        for t in conf['topics']:
            if t.startswith('/'):
                argv.append(t)
            else:
                argv += [f'{ns.rstrip("/")}/{t}' for ns in namespaces]
    if overwrite:
        argv.append('--overwrite')
    argv += ['--ros-args', '-r', '__node:=recorder']
    if sim_time:  # log times from /clock, like ros2 bag record --use-sim-time
        argv += ['-p', 'use_sim_time:=true']
    return ProcessSpec(
        name='recorder', argv=tuple(argv), env=dict(defaults['env']), package=conf['package'],
        executable=conf['executable'], node_name='recorder', namespace='/', respawn=False,
        max_respawns=0, required=False, ready_timeout=defaults['ready_timeout'],
        stop_timeout=conf['stop_timeout'], kind='recorder')


def _mission_spec(ck, conf, mission, ns, label, resolver, exit_when_done, defaults, log_level,
                  params=None):
    try:
        prefix = _own_node(resolver, conf['package'], conf['executable'])
    except LookupError as e:
        raise SystemFileError(ck.source, [(conf['line'], 'mission_player',
                                           f'--mission needs it: {e}')]) from None
    argv = prefix + [os.path.abspath(mission)]
    if exit_when_done:
        argv.append('--exit-when-done')
    argv += ['--ros-args', '-r', '__node:=mission_player']
    if ns and ns != '/':
        argv += ['-r', f'__ns:={ns}']
    for pname, val in (params or {}).items():
        argv += ['-p', f'{pname}:={format_param(val)}']
    if log_level:
        argv += ['--log-level', log_level]
    return ProcessSpec(
        name=label, argv=tuple(argv), env=dict(defaults['env']), package=conf['package'],
        executable=conf['executable'], node_name='mission_player', namespace=ns or '/',
        respawn=False, max_respawns=0, required=False, ready_timeout=defaults['ready_timeout'],
        stop_timeout=3.0, shutdown_on_exit=exit_when_done, kind='mission')


def _foxglove_conf(ck, system, port, host):
    """
    The ``foxglove`` key merged with ``--foxglove [PORT]`` / ``--foxglove-host``; ``None`` if
    the live view is off.
    """
    conf = {k.name: k.default for k in sf.FOXGLOVE}
    conf['line'] = ck.line_of(system, 'foxglove') if 'foxglove' in system else 0
    m = ck.mapping(system, 'foxglove', '', LineMap())
    if m:
        ck.unknown_keys(m, sf.names(sf.FOXGLOVE), 'foxglove.')
        conf.update(sf.read_simple(sf.FOXGLOVE, ck, m, 'foxglove.'))
    if port is not None:
        row = sf.key(sf.FOXGLOVE, 'port')   # the file's key and the flag share one range
        if not isinstance(port, int) or isinstance(port, bool) or not row.low <= port <= row.high:
            ck.fail(0, '--foxglove', f'must be a port number {row.low}..{row.high}, got {port!r}')
        conf['enabled'], conf['port'] = True, port
    if host is not None:
        if not isinstance(host, str) or not sf.HOST_RE.match(host):
            ck.fail(0, '--foxglove-host', f'must be a host name or address, got {host!r}')
        conf['host'] = host
    return conf if conf['enabled'] else None


def _foxglove_spec(ck, conf, resolver, defaults):
    """
    The live-view bridge: optional (never required, never respawned: a viewer that cannot
    start, e.g. on a port in use, must not stop the vehicle), started after the vehicle nodes.
    """
    try:
        prefix = _own_node(resolver, conf['package'], conf['executable'])
    except LookupError as e:
        raise SystemFileError(ck.source, [(conf['line'], 'foxglove',
                                           f'--foxglove needs it: {e}')]) from None
    argv = prefix + ['--port', str(conf['port']), '--host', conf['host'],
                     '--ros-args', '-r', '__node:=foxglove_bridge']
    return ProcessSpec(
        name='foxglove_bridge', argv=tuple(argv), env=dict(defaults['env']),
        package=conf['package'], executable=conf['executable'], node_name='foxglove_bridge',
        namespace='/', respawn=False, max_respawns=0, required=False,
        ready_timeout=defaults['ready_timeout'], stop_timeout=3.0, kind='foxglove')
