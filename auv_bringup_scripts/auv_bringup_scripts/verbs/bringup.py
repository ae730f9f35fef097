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
``auv bringup [system.yaml]``: start the whole vehicle, like ``ros2 launch``.

The system file is turned into a list of processes by :mod:`auv_bringup_scripts.launch.processes`
(validated; a bad file exits 2 and starts nothing) and run by
:mod:`auv_bringup_scripts.launch.orchestrate` (processes, log prefixes, the readiness monitor) as
the pure :mod:`auv_bringup_scripts.launch.supervisor` decides (readiness, respawn, clean shutdown).
"""
import argparse
import os
import sys

from auv_bringup_scripts.argtypes import assignment, domain_id, port_number, positive_float, \
    positive_int
from auv_bringup_scripts.launch import orchestrate, processes

DESCRIPTION = ('Start the plant, the three ADRC controllers and optional recorder/mission '
               '(like ros2 launch).')
EPILOG = """examples:
  auv bringup                                   # the shipped system file: plant + 3 controllers
  auv bringup --ns /auv1 --record run.mcap      # namespaced vehicle, recorded to run.mcap
  auv bringup --vehicles 2                      # /auv1 and /auv2, 20 m apart
  auv bringup --mission demo.yaml --exit-when-done --record demo.mcap
  auv bringup --sim-time --set plant.lockstep:=true   # deterministic, faster than real time
  auv bringup my_system.yaml --dry-run          # print the processes, start nothing
  auv bringup --foxglove                        # live view: Foxglove -> ws://localhost:8765
