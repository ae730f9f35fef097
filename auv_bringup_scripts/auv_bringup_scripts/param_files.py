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
The shipped ROS parameter files, generated from the nodes' parameter tables.

``auv_model/config/plant.yaml`` and ``auv_adrc_controller/config/<loop>_controller.yaml`` list
every parameter a node declares with its default, each under its descriptor's description as a
comment, in the ``/**: ros__parameters:`` layout of ``--ros-args --params-file``. The text comes
from the same rows the nodes declare (:data:`auv_model.parameters.PLANT_PARAMETERS`,
:data:`auv_adrc_controller.runtime.COMMON_PARAMETERS` and
:func:`~auv_adrc_controller.runtime.loop_parameters`), so a comment cannot go stale:
``tests/unit/test_param_files.py`` fails when a shipped file differs from :func:`render`.
Regenerate them from the repository root with::

    python -m auv_bringup_scripts.param_files
"""
import argparse
import os
import sys

import yaml

__all__ = ['SHIPPED', 'render', 'shipped', 'main']

#: path of each shipped file (from the repository root) -> its title line
SHIPPED = {
    'auv_model/config/plant.yaml': 'plant node (auv_model): the REMUS 100 simulator.',
    **{f'auv_adrc_controller/config/{k}_controller.yaml':
       f'{k}_controller node (auv_adrc_controller): the {k} loop. A design value (gain, '
       'bandwidth, TD parameter, limit) is auto or a number; the value in effect is on '
       f'/diagnostics (in_effect.<name>: value (set|tuned|derived)).'
       for k in ('speed', 'depth', 'heading')},
}

_HEADER = ('# ROS 2 parameter file (use with --ros-args --params-file FILE); every parameter '
           'the node',
           "# declares is listed with its default. Units in brackets; see the node's "
           'descriptors.')


def _rows(path):
    if path == 'auv_model/config/plant.yaml':
        from auv_model.parameters import PLANT_PARAMETERS
        return PLANT_PARAMETERS
    from auv_adrc_controller.runtime import COMMON_PARAMETERS, loop_parameters
    kind = os.path.basename(path).split('_')[0]
    return COMMON_PARAMETERS + loop_parameters(kind)


def _scalar(value):
    """A default as YAML that rcl reads back as the same value and type (``auto`` a string)."""
    if isinstance(value, float):
        return repr(value)
    text = yaml.safe_dump(value, default_flow_style=True, width=1000)
    return text.removesuffix('\n...\n').strip()


def render(title, rows):
    """The text of a parameter file for ``rows`` ``(name, default, description, ...)``."""
    lines = [f'# {title}', *_HEADER, '/**:', '  ros__parameters:']
    for name, default, description, *_ in rows:
        lines += [f'    # {description}', f'    {name}: {_scalar(default)}']
    return '\n'.join(lines) + '\n'


def shipped(path):
    """The text the shipped file ``path`` (a key of :data:`SHIPPED`) must have."""
    return render(SHIPPED[path], _rows(path))


def main(argv=None):
    ap = argparse.ArgumentParser(
        prog='python -m auv_bringup_scripts.param_files',
        description="Write (or --check) the shipped ROS parameter files from the nodes' "
                    'parameter tables.')
    ap.add_argument('--root', default='.', help='repository root (default: the current '
                    'directory)')
    ap.add_argument('--check', action='store_true',
                    help='write nothing; exit 1 if a shipped file differs')
    args = ap.parse_args(argv)
    stale = []
    for path in SHIPPED:
        full = os.path.join(args.root, path)
        text = shipped(path)
        try:
            with open(full, encoding='utf-8') as f:
                same = f.read() == text
        except OSError:
            same = False
        if same:
            continue
        stale.append(path)
        if not args.check:
            with open(full, 'w', encoding='utf-8') as f:
                f.write(text)
    for path in stale:
        print(f'{path}: {"differs from the tables" if args.check else "written"}')
    return 1 if stale and args.check else 0


if __name__ == '__main__':
    sys.exit(main())
