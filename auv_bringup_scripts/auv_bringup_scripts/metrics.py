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
The control-performance metrics live in :mod:`auv_adrc_controller.metrics` (one module for
``auv sim``, ``auv report``, the tuner, the loop studies and the benchmarks); this name is kept for
existing imports.
"""
from auv_adrc_controller.metrics import *  # noqa: F401,F403
from auv_adrc_controller.metrics import __all__  # noqa: F401
