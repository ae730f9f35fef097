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
``auv bringup``: the launch-like part of the project, without ROS ``launch``.

* :mod:`.processes` -- the system file as data: ``system.yaml`` -> the exact list of
  :class:`~.processes.ProcessSpec` to start (argv, environment, parameter files, respawn policy,
  readiness), every validation error with its key and line.
* :mod:`.node_entry` -- one ``nodes.NAME`` section -> a validated
  :class:`~.node_entry.NodeEntry` (program, run policy, parameters, files, remaps, readiness) and
  the check of every entry's parameters; :mod:`.processes` turns entries into processes.
* :mod:`.param_check` -- the nodes' parameters given on the command line (``--set``), in the
  system file and in ROS parameter files, checked against what the nodes declare before
  anything starts (``file:line`` errors).
* :mod:`.supervisor` -- the supervision policy as a pure state machine: events with times in,
  actions out (start, signal, log, exit), tested without processes.
* :mod:`.orchestrate` -- its shell: runs the processes, pumps their output with prefixes,
  watches readiness on the ROS graph (through the bringup monitor node) and carries out the
  supervisor's actions.
* :mod:`.procutil` -- process groups: start, stop with escalation, liveness; isolated ROS
  domains for tests and benchmarks.

Nothing here imports rclpy (the monitor node lives in :mod:`auv_bringup_scripts.nodes`).
"""
