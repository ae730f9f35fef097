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
The one compile option of every controller step function.

The blocks' step functions (:mod:`.td`, :mod:`.eso`, :mod:`.laws`, :mod:`.adrc`, :mod:`.pid`)
are written once, on explicit state, and compiled with :data:`kernel`; the readable classes call
them from Python (the ROS nodes and ``auv sim --backend python``), :mod:`.fast` from its compiled
closed loop. ``cache=True``: compiled code is kept next to the sources (``make clean-cache``).
"""
import numba

__all__ = ['kernel']

kernel = numba.njit(cache=True, nogil=True)
