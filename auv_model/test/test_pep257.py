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
ament_pep257: docstring conventions, the ROS 2 defaults (the ``ament`` convention) plus the
D codes that the package's setup.cfg [flake8] extend-ignore lists (the project's documented
exception D205, D400, D401; the others are ament's own).
"""
import configparser
import pathlib

import pytest

PACKAGE_DIR = pathlib.Path(__file__).resolve().parents[1]


def setup_cfg_docstring_ignores():
    cfg = configparser.ConfigParser(interpolation=None)
    cfg.read(PACKAGE_DIR / 'setup.cfg')
    codes = [c.strip() for c in cfg['flake8']['extend-ignore'].split(',')]
    return [c for c in codes if c.startswith('D')]


@pytest.mark.linter
@pytest.mark.pep257
def test_pep257():
    main = pytest.importorskip('ament_pep257.main').main
    rc = main(argv=[str(PACKAGE_DIR / 'auv_model'), str(PACKAGE_DIR / 'test'),
                    '--add-ignore', *setup_cfg_docstring_ignores()])
    assert rc == 0, 'found code style errors / warnings (printed above)'
