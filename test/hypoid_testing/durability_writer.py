"""
A process that accumulates a synthetic stream and persists it, to be killed by a test.

    python -m hypoid_testing.durability_writer STATE_FILE INTERVAL_S

Prints ``at N`` (flushed) after each chunk of CHUNK samples; saves every INTERVAL_S of
stream time. :func:`stream` gives the same samples to the test.
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import math
import sys
import time

import numpy as np

ASSET = 'test_vehicle/rear'
CHUNK = 10
DT_S = 0.01


def stream(model, start, stop):
    """Return samples start..stop-1 of the stream: (t, speed, torque, peak force)."""
    k = np.arange(start, stop, dtype=float)
    t = DT_S * k
    speed = 300.0 + 50.0 * np.sin(0.01 * k)
    torque = 100.0 * np.sin(0.037 * k) + 20.0 * np.cos(0.11 * k)
    static = np.abs(torque) * model.tangential_per_torque / model.tangential_per_normal
    return t, speed, torque, static * (1.2 + 0.1 * np.sin(0.05 * k))


def bundled_model():
    """Return the damage model of the bundled gear pair."""
    from hypoid_ros.common.paths import share_path
    from hypoid_ros.durability.damage import DamageModel
    from hypoid_ros.rating.data import load_rating_data
    return DamageModel(load_rating_data(share_path('config', 'rating',
                                                   'gear_pair_rating.yaml')))


def main(argv):
    from hypoid_ros.durability.accumulator import Accumulator
    from hypoid_ros.durability.config import DurabilityConfig
    from hypoid_ros.durability.state import PeriodicSaver
    path, interval = argv[0], float(argv[1])
    model = bundled_model()
    acc = Accumulator(model, DurabilityConfig())
    saver = PeriodicSaver(path, ASSET, acc.to_dict, interval)
    n = 0
    while True:
        acc.update(*stream(model, n, n + CHUNK))
        n += CHUNK
        saver.maybe_save(acc.last[0])
        print(f'at {n}', flush=True)
        # Leave the CPU to the others; a kill then lands anywhere in the loop.
        time.sleep(0.001 if math.isfinite(interval) else 0.0)


if __name__ == '__main__':
    main(sys.argv[1:])
