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
ament_copyright: every source file carries the Apache-2.0 header of package.xml's license.

ament_copyright has no wheel on PyPI: in the project's venv this test skips (saying so); under a
full ROS 2 install (`colcon test`) it runs.
"""
import pathlib

import pytest

PACKAGE_DIR = pathlib.Path(__file__).resolve().parents[1]


@pytest.mark.copyright
@pytest.mark.linter
def test_copyright():
    reason = 'ament_copyright is not on PyPI (full ROS 2 install only)'
    main = pytest.importorskip('ament_copyright.main', reason=reason).main
    rc = main(argv=[str(PACKAGE_DIR / 'auv_adrc_controller'), str(PACKAGE_DIR / 'test')])
    assert rc == 0, 'found errors (printed above)'
