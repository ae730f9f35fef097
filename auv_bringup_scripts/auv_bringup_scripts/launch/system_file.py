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
The keys of a system file (``auv bringup``), as data: one table per section.

Each :class:`~auv_bringup_scripts.file_keys.Key` row holds the name, kind, default, unit, range
and description of one key. The tables give :mod:`~auv_bringup_scripts.launch.processes` the
keys each section allows, the defaults of a node's run policy and the validation of every key of
a simple kind (``bool``, ``number``, ``integer``, ``string``: ``Key.read``, each error with the
file's line); keys of kind ``section``, ``list`` or ``mapping`` are read by their own code there,
under the name and description the table gives them. :func:`reference` renders the tables as the
Markdown of ``docs/system_file.md`` (regenerate with
``python -m auv_bringup_scripts.launch.system_file``; a test keeps the file equal to it). No
rclpy, no process.
"""
import re

from auv_bringup_scripts import file_keys
from auv_bringup_scripts.file_keys import defaults, Key, key, names, read_simple
from auv_bringup_scripts.foxglove_bridge import DEFAULT_HOST, DEFAULT_PORT

__all__ = ['Key', 'TOP', 'POLICY', 'NODE', 'NODE_OWN', 'SPACING', 'RECORDER', 'MISSION_PLAYER',
           'FOXGLOVE', 'SECTIONS', 'names', 'key', 'read_simple', 'policy_defaults', 'reference',
           'LOG_LEVELS', 'NAME_RE', 'NS_RE', 'HOST_RE', 'EXECUTABLE_RE']

LOG_LEVELS = ('debug', 'info', 'warn', 'error', 'fatal')
NAME_RE = re.compile(r'^[A-Za-z][A-Za-z0-9_]*$')
NS_RE = re.compile(r'^(/[A-Za-z][A-Za-z0-9_]*)*/?$')
HOST_RE = re.compile(r'^[\w.:-]+$')
EXECUTABLE_RE = re.compile(r'^[\w.-]+$')

# ------------------------------------------------------------------------------------ tables

#: A node's run policy: the ``defaults`` section and every node (a node's own value wins).
POLICY = (
    Key('respawn', 'bool', True, 'restart the node when it crashes (non-zero exit or signal)'),
    Key('respawn_delay', 'number', 1.0, 'wait before a restart', 's', 0.0),
    Key('max_respawns', 'integer', 3, 'restarts before the node is given up', low=0),
    Key('required', 'bool', False, 'a node given up ends bringup with exit code 1'),
    Key('ready_timeout', 'number', 30.0, 'time to appear on the graph and publish its '
        'ready_topic (first message seen)', 's', 0.0),
    Key('stop_timeout', 'number', 5.0, 'at shutdown, time between SIGINT and SIGTERM', 's',
        0.0),
    Key('log_level', 'string', None, "the node's log level (--log-level overrides)",
        choices=LOG_LEVELS),
    Key('env', 'mapping', {}, "extra environment variables (merged with the defaults'; "
        "ROS_DOMAIN_ID and ROS_AUTOMATIC_DISCOVERY_RANGE are bringup's)"),
)

#: The keys of an entry of ``nodes`` beside its run policy (the entry's name is the process name
#: and the default node name).
NODE_OWN = (
    Key('package', 'string', None, 'the package of the executable', pattern=NAME_RE),
    Key('executable', 'string', None, 'an entry point of the package, as ros2 run takes it',
        pattern=EXECUTABLE_RE),
    Key('command', 'list', None, 'instead of package/executable: [program, arg, ...], like '
        "launch's ExecuteProcess ($(python): this interpreter, $(dirname): the system file's "
        'folder); --ros-args are appended all the same'),
    Key('enabled', 'bool', True, 'false: the node is not started'),
    Key('node_name', 'string', None, "the ROS node name (default: the entry's name)",
        pattern=NAME_RE),
    Key('scope', 'string', 'vehicle', 'vehicle: once per vehicle, in its namespace; global: '
        'once', choices=('vehicle', 'global')),
    Key('namespace', 'string', '', "a global node's fixed namespace", pattern=NS_RE),
    Key('args', 'list', None, 'arguments before --ros-args'),
    Key('params_files', 'list', None, 'ROS parameter files, in order (a path, '
        '$(find-pkg-share pkg)/..., or {path: ..., optional: true}); relative to the system '
        "file; each value is checked against the node's declarations"),
    Key('params_file', 'list', None, 'one parameter file (or params_files, not both)'),
    Key('parameters', 'mapping', None, '-p name:=value overrides, after the files'),
    Key('remaps', 'mapping', None, '-r from:=to topic remaps'),
    Key('ready_topic', 'string', None, 'ready = on the graph, publishing this topic, first '
        'message seen'),
    Key('ready_match', 'mapping', None, 'only messages whose fields match count as ready (a list '
        'field: contains)'),
    Key('initial_position', 'bool', False, 'gets initial_north/east/depth with --vehicles N'),
)

#: One entry of ``nodes``: its own keys and its run policy.
NODE = NODE_OWN + POLICY

#: ``vehicles.spacing``: the offsets between vehicles' initial positions with --vehicles N.
SPACING = (
    Key('north', 'number', 0.0, 'north offset between vehicles', 'm'),
    Key('east', 'number', 20.0, 'east offset between vehicles', 'm'),
    Key('depth', 'number', 0.0, 'depth offset between vehicles', 'm'),
)

#: ``recorder``: the recorder of ``--record FILE`` (starts first, stops last).
RECORDER = (
    Key('package', 'string', 'auv_bringup_scripts', 'its package', pattern=NAME_RE),
    Key('executable', 'string', 'recorder', 'its executable', pattern=NAME_RE),
    Key('topics', 'list', 'all', 'all, or a list of relative topic names (namespaced per '
        'vehicle)'),
    Key('stop_timeout', 'number', 10.0, 'at shutdown, time it gets to close its file', 's',
        0.0),
)

#: ``mission_player``: one per vehicle with ``--mission FILE``, started last.
MISSION_PLAYER = (
    Key('package', 'string', 'auv_bringup_scripts', 'its package', pattern=NAME_RE),
    Key('executable', 'string', 'mission_player', 'its executable', pattern=NAME_RE),
)

#: ``foxglove``: the live Foxglove view (``--foxglove [PORT]`` turns it on too).
FOXGLOVE = (
    Key('package', 'string', 'auv_bringup_scripts', 'its package', pattern=NAME_RE),
    Key('executable', 'string', 'foxglove_bridge', 'its executable', pattern=NAME_RE),
    Key('enabled', 'bool', False, 'true: serve on every bringup of this file'),
    Key('port', 'integer', DEFAULT_PORT, 'WebSocket port (--foxglove PORT overrides)', low=0,
        high=65535),
    Key('host', 'string', DEFAULT_HOST, 'address to bind (--foxglove-host overrides; 0.0.0.0: '
        'every network, no authentication)', pattern=HOST_RE),
)

#: The file's top level.
TOP = (
    Key('version', 'integer', None, 'format version (informational)', low=1),
    Key('defaults', 'section', None, 'the run policy every node inherits (table "defaults")'),
    Key('namespace', 'string', '', 'the vehicle namespace; --ns overrides, --vehicles N makes '
        '<ns>/auv1 ... <ns>/auvN', pattern=NS_RE),
    Key('compose', 'bool', False, "true: each vehicle's plant and controllers run as one "
        'vehicle_container process (--compose / --no-compose override; without the key, '
        'AUV_COMPOSE=1 in the environment composes)'),
    Key('vehicles', 'section', None, 'spacing: the table "vehicles.spacing"'),
    Key('nodes', 'section', None, 'name -> node (table "nodes.NAME"), started in this order and '
        'stopped in reverse'),
    Key('recorder', 'section', None, 'table "recorder"'),
    Key('mission_player', 'section', None, 'table "mission_player"'),
    Key('foxglove', 'section', None, 'table "foxglove"'),
)

#: Every table, by the section it describes (the reference's order).
SECTIONS = {'top level': TOP, 'defaults': POLICY, 'nodes.NAME': NODE,
            'vehicles.spacing': SPACING, 'recorder': RECORDER, 'mission_player': MISSION_PLAYER,
            'foxglove': FOXGLOVE}


def policy_defaults():
    """The run policy of a node the system file does not override (``{name: default}``)."""
    return defaults(POLICY)


def reference():
    """The tables as Markdown: the text of ``docs/system_file.md``."""
    return file_keys.reference(
        'System file reference (`auv bringup`)',
        'Generated from `auv_bringup_scripts/launch/system_file.py` (`python -m '
        'auv_bringup_scripts.launch.system_file > docs/system_file.md`); every key, its kind, '
        'default, range and unit. `auv bringup --dry-run` checks a file against these tables '
        'and names the line of each problem. The shipped file is '
        '`auv_bringup_scripts/config/system.yaml`.',
        SECTIONS.items())


if __name__ == '__main__':
    print(reference(), end='')
