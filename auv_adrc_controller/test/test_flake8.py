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
ament_flake8 with the package's setup.cfg: the ROS 2 defaults (ament_flake8.ini: line length
99, google import order) plus the project's documented docstring exception (D205, D400, D401).
"""
import pathlib

import pytest

PACKAGE_DIR = pathlib.Path(__file__).resolve().parents[1]


@pytest.mark.flake8
@pytest.mark.linter
def test_flake8(monkeypatch):
    main_with_errors = pytest.importorskip('ament_flake8.main').main_with_errors
    # ament_flake8 walks the working directory for AMENT_IGNORE: keep that to the package
    monkeypatch.chdir(PACKAGE_DIR)
    rc, errors = main_with_errors(argv=['--config', str(PACKAGE_DIR / 'setup.cfg'),
                                        str(PACKAGE_DIR)])
    assert rc == 0, f'{len(errors)} code style errors / warnings:\n' + '\n'.join(errors)