then, in another shell:  auv setpoint depth 10 --wait"""


def _namespace(text):
    from auv_bringup_scripts.verbs.setpoint import namespace
    return namespace(text)


#: Most vehicles one bringup starts: each is 4 node processes (DDS participants) on this host.
MAX_VEHICLES = 25


def _vehicles(text):
    n = positive_int(text)
    if n > MAX_VEHICLES:
        raise argparse.ArgumentTypeError(
            f'at most {MAX_VEHICLES} vehicles (each is 4 node processes on this machine), got {n}')
    return n


def add_arguments(parser):
    parser.add_argument('system', nargs='?', default=None,
                        help='system file (default: auv_bringup_scripts/config/system.yaml; '
                        'every key with its default, range and unit: docs/system_file.md)')
    parser.add_argument('--record', metavar='OUT.mcap', help='record every topic to this file')
    parser.add_argument('--overwrite', action='store_true', help='let --record replace a file')
    parser.add_argument('--mission', metavar='MISSION.yaml', help='run this mission')
    parser.add_argument('--exit-when-done', action='store_true',
                        help='end bringup when the mission finishes (exit 1 if it failed)')
    parser.add_argument('--ns', type=_namespace, default=None,
                        help='vehicle namespace, e.g. /auv1')
    parser.add_argument('--vehicles', type=_vehicles, default=None, metavar='N',
                        help='start N vehicles in <ns>/auv1 ... <ns>/auvN')
    parser.add_argument('--domain-id', type=domain_id, default=None, metavar='N',
                        help='ROS_DOMAIN_ID of every process (default: inherited)')
    parser.add_argument('--ready-timeout', type=positive_float, default=None, metavar='S',
                        help='seconds for each node to become ready (default: the system file)')
    parser.add_argument('--log-level', type=str.lower,
                        choices=('debug', 'info', 'warn', 'error', 'fatal'),
                        default=None, help='log level of every node')
    parser.add_argument('--set', dest='overrides', type=assignment, action='append', default=[],
                        metavar='NODE.PARAM:=VALUE',
                        help='override a node parameter (NODE * = every node); repeatable')
    parser.add_argument('--sim-time', action='store_true',
                        help='use_sim_time:=true for every node (the plant publishes /clock)')
    add_foxglove_arguments(parser)
    parser.add_argument('--compose', action=argparse.BooleanOptionalAction, default=None,
                        help="run each vehicle's plant and controllers as nodes of one process "
                        '(vehicle_container, one executor; respawned as a unit); --no-compose: '
                        "one process per node (default: the system file's compose key, else "
                        'AUV_COMPOSE=1 in the environment, else off)')
    parser.add_argument('--dry-run', action='store_true',
                        help='validate and print the process list, start nothing')


def add_foxglove_arguments(parser):
    """``--foxglove [PORT]`` and ``--foxglove-host`` (shared with ``auv bag play``)."""
    from auv_bringup_scripts.foxglove_bridge import DEFAULT_HOST, DEFAULT_PORT
    parser.add_argument('--foxglove', nargs='?', type=port_number, const=DEFAULT_PORT,
                        default=None, metavar='PORT',
                        help='serve a live view to Foxglove (WebSocket) on PORT '
                        f'(default {DEFAULT_PORT}): Foxglove app -> Open connection -> Foxglove '
                        f'WebSocket -> ws://localhost:{DEFAULT_PORT}')
    parser.add_argument('--foxglove-host', default=None, metavar='HOST',
                        help=f'address the Foxglove server binds (default {DEFAULT_HOST}, this '
                        'machine only; 0.0.0.0 serves every network, without authentication)')


#: ``AUV_COMPOSE=1`` (or ``true``/``yes``/``on``; ``0``/``false``/``no``/``off``) sets the default
#: of a system file without a ``compose`` key; ``--compose`` / ``--no-compose`` still win.
COMPOSE_ENV = 'AUV_COMPOSE'


def compose_default(environ=None):
    """
    Whether vehicles are composed when neither the command line nor the system file says:
    :data:`COMPOSE_ENV`, else :data:`processes.DEFAULT_COMPOSE`. ``SystemFileError`` for a value
    that is not a yes or a no.
    """
    text = (os.environ if environ is None else environ).get(COMPOSE_ENV, '').strip().lower()
    if not text:
        return processes.DEFAULT_COMPOSE
    if text in ('1', 'true', 'yes', 'on'):
        return True
    if text in ('0', 'false', 'no', 'off'):
        return False
    raise processes.SystemFileError(COMPOSE_ENV, [(0, '', f'{COMPOSE_ENV}={text!r}: must be '
                                                   '1/true/yes/on or 0/false/no/off')])


def plan(args, environ=None):
    """
    The process list of these arguments (``environ``: the environment that ``AUV_COMPOSE`` is
    read from, default this process's); raises ``SystemFileError`` (exit 2).
    """
    path = args.system or processes.default_system_file()
    if args.mission:
        from auv_bringup_scripts.mission import load_mission
        load_mission(args.mission)  # validate now: a bad mission starts nothing
    if args.exit_when_done and not args.mission:
        raise processes.SystemFileError('--exit-when-done', [(0, '', 'needs --mission')])
    if args.record:
        from auv_bringup_scripts.paths import output_problem
        problem = output_problem(args.record, args.overwrite)
        if problem:  # refused before anything starts, as auv report does
            raise processes.SystemFileError(
                args.record, [(0, '', f'cannot record here: {problem}; nothing was started')])
    system = processes.load_system(path)
    return processes.build_specs(
        system, path, namespace=args.ns, vehicles=args.vehicles, record=args.record,
        mission=args.mission, exit_when_done=args.exit_when_done, log_level=args.log_level,
        overwrite=args.overwrite, overrides=args.overrides, sim_time=args.sim_time,
        foxglove=args.foxglove, foxglove_host=args.foxglove_host,
        compose=getattr(args, 'compose', None), compose_if_unset=compose_default(environ))


def print_plan(specs):
    """The process list as text (``--dry-run``); a container lists its nodes."""
    import shlex
    for s in specs:
        flags = [f for f, on in (('required', s.required), ('respawn', s.respawn)) if on]
        print(f'{s.name}: {shlex.join(s.argv)}')
        for m in s.members:
            print(f'    node {m.name}: {shlex.join(m.node_args)}')
        ready = '; '.join(
            f'{t.fqn or "-"} publishing {t.ready_topic_fqn or "-"}'
            + ''.join(f' with {f}={v}' for f, v in t.ready_match) for t in s.targets)
        print(f'    ready: {ready}; '
              f'{", ".join(flags) or "optional"}; respawn {s.max_respawns}x after '
              f'{s.respawn_delay:g} s' + (f'; env {s.env}' if s.env else ''), flush=True)


def main(args):
    try:
        specs = plan(args)
    except processes.SystemFileError as e:
        print(f'auv bringup: error:\n{e}', file=sys.stderr)
        return 2
    except LookupError as e:  # no share dir for the default system file
        print(f'auv bringup: error: {e}', file=sys.stderr)
        return 2
    if args.dry_run:
        print_plan(specs)  # a closed pipe (| head) is handled in cli.main
        return 0
    domain = args.domain_id
    if domain is None and os.environ.get('ROS_DOMAIN_ID', '').strip().isdigit():
        domain = int(os.environ['ROS_DOMAIN_ID'])
    orch = orchestrate.Orchestrator(specs, domain_id=domain, ready_timeout=args.ready_timeout)
    return orch.run()
