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
Headless simulation behind ``auv sim``: the same cores as the ROS nodes, in-process.

* :mod:`.scenario` -- the scenario file as a validated :class:`Scenario`, and the plant, noise
  and current models it asks for.
* :mod:`.runner` -- :func:`run`: the scenario's plant and loops stepped through the closed-loop
  engine (:mod:`auv_adrc_controller.engine`), exactly as one lockstep step of the ROS graph, on
  the ``python`` backend (the readable classes) or the ``compiled`` one; missions headless;
  MCAP recording; :func:`compare` of the two backends.
* :mod:`.fast` -- the ``compiled`` backend: the numba closed loop, with the same random numbers
  (sensor noise, Gauss-Markov current), equal to the python backend to 1e-9.
* :mod:`.plots` -- the figures of ``--compare``, ``--monte-carlo`` and the TD comparison.
* :mod:`.tuning` -- the fair automated tuning of every controller family
  (``python -m auv_bringup_scripts.sim.tuning``), which writes ``tuned_gains.yaml``.

The names below are this package's API (``from auv_bringup_scripts import sim; sim.run(...)``).
"""
from auv_bringup_scripts.sim.runner import (BackendError, BACKENDS, build, build_loops,
                                            compare, heading_deg, measured, MissionDriver, result,
                                            run, signals, SimResult)
from auv_bringup_scripts.sim.scenario import (environment, initial_state, JOINT, load_scenario,
                                              LOOPS, MAX_DURATION_S, MISSION_DURATION_S,
                                              mission_scenario, REGISTRY, Scenario,
                                              scenario_from_dict, ScenarioError)

__all__ = ['BACKENDS', 'BackendError', 'build', 'build_loops', 'compare', 'heading_deg',
           'measured', 'MissionDriver', 'result', 'run', 'signals', 'SimResult', 'environment',
           'initial_state', 'JOINT', 'load_scenario', 'LOOPS', 'MAX_DURATION_S',
           'MISSION_DURATION_S', 'mission_scenario', 'REGISTRY', 'Scenario',
           'scenario_from_dict', 'ScenarioError']
