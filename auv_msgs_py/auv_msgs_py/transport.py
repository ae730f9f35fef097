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
The DDS transport of the project's processes on one machine: user data over UDP loopback.

Why. Under ``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST`` rmw_fastrtps (Jazzy, 8.4) turns Fast DDS'
builtin transports off and adds its own shared-memory (SHM) and UDPv4 transports, whatever an
XML profile or ``FASTDDS_BUILTIN_TRANSPORTS`` says. A reader's SHM port is guarded by an
interprocess mutex that is not robust, and Fast DDS (2.14) builds Boost.Interprocess with a
1000 ms lock timeout. A process killed (``kill -9``) while it holds its own port's mutex -- a few
microseconds per message it takes, longer if it is preempted there -- leaves it locked: every
writer that sends to it then blocks 1 s in ``publish()``, once per send until the port's
watchdog (1 s period) marks it dead. Seen here as all three controllers stalling together for
1.0 s or 2.0 s after a kill -9 of the plant, in 2 of 13 busy-core CI runs, so a failsafe that
should reach the respawned plant within state_timeout (0.5 s) came 1-2 s late.

What. :func:`use_loopback` points ``FASTRTPS_DEFAULT_PROFILES_FILE`` at
``profiles/fastdds_loopback.xml``: a default unicast locator list with one UDPv4 locator on
127.0.0.1. A participant with a non-empty list announces only those locators for its endpoints'
data, so no writer pushes into an SHM port of a project process and a killed one can leave no
lock behind (checked by ``tests/e2e/test_transport.py``, which looks for ``fastrtps_port``
mappings in every process of a bringup). It also keeps all user data on the loopback interface.
The cost is UDP's copy through the kernel: a few tens of microseconds per message here
(``make bench`` measures the latency of the stack against rclpy's floor on the same transport).

When. Only where it cannot change who talks to whom: the RMW is rmw_fastrtps_cpp (the default
when unset), the discovery range is LOCALHOST (``ROS_AUTOMATIC_DISCOVERY_RANGE``, or the older
``ROS_LOCALHOST_ONLY=1`` with no range), and the user has no profile file of their own
(``FASTRTPS_DEFAULT_PROFILES_FILE`` set to anything else, even empty, is theirs and is left
alone). A SUBNET run (two hosts) keeps Fast DDS' defaults. A process outside the project
(``ros2 topic echo`` of a full ROS install) still announces SHM locators and is reached over SHM;
a kill -9 of one of those can still stall the writers that send to it for 1 s -- a limitation of
Fast DDS' SHM transport that only its users' own profiles can avoid.
"""
import os

__all__ = ['PROFILE', 'use_loopback', 'applies']

#: The shipped profile (see the module notes).
PROFILE = os.path.join(os.path.dirname(os.path.abspath(__file__)), 'profiles',
                       'fastdds_loopback.xml')
PROFILE_VARIABLE = 'FASTRTPS_DEFAULT_PROFILES_FILE'


def applies(env):
    """Whether the loopback profile is right for ``env`` (see the module notes)."""
    if env.get(PROFILE_VARIABLE, PROFILE) != PROFILE:
        return False  # the user's own profile file (or an explicit empty one)
    if env.get('RMW_IMPLEMENTATION', '') not in ('', 'rmw_fastrtps_cpp'):
        return False
    scope = env.get('ROS_AUTOMATIC_DISCOVERY_RANGE', '').strip().upper()
    if scope:
        return scope == 'LOCALHOST'
    return env.get('ROS_LOCALHOST_ONLY', '') == '1'


def use_loopback(env=None):
    """
    Set the loopback profile in ``env`` (default ``os.environ``) where it applies, and take it
    out where it does not (a SUBNET child of a LOCALHOST parent); return whether it is set.

    Call it before the process's first participant (``rclpy.init``) and on the environment of
    every child: Fast DDS reads the variable when it creates a participant.
    """
    env = os.environ if env is None else env
    if applies(env):
        env[PROFILE_VARIABLE] = PROFILE
        return True
    if env.get(PROFILE_VARIABLE) == PROFILE:
        del env[PROFILE_VARIABLE]
    return False
