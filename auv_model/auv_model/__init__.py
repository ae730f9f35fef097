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
6-DOF nonlinear REMUS 100 model (Prestero 2001 / Fossen 2021), pure numpy/numba, no rclpy.

Modules (import them directly; this package file imports nothing heavy):

* :mod:`auv_model.params` -- :class:`Remus100Params` (published values, YAML loader, perturbed);
* :mod:`auv_model.state` -- state layout, :class:`VehicleState`, :class:`ActuatorCommand`,
  :class:`ActuatorState`;
* :mod:`auv_model.kinematics` -- J1, J2, R(q), T(q), S(a);
* :mod:`auv_model.dynamics` -- reference M, C, D, g, τ and ``derivatives(t, x, u, params, vc)``;
* :mod:`auv_model.actuators`, :mod:`auv_model.environment`, :mod:`auv_model.integrators`;
* :mod:`auv_model.subsystems` -- ``decouple(params, u0)``, ``trim``, ``trim_level``;
* :mod:`auv_model.fast` (numba hot path), :mod:`auv_model.batch` (N vehicles);
* :mod:`auv_model.plant` -- :class:`Plant`, driven by the ROS node, ``auv sim`` and benchmarks.
"""
