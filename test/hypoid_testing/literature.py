"""The rating of a bundled literature example, its traced values by symbol (angles in deg)."""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import math

from hypoid_ros.common.paths import share_path
from hypoid_ros.rating import load_rating_data, rate


def rated_example(file_name):
    """Return (data, summary, {symbol: value}) of config/rating/``file_name``."""
    data = load_rating_data(share_path('config', 'rating', file_name))
    summary, trace = rate(data)
    values = {e.symbol: math.degrees(e.value) if e.unit == 'rad' else e.value
              for e in trace.entries}
    return data, summary, values
