"""
A synthetic fleet for tests and benchmarks: bags of many assets from the bundled cycles.

Asset ``k`` drives one of the bundled bags' cycles (WLTC class 3b, the run-up, the
resonance dwell; in turn) with its own speed scale (0.85-1.15) and torque scale
(0.6-1.6), drawn from ``seed``: the bundled speed and torque samples times the scales, at
the bundled times shifted to the asset's own start (one day apart per asset). Each bag is a
rosbag2-style MCAP file (profile ``ros2``, ``ros2msg`` Float64 schema, ``cdr`` messages,
zstd chunks) with a metadata record ``hypoid_ros.asset`` holding ``asset_id`` and the
scales, written to ``<output>/<asset_id>/<asset_id>_<cycle>.mcap``. Nothing is written
anywhere but the output directory given.

    make_fleet --output-dir /tmp/fleet --assets 40
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import os
import struct
from typing import List

from hypoid_ros.bagio import fast_mcap
from hypoid_ros.bagio.cdr import CDR_LE_HEADER
from hypoid_ros.common.paths import share_path
from hypoid_ros.fleet.rows import ASSET_KEY
import numpy as np

CYCLES = ('wltc_class3b', 'runup', 'resonance_dwell')
SPEED_SCALE = (0.85, 1.15)
TORQUE_SCALE = (0.6, 1.6)
ASSET_SPACING_NS = 86_400 * 10**9
METADATA_NAME = 'hypoid_ros.asset'
FLOAT64_DEFINITION = b'float64 data\n'
_QOS = ('- history: keep_last\n  depth: 10\n  reliability: reliable\n'
        '  durability: volatile\n  deadline:\n    sec: 9223372036\n    nsec: 854775807\n'
        '  lifespan:\n    sec: 9223372036\n    nsec: 854775807\n  liveliness: automatic\n'
        '  liveliness_lease_duration:\n    sec: 9223372036\n    nsec: 854775807\n'
        '  avoid_ros_namespace_conventions: false')


def _cycle_samples(name: str):
    """Log times [ns], speeds [rad/s] and torques [N*m] of a bundled bag."""
    read = fast_mcap.read_channels(share_path('bags', name + '.mcap'),
                                   ['/pinion_speed', '/pinion_torque'])
    s, q = read['/pinion_speed'], read['/pinion_torque']
    return s.log_time_ns, fast_mcap.decode_float64(s), fast_mcap.decode_float64(q)


def write_asset_bag(path: str, asset_id: str, times_ns: np.ndarray, speeds: np.ndarray,
                    torques: np.ndarray, scales: dict) -> int:
    """Write one bag: speed then torque at each time; return the message count."""
    from mcap.writer import CompressionType, Writer
    tmp = path + '.part'
    with open(tmp, 'wb') as stream:
        writer = Writer(stream, chunk_size=1024 * 1024, compression=CompressionType.ZSTD)
        writer.start(profile='ros2', library='hypoid_ros make_fleet')
        schema = writer.register_schema('std_msgs/msg/Float64', 'ros2msg',
                                        FLOAT64_DEFINITION)
        meta = {'offered_qos_profiles': _QOS}
        speed_id = writer.register_channel('/pinion_speed', 'cdr', schema, meta)
        torque_id = writer.register_channel('/pinion_torque', 'cdr', schema, meta)
        pack = struct.Struct('<d').pack
        for t, w, q in zip(times_ns.tolist(), speeds.tolist(), torques.tolist()):
            writer.add_message(speed_id, t, CDR_LE_HEADER + pack(w), t)
            writer.add_message(torque_id, t, CDR_LE_HEADER + pack(q), t)
        writer.add_metadata(METADATA_NAME, {ASSET_KEY: asset_id, **{
            k: v if isinstance(v, str) else repr(v) for k, v in scales.items()}})
        writer.finish()
    os.replace(tmp, path)
    return 2 * len(times_ns)


def write_fleet(output_dir: str, assets: int, seed: int = 0, cycles=CYCLES) -> List[str]:
    """Write ``assets`` bags under ``output_dir``; return their paths (asset order)."""
    if assets < 1:
        raise ValueError(f'assets {assets}: must be at least 1')
    rng = np.random.default_rng(seed)
    samples = {name: _cycle_samples(name) for name in dict.fromkeys(cycles)}
    paths = []
    for k in range(assets):
        cycle = cycles[k % len(cycles)]
        speed_scale = float(rng.uniform(*SPEED_SCALE))
        torque_scale = float(rng.uniform(*TORQUE_SCALE))
        asset_id = f'asset_{k:04d}'
        times, speeds, torques = samples[cycle]
        directory = os.path.join(output_dir, asset_id)
        os.makedirs(directory, exist_ok=True)
        path = os.path.join(directory, f'{asset_id}_{cycle}.mcap')
        write_asset_bag(path, asset_id, times + np.uint64(k * ASSET_SPACING_NS),
                        speeds * speed_scale, torques * torque_scale,
                        {'cycle': cycle, 'speed_scale': speed_scale,
                         'torque_scale': torque_scale})
        paths.append(path)
    return paths
