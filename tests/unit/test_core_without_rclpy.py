"""Functional core, thin ROS shell: no module of the four packages imports rclpy outside
``nodes/``, except the ROS shells listed below with the reason each one needs it.

Every ``.py`` file under each package's source tree is walked (nothing is chosen by hand): its AST
must not contain ``import rclpy...`` / ``from rclpy... import`` anywhere (top level or inside a
function), and importing all of the rclpy-free modules in a fresh interpreter must leave
``rclpy`` out of ``sys.modules`` (which also catches a core module that imports a shell at the
top).
"""
import ast
import pathlib
import subprocess
import sys

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
PACKAGES = ('auv_msgs_py', 'auv_model', 'auv_adrc_controller', 'auv_bringup_scripts')

#: Modules outside ``nodes/`` that are ROS shells by design: module -> why it needs rclpy.
SHELLS = {
    'auv_bringup_scripts.verbs.setpoint':
        '`auv setpoint` publishes a latched setpoint over DDS and waits for subscribers',
    'auv_bringup_scripts.introspect':
        'the shared DDS side of `auv param|topic|node`: a hidden CLI node, graph discovery, '
        'service calls',
    'auv_bringup_scripts.verbs.param': '`auv param` calls the nodes\' parameter services',
    'auv_bringup_scripts.verbs.topic': '`auv topic` subscribes / publishes on the live graph',
    'auv_bringup_scripts.verbs.node': '`auv node` reads the live ROS graph',
}

#: Modules that import rclpy but should not (issue 12, "Core and shell"); each entry must still
#: import rclpy (the test below fails on a stale entry), so the list only shrinks.
KNOWN_VIOLATIONS = {
    'auv_bringup_scripts.bag.cdr':
        'serialize_message repairs rclpy.serialization output for the bag writer (lazy import)',
}


def all_modules():
    """(dotted name, path) of every module of the four packages, from the source tree."""
    out = []
    for pkg in PACKAGES:
        base = ROOT / pkg
        for path in sorted((base / pkg).rglob('*.py')):
            parts = list(path.relative_to(base).with_suffix('').parts)
            if parts[-1] == '__init__':
                parts.pop()
            out.append(('.'.join(parts), path))
    return out


def rclpy_imports(path):
    """Line numbers of every rclpy import in the file at ``path``."""
    tree = ast.parse(path.read_text(), str(path))
    lines = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom) and node.level == 0:
            names = [node.module or '']
        else:
            continue
        if any(n == 'rclpy' or n.startswith('rclpy.') for n in names):
            lines.append(node.lineno)
    return lines


def is_node_module(name):
    return '.nodes.' in f'{name}.' or name.endswith('.nodes')


MODULES = all_modules()


def test_the_walk_sees_every_package_and_the_lists_name_real_modules():
    names = {n for n, _ in MODULES}
    assert {n.split('.')[0] for n in names} == set(PACKAGES)
    assert len(names) > 40
    assert set(SHELLS) <= names and set(KNOWN_VIOLATIONS) <= names
    assert not set(SHELLS) & set(KNOWN_VIOLATIONS)


def test_no_rclpy_import_outside_nodes_and_the_listed_shells():
    bad = [f'{path.relative_to(ROOT)}:{line}: imports rclpy'
           for name, path in MODULES
           if not is_node_module(name) and name not in SHELLS and name not in KNOWN_VIOLATIONS
           for line in rclpy_imports(path)]
    assert not bad, ('rclpy outside nodes/ (move it to a node, or list the module in SHELLS '
                     'with the reason):\n' + '\n'.join(bad))


@pytest.mark.parametrize('name', sorted(SHELLS) + sorted(KNOWN_VIOLATIONS))
def test_every_listed_module_still_needs_rclpy(name):
    path = dict(MODULES)[name]
    assert rclpy_imports(path), f'{name} no longer imports rclpy: remove it from the list'


def test_importing_every_core_module_leaves_rclpy_unloaded():
    core = [n for n, _ in MODULES
            if not is_node_module(n) and n not in SHELLS and n not in KNOWN_VIOLATIONS]
    code = ('import importlib, sys\n'
            f'for name in {core!r}:\n'
            '    importlib.import_module(name)\n'
            '    if "rclpy" in sys.modules:\n'
            '        sys.exit("importing " + name + " loaded rclpy")\n')
    r = subprocess.run([sys.executable, '-P', '-c', code], capture_output=True, text=True,
                       timeout=300, cwd='/')
    assert r.returncode == 0, r.stderr[-3000:]
