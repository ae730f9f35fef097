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
r"""
``vehicle_container``: several project nodes in one process on one executor (``--compose``).

The rclpy counterpart of an rclcpp component container, for ``auv bringup --compose``: each
``--node PACKAGE/EXECUTABLE [ARGS] --ros-args ...`` group becomes one node built with exactly the
``--ros-args`` its own process would get (name, namespace, parameter files, ``-p``, remaps), so
names, topics, parameters and QoS on the graph are the same as process-per-node. All nodes share
the process's DDS participant and one executor (``AUV_EXECUTOR``, see
:mod:`auv_msgs_py.nodes.shell`). A node that refuses its parameters is named (exit 2); one whose
callback raises is named on stderr before the process ends (``vehicle_container: node
/auv1/plant failed: ...``), which the supervisor repeats when it respawns the container::

    vehicle_container --node auv_model/plant --ros-args -r __node:=plant -r __ns:=/auv1 \
                      --node auv_adrc_controller/depth_controller --ros-args -r __ns:=/auv1
"""
import sys

__all__ = ['COMPOSABLE', 'split_groups', 'main']

#: ``package/executable`` -> (module, factory name, positional arguments): the nodes that can
#: be composed (their classes take rclpy's ``cli_args``).
COMPOSABLE = {
    'auv_model/plant': ('auv_model.nodes.plant', 'PlantNode', ()),
    'auv_adrc_controller/speed_controller':
        ('auv_adrc_controller.nodes.loop_base', 'LoopNode', ('speed',)),
    'auv_adrc_controller/depth_controller':
        ('auv_adrc_controller.nodes.loop_base', 'LoopNode', ('depth',)),
    'auv_adrc_controller/heading_controller':
        ('auv_adrc_controller.nodes.loop_base', 'LoopNode', ('heading',)),
}


def split_groups(argv):
    """``[(component, [args...]), ...]`` from ``--node C args... --node C2 ...``; ValueError."""
    groups = []
    for arg in argv:
        if arg == '--node':
            groups.append(None)
        elif groups and groups[-1] is None:
            if arg not in COMPOSABLE:
                raise ValueError(f'--node {arg}: not a composable node (one of '
                                 f'{", ".join(sorted(COMPOSABLE))})')
            groups[-1] = (arg, [])
        elif groups:
            groups[-1][1].append(arg)
        else:
            raise ValueError(f'{arg!r} before the first --node')
    if not groups or groups[-1] is None:
        raise ValueError('give at least one --node PACKAGE/EXECUTABLE')
    return groups


def _ros_value(args, flag, key):
    """The value of ``-r key:=value`` (flag ``-r``) or ``--log-level value`` in ``args``."""
    for i, a in enumerate(args[:-1]):
        if a == flag:
            v = args[i + 1]
            if key is None:
                return v
            if v.startswith(key + ':='):
                return v.split(':=', 1)[1]
    return None


def _maker(component, args):
    """``(fully qualified name, make_node)`` of one group."""
    import importlib
    module, cls_name, pos = COMPOSABLE[component]
    ros = args[args.index('--ros-args'):] if '--ros-args' in args else []
    name = _ros_value(ros, '-r', '__node') or component.split('/')[1]
    ns = (_ros_value(ros, '-r', '__ns') or '/').rstrip('/')
    fqn = f'{ns}/{name}'
    level = _ros_value(ros, '--log-level', None)

    def make():
        if level:
            # rcl applies --log-level only from the process's own arguments: set it per node
            import rclpy.logging
            logger = '.'.join([p for p in ns.split('/') if p] + [name])
            rclpy.logging.set_logger_level(
                logger, rclpy.logging.get_logging_severity_from_string(level))
        cls = getattr(importlib.import_module(module), cls_name)
        return cls(*pos, cli_args=ros)
    return fqn, make


def main(argv=None):
    argv = list(sys.argv[1:] if argv is None else argv)
    if not argv or argv[0] in ('-h', '--help'):
        print(__doc__.lstrip('\n'))
        return 0 if argv else 2
    try:
        groups = split_groups(argv)
    except ValueError as err:
        print(f'vehicle_container: {err}', file=sys.stderr)
        return 2
    from auv_msgs_py.nodes import shell
    return shell.run_nodes([_maker(c, a) for c, a in groups], 'vehicle_container',
                           ['vehicle_container'])


if __name__ == '__main__':
    sys.exit(main())
