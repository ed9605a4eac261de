"""
ISO 10300 and AGMA 2003 load rating of bevel and hypoid gears (pure Python, no ROS).

Method B1 of ISO 10300-1/-2/-3 (virtual cylindrical gears, K_v by Methods B and C, face
and transverse load factors, contact and root stresses, safety factors) and the AGMA 2003
dynamic factor; docs/rating.md states the equations and the readings implemented.
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

from hypoid_ros.rating.data import load_rating_data, RatingDataError
from hypoid_ros.rating.life import y_nt, z_nt
from hypoid_ros.rating.rate import rate, stresses

__all__ = ['load_rating_data', 'rate', 'RatingDataError', 'stresses', 'y_nt', 'z_nt']
