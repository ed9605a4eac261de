"""
K_v thresholds turned on (they are off by default), for the tests of the K_v alerts.

``MonitorConfig(**KV_ON)``: WARN at K_v 1.5, ERROR at 2.0 (clear at 1.4 and 1.9, the
defaults), so that bands are dangerous by their K_v peak as well.
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

KV_ON = {'kv_warn': 1.5, 'kv_error': 2.0}
