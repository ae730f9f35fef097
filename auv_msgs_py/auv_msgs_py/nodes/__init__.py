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
The ROS shell every node of the project runs on (rclpy is imported only below this package).

The contract modules of :mod:`auv_msgs_py` (topics, QoS specs, frames, builders/parsers,
validation) are rclpy-free; what a node needs from rclpy to honour that contract -- parameter
descriptors, the ``QoSProfile`` of a :class:`~auv_msgs_py.qos.QosSpec`, the executor, ``main``
with its bounded teardown -- lives here, in :mod:`.shell`, because it is the one place that both
node packages (auv_model, auv_adrc_controller) and auv_bringup_scripts may import.
"""
