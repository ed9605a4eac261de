"""What the order tracker reports: its condition (a level and one line) and counters."""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

from dataclasses import dataclass

from hypoid_ros.common.levels import Level

# Conditions of the tracker (TrackerState.condition).
OK = 'ok'
NO_INPUT = 'no vibration input'
GAP = 'gap'
LATE = 'late block dropped'
NO_SPEED = 'no speed reference'
TOO_SLOW = 'speed too low for tracking'
UNOBSERVABLE = 'orders unobservable'


@dataclass(frozen=True)
class TrackerState:
    """The tracker's diagnostic level, its condition (one of the constants) and one line."""

    level: Level
    condition: str
    message: str


@dataclass
class TrackerCounters:
    """What the tracker took, dropped and produced since it started."""

    blocks: int = 0
    late_blocks: int = 0
    gaps: int = 0
    speed_samples: int = 0
    late_speed_samples: int = 0
    revolution_blocks: int = 0
    discarded_revolution_blocks: int = 0
    unobservable_blocks: int = 0


class Report:
    """The tracker's latest condition and its counters, shared by its parts."""

    def __init__(self):
        self.counters = TrackerCounters()
        self.event = TrackerState(Level.STALE, NO_INPUT, NO_INPUT)

    def set(self, level, condition, message):
        """Record the latest condition."""
        self.event = TrackerState(level, condition, message)
