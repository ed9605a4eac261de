"""
CDR without rclpy: the input types offline analysis reads, the node's fixed-layout outputs.

Payloads are plain CDR (XCDR version 1) as ROS 2's rmw writes them: a 4-byte encapsulation
header, the representation identifier (``00 01`` CDR little-endian, ``00 00`` CDR
big-endian; OMG DDSI-RTPS 2.5, section 10) and two option bytes, then the fields, each
aligned to its own size counted from the end of that header (doubles on 8; OMG DDS-XTypes
1.3, section 7.4, data representation). A payload that does not decode raises CdrError.

The live node decodes and encodes std_msgs/Float64 and geometry_msgs/Vector3Stamped here
(a few struct calls) instead of through rclpy's serialization, which converts through a
Python message object and costs tens of microseconds per message; the bytes are those
rclpy writes (test/bagio/test_cdr_live.py compares them).
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

from functools import lru_cache
import struct
from typing import List, NamedTuple, Sequence

import numpy as np

CDR_LE_HEADER = bytes((0, 1, 0, 0))
_HEADER = 4


class CdrError(ValueError):
    """A payload that is not a valid CDR encoding of the expected type."""


def _byte_order(payload: bytes) -> str:
    if len(payload) < _HEADER or payload[0] != 0 or payload[1] not in (0, 1):
        raise CdrError('not a plain CDR payload (encapsulation header)')
    return '<' if payload[1] == 1 else '>'


_FLOAT64_LE = struct.Struct('<4xd')
_FLOAT64_BE = struct.Struct('>4xd')
_DOUBLE = struct.Struct('<d')
STAMP = struct.Struct('<iI')
_VECTOR = struct.Struct('<3d')


def float64_value(payload: bytes) -> float:
    """Return the value of one std_msgs/msg/Float64 CDR payload (either byte order)."""
    if len(payload) == 12 and payload[:4] == CDR_LE_HEADER:
        return _FLOAT64_LE.unpack(payload)[0]
    order = _byte_order(payload)
    if len(payload) < 12:
        raise CdrError('Float64 payload shorter than 12 bytes')
    return (_FLOAT64_LE if order == '<' else _FLOAT64_BE).unpack_from(payload)[0]


def encode_float64(value: float) -> bytes:
    """Return the little-endian CDR payload of a std_msgs/msg/Float64."""
    return CDR_LE_HEADER + _DOUBLE.pack(value)


@lru_cache(maxsize=8)
def frame_field(frame_id: str, align: int = 8) -> bytes:
    """
    Return frame_id as a CDR string and the padding that aligns the next field.

    The string is its length with the NUL, the bytes and the NUL; the padding (counted
    after the encapsulation header: stamp 8 bytes, length 4, the string) brings the next
    field to ``align`` bytes (8 before doubles, 4 before floats).
    """
    name = frame_id.encode('utf-8') + b'\0'
    return struct.pack('<I', len(name)) + name + bytes((-(12 + len(name))) % align)


def encode_header(stamp_ns: int, frame_id: str, align: int = 8) -> bytes:
    """Return the CDR encapsulation and a std_msgs/Header, padded for the next field."""
    sec, nanosec = divmod(int(stamp_ns), 1_000_000_000)
    return CDR_LE_HEADER + STAMP.pack(sec, nanosec) + frame_field(frame_id, align)


def encode_vector3_stamped(stamp_ns: int, frame_id: str, x: float, y: float,
                           z: float) -> bytes:
    """Return the little-endian CDR payload of a geometry_msgs/msg/Vector3Stamped."""
    return encode_header(stamp_ns, frame_id) + _VECTOR.pack(x, y, z)


def decode_float64(payloads) -> np.ndarray:
    """
    Values of std_msgs/msg/Float64 payloads.

    ``payloads``: a (count, 12) uint8 array of little-endian CDR (one vectorised view) or
    any sequence of bytes (either byte order).
    """
    if isinstance(payloads, np.ndarray) and payloads.ndim == 2 and payloads.shape[1] == 12:
        # Strided views: the header as one uint32 per row, the double behind it (unaligned).
        rows, row_bytes = payloads.shape[0], payloads.strides[0]
        header = np.ndarray((rows,), '<u4', payloads, 0, (row_bytes,))
        if rows == 0 or bool((header == np.frombuffer(CDR_LE_HEADER, '<u4')[0]).all()):
            return np.ndarray((rows,), '<f8', payloads, _HEADER, (row_bytes,)).astype(
                np.float64)
    values = np.empty(len(payloads), dtype=np.float64)
    for i, payload in enumerate(payloads):
        payload = bytes(payload)
        order = _byte_order(payload)
        if len(payload) < 12:
            raise CdrError('Float64 payload shorter than 12 bytes')
        values[i] = struct.unpack_from(order + 'd', payload, _HEADER)[0]
    return values


class CdrCursor:
    """Reads CDR primitives from one payload, keeping the alignment rules."""

    def __init__(self, payload: bytes):
        self.data = payload
        self.order = _byte_order(payload)
        self.pos = _HEADER

    def _align(self, size: int) -> None:
        self.pos += (-(self.pos - _HEADER)) % size

    def take(self, fmt: str, size: int, count: int = 1) -> tuple:
        self._align(size)
        end = self.pos + size * count
        if end > len(self.data):
            raise CdrError('payload cut short')
        values = struct.unpack_from(f'{self.order}{count}{fmt}', self.data, self.pos)
        self.pos = end
        return values

    def string(self) -> str:
        (length,) = self.take('I', 4)
        end = self.pos + length
        if length == 0 or end > len(self.data):
            raise CdrError('bad string length')
        text = self.data[self.pos:end - 1].decode('utf-8')
        self.pos = end
        return text

    def header(self) -> int:
        """Read a std_msgs/Header; return its stamp [ns] (the frame_id is skipped)."""
        sec, nanosec = self.take('i', 4)[0], self.take('I', 4)[0]
        self.string()
        return sec * 1_000_000_000 + nanosec

    def doubles(self) -> tuple:
        (count,) = self.take('I', 4)
        return self.take('d', 8, count) if count else ()


class JointStateFields(NamedTuple):
    """The fields of a sensor_msgs/msg/JointState that analysis uses."""

    name: List[str]
    position: tuple
    velocity: tuple
    effort: tuple
    stamp_ns: int = 0


def decode_joint_state(payload: bytes) -> JointStateFields:
    """Decode one sensor_msgs/msg/JointState CDR payload (the header's frame_id skipped)."""
    cursor = CdrCursor(bytes(payload))
    stamp_ns = cursor.header()
    (count,) = cursor.take('I', 4)
    if count > len(cursor.data):
        raise CdrError('bad sequence length')
    names = [cursor.string() for _ in range(count)]
    return JointStateFields(names, cursor.doubles(), cursor.doubles(), cursor.doubles(),
                            stamp_ns)


def encode_joint_state(stamp_ns: int, frame_id: str, names: Sequence[str],
                       position=(), velocity=(), effort=()) -> bytes:
    """
    Return the little-endian CDR payload of a sensor_msgs/msg/JointState.

    The bytes rclpy writes, except that every alignment padding byte is zero (rclpy leaves
    them as they were in memory), so that a file of them is the same on every run.
    """
    out = bytearray(encode_header(stamp_ns, frame_id, align=4))

    def pad(size):
        out.extend(bytes((-(len(out) - _HEADER)) % size))
    out.extend(struct.pack('<I', len(names)))
    for name in names:
        pad(4)
        text = name.encode('utf-8') + b'\0'
        out.extend(struct.pack('<I', len(text)) + text)
    for values in (position, velocity, effort):
        pad(4)
        out.extend(struct.pack('<I', len(values)))
        if len(values):
            pad(8)
            out.extend(struct.pack(f'<{len(values)}d', *values))
    return bytes(out)


def joint_samples(payloads: Sequence[bytes], joint: str):
    """
    Velocity [rad/s] and effort [N*m] of ``joint`` in each JointState payload.

    Returns (kept, velocity, effort, velocity_missing, effort_missing, stamp_ns): ``kept``
    indexes the payloads that name the joint (the node skips the others); a value the
    message does not carry is NaN and flagged missing; ``stamp_ns`` is each kept message's
    header stamp (0 where not set).
    """
    kept, velocity, effort, v_missing, e_missing, stamps = [], [], [], [], [], []
    for k, payload in enumerate(payloads):
        msg = decode_joint_state(payload)
        if joint not in msg.name:
            continue
        i = msg.name.index(joint)
        kept.append(k)
        v_missing.append(i >= len(msg.velocity))
        e_missing.append(i >= len(msg.effort))
        velocity.append(msg.velocity[i] if i < len(msg.velocity) else np.nan)
        effort.append(msg.effort[i] if i < len(msg.effort) else np.nan)
        stamps.append(msg.stamp_ns)
    return (np.array(kept, dtype=np.int64), np.array(velocity, dtype=np.float64),
            np.array(effort, dtype=np.float64), np.array(v_missing, dtype=bool),
            np.array(e_missing, dtype=bool), np.array(stamps, dtype=np.int64))
