"""
Load spectra and fatigue damage of the gear pair (pure Python, no ROS), docs/durability.md.

The load duration distribution (time and pinion revolutions per torque x speed bin, drive
and coast apart), rainflow counting of the torque (ASTM E1049-85, by the ``rainflow``
library) and Miner sums of pitting and root-bending damage on the ISO 10300 life-factor
S-N curves, with the model's dynamic mesh force and with K_v = 1. One accumulator serves
the live monitor (sample by sample) and the offline analysis (whole arrays).
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.
