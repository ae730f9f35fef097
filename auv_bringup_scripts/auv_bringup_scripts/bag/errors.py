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
"""The errors of :mod:`auv_bringup_scripts.bag`: user-facing, printed without a traceback."""

__all__ = ['BagError', 'BagWriteError', 'BagReadError']


class BagError(Exception):
    """A user-facing problem with a bag file (message is printed without a traceback)."""


class BagWriteError(BagError):
    """Writing failed (unwritable path, disk full, existing file ...)."""


class BagReadError(BagError):
    """The file is missing, not an MCAP file, or unreadable."""
