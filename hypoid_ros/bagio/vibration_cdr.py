"""
CDR of the two housing-vibration inputs: sensor_msgs/msg/LaserScan blocks and Imu samples.

No installed message type carries a stamp, a sample rate and a sample array together;
LaserScan is the one whose fields mean them: ``header.stamp`` the time of the first
sample, ``time_increment`` the time between samples, ``scan_time`` the block's duration,
``ranges`` the samples (accelerations [m/s^2], float32), ``range_min`` / ``range_max`` the
sensor's measuring range; the angle fields are 0 and ``intensities`` is empty (README,
"Housing vibration"). An Imu message carries one sample of ``linear_acceleration``.
Decoding is numpy on the payload (no rclpy), so ``analyze`` and the node read alike.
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
import struct
from typing import NamedTuple

from hypoid_ros.bagio.cdr import CdrCursor, CdrError, encode_header
import numpy as np

_SCAN_FLOATS = struct.Struct('<7f')
_COUNT = struct.Struct('<I')
_IMU_BODY = struct.Struct('<4d9d3d9d3d9d')
_ZERO_COVARIANCE = (0.0,) * 9
# sensor_msgs/Imu: orientation_covariance[0] = -1 says "no orientation estimate".
_NO_ORIENTATION = (-1.0,) + (0.0,) * 8
AXES = ('x', 'y', 'z')


class ScanBlock(NamedTuple):
    """One LaserScan block of samples: stamp of the first [ns], rate [Hz], samples."""

    stamp_ns: int
    sample_rate_hz: float
    samples: np.ndarray
    range_max: float


def encode_laser_scan(stamp_ns: int, frame_id: str, sample_rate_hz: float, samples,
                      range_limit: float) -> bytes:
    """Return the little-endian CDR payload of a LaserScan carrying one block of samples."""
    values = np.asarray(samples, dtype='<f4')
    head = encode_header(stamp_ns, frame_id, align=4)
    interval = 1.0 / sample_rate_hz
    floats = _SCAN_FLOATS.pack(0.0, 0.0, 0.0, interval, interval * len(values),
                               -range_limit, range_limit)
    return (head + floats + _COUNT.pack(len(values)) + values.tobytes()
            + _COUNT.pack(0))


def decode_laser_scan(payload: bytes) -> ScanBlock:
    """
    Decode one LaserScan block; raise CdrError for a malformed one.

    A block without a positive finite ``time_increment`` has no sample rate and is refused
    (the tracker counts it as a bad block rather than guessing a rate).
    """
    cursor = CdrCursor(bytes(payload))
    stamp_ns = cursor.header()
    (_, _, _, interval, _, _, range_max) = cursor.take('f', 4, 7)
    (count,) = cursor.take('I', 4)
    end = cursor.pos + 4 * count
    if end > len(cursor.data):
        raise CdrError('LaserScan ranges cut short')
    if not (math.isfinite(interval) and interval > 0.0):
        raise CdrError(f'LaserScan time_increment {interval!r} is not a sample interval')
    dtype = np.dtype(cursor.order + 'f4')
    samples = np.frombuffer(cursor.data, dtype, count, cursor.pos).astype(np.float64)
    return ScanBlock(stamp_ns, 1.0 / float(interval), samples,
                     float(range_max))


def encode_imu(stamp_ns: int, frame_id: str, acceleration) -> bytes:
    """Return the CDR payload of an Imu carrying one linear acceleration sample [m/s^2]."""
    ax, ay, az = (float(v) for v in acceleration)
    body = _IMU_BODY.pack(0.0, 0.0, 0.0, 1.0, *_NO_ORIENTATION, 0.0, 0.0, 0.0,
                          *_ZERO_COVARIANCE, ax, ay, az, *_ZERO_COVARIANCE)
    return encode_header(stamp_ns, frame_id) + body


def decode_imu(payload: bytes, axis: str = 'x'):
    """Return (stamp [ns], the linear acceleration along ``axis`` [m/s^2]) of one Imu."""
    if axis not in AXES:
        raise ValueError(f'axis must be one of {AXES}, not {axis!r}')
    cursor = CdrCursor(bytes(payload))
    stamp_ns = cursor.header()
    cursor.take('d', 8, 4 + 9 + 3 + 9)
    acceleration = cursor.take('d', 8, 3)
    return stamp_ns, acceleration[AXES.index(axis)]
