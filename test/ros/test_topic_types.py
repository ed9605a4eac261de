"""An input topic offered only in another type is named with both types."""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

from hypoid_ros.ros.topic_types import type_mismatch
import pytest

pytestmark = pytest.mark.unit

F64 = 'std_msgs/msg/Float64'


def test_only_other_types_offered():
    text = type_mismatch('/a/pinion_speed', F64, ['std_msgs/msg/Float32'] * 2)
    assert text.startswith('/a/pinion_speed: ') and F64 in text
    assert text.count('std_msgs/msg/Float32') == 1


def test_matching_publisher_or_none_at_all_is_no_mismatch():
    assert type_mismatch('/t', F64, []) is None
    assert type_mismatch('/t', F64, [F64]) is None
    # One publisher of the right type is matched: the others are another matter.
    assert type_mismatch('/t', F64, ['std_msgs/msg/Float32', F64]) is None
