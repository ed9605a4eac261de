"""
Housing vibration read back from a bag, with its speed reference in the same time base.

Vibration: ``sensor_msgs/msg/LaserScan`` blocks (header stamp = the first sample's time,
time_increment = 1 / sample rate, ranges = accelerations; hypoid_ros.bagio.vibration_cdr)
or ``sensor_msgs/msg/Imu`` samples (one per message, ``linear_acceleration`` along an
axis), each turned into a :class:`~hypoid_ros.vibration.records.VibrationBlock` stamped by
its header. Speed reference: ``sensor_msgs/msg/JointState`` by header stamp (where set and
plausible, as the node's ``stamp_source: header`` takes it), or ``std_msgs/msg/Float64``
speed and torque topics by log time (the node's arrival clock), each speed paired with the
latest torque logged at or before it. Times in integer ns, speeds in rpm (the vibration
layer's convention).
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

from dataclasses import dataclass, field
from typing import Dict, List, Optional

from hypoid_ros.analysis.errors import AnalyzeError
from hypoid_ros.analysis.inputs import FLOAT64_TYPE, JOINT_STATE_TYPE
from hypoid_ros.bagio import cdr, fast_mcap, vibration_cdr
from hypoid_ros.bagio.bag_folder import bag_folder_files, read_folder_channels
from hypoid_ros.bagio.mcap_reading import read_summary
from hypoid_ros.common.conventions import RPM_TO_RAD_S
from hypoid_ros.monitor.sample_time import (
    sample_time_ns, sample_times_ns, STAMP_SOURCE_HEADER)
from hypoid_ros.vibration import block_checks
from hypoid_ros.vibration.records import VibrationBlock
import numpy as np

LASER_SCAN_TYPE = 'sensor_msgs/msg/LaserScan'
IMU_TYPE = 'sensor_msgs/msg/Imu'
VIBRATION_TYPES = (LASER_SCAN_TYPE, IMU_TYPE)
DEFAULT_VIBRATION_TOPIC = '/housing_vibration'
DEFAULT_IMU_TOPIC = '/housing_imu'
SPEED_UNITS = {'rad_s': 1.0 / RPM_TO_RAD_S, 'rpm': 1.0}


@dataclass(frozen=True)
class SpeedSource:
    """
    Where the speed reference comes from.

    ``joint_states``: a JointState topic (velocity and effort of ``joint_name``), or None
    for the Float64 topics ``speed_topic`` (in ``speed_unit``: rad_s or rpm) and
    ``torque_topic``. ``max_stamp_offset_s``: the node's limit on |stamp - log time|.
    """

    joint_states: Optional[str] = '/joint_states'
    joint_name: str = 'pinion'
    speed_topic: str = '/pinion_speed'
    torque_topic: str = '/pinion_torque'
    speed_unit: str = 'rad_s'
    max_stamp_offset_s: float = 1.0

    def topics(self) -> Dict[str, str]:
        """Return {topic: expected type} of this source."""
        if self.joint_states:
            return {self.joint_states: JOINT_STATE_TYPE}
        return {self.speed_topic: FLOAT64_TYPE, self.torque_topic: FLOAT64_TYPE}


@dataclass(frozen=True, eq=False)
class VibrationInputs:
    """
    A bag's vibration blocks and speed reference (stamps [ns], rpm, N*m).

    ``refused``: the blocks outside the input contract left out, counted by reason (the
    node's, hypoid_ros.vibration.block_checks: saturated, not finite, rate or length
    outside it, stamp off the log time by more than the speed source's limit).
    """

    topic: str
    blocks: List[VibrationBlock]
    speed_t_ns: np.ndarray
    speed_rpm: np.ndarray
    torque_n_m: np.ndarray
    refused: Dict[str, int] = field(default_factory=dict)


def _types(summary) -> Dict[str, str]:
    out = {}
    for channel in summary.channels.values():
        schema = summary.schemas.get(channel.schema_id)
        out.setdefault(channel.topic, schema.name if schema is not None else '')
    return out


def _check_topics(path: str, summary, wanted) -> None:
    """
    Raise AnalyzeError for a missing topic (listing the bag's) or one of another type.

    ``wanted``: (topic, accepted types) pairs.
    """
    types = _types(summary)
    listing = ', '.join(f'{t} ({types[t]})' for t in sorted(types)) or 'none'
    missing = list(dict.fromkeys(t for t, _ in wanted if t not in types))
    if missing:
        raise AnalyzeError(f'{path}: no topic {", ".join(missing)} in the bag; it has: '
                           f'{listing}')
    for topic, accepted in wanted:
        if types[topic] not in accepted:
            raise AnalyzeError(f'{path}: {topic} is {types[topic] or "without a schema"}, '
                               f'expected {" or ".join(accepted)}')


def _read(path: str, wanted):
    """Return (summary, messages) of the wanted (topic, types) of a bag file or folder."""
    files = bag_folder_files(path)

    def topics_of(summary):
        _check_topics(path, summary, wanted)
        return list(dict.fromkeys(t for t, _ in wanted))
    if files is not None:
        return read_folder_channels(files, topics_of)
    _, summary = read_summary(path)
    return summary, fast_mcap.read_channels(path, topics_of(summary), summary)


def read_vibration_inputs(path: str, topic: str = DEFAULT_VIBRATION_TOPIC,
                          speed: SpeedSource = SpeedSource(),
                          imu_axis: str = 'x',
                          imu_sample_rate_hz: Optional[float] = None) -> VibrationInputs:
    """
    Read the vibration blocks of ``topic`` and the speed reference of a bag (or folder).

    ``topic`` may carry LaserScan blocks or Imu samples (``imu_axis``: x, y or z) at
    ``imu_sample_rate_hz`` (the node's parameter, so that both track alike; None: 1 / the
    median interval of their stamps).
    AnalyzeError (one line, naming the file and the topic) for a missing topic, a topic of
    another type, a topic without messages or a payload that is not valid CDR.
    """
    if imu_axis not in vibration_cdr.AXES:
        raise AnalyzeError(f'imu axis must be one of {", ".join(vibration_cdr.AXES)}, '
                           f'not {imu_axis!r}')
    wanted = [(topic, VIBRATION_TYPES)] + [(t, (kind,)) for t, kind in speed.topics().items()]
    _, messages = _read(path, wanted)
    for name, m in messages.items():
        if len(m.log_time_ns) == 0:
            raise AnalyzeError(f'{path}: no messages on {name}')
    blocks, refused = _blocks(path, messages[topic], imu_axis, speed.max_stamp_offset_s,
                              imu_sample_rate_hz)
    t_ns, rpm, torque = _speed_reference(path, messages, speed)
    return VibrationInputs(topic=topic, blocks=blocks, speed_t_ns=t_ns, speed_rpm=rpm,
                           torque_n_m=torque, refused=refused)


def _kept(items, max_stamp_offset_s):
    """Return the (log time, stamp, rate, samples, problem) items the node would take."""
    blocks, refused = [], {}
    for log_ns, stamp_ns, rate, samples, problem in items:
        # As the node: the header stamp within max_stamp_offset_s of the arrival (the log
        # time), then the block's own contract.
        _, off = sample_time_ns(stamp_ns, int(log_ns), STAMP_SOURCE_HEADER,
                                max_stamp_offset_s)
        reason = block_checks.REASON_STAMP if off is not None else problem
        if reason is None:
            blocks.append(VibrationBlock(stamp_ns, rate, samples))
        else:
            refused[reason] = refused.get(reason, 0) + 1
    return blocks, refused


def _blocks(path: str, m, imu_axis: str, max_stamp_offset_s: float,
            imu_sample_rate_hz: Optional[float]):
    payloads = [m.payload(i) for i in range(len(m.log_time_ns))]
    try:
        if m.schema_name == LASER_SCAN_TYPE:
            scans = [vibration_cdr.decode_laser_scan(p) for p in payloads]
            items = [(t, s.stamp_ns, s.sample_rate_hz, s.samples,
                      block_checks.scan_problem(s.sample_rate_hz, s.samples, s.range_max))
                     for t, s in zip(m.log_time_ns, scans)]
            return _kept(items, max_stamp_offset_s)
        samples = [vibration_cdr.decode_imu(p, imu_axis) for p in payloads]
    except cdr.CdrError as exc:
        raise AnalyzeError(f'{path}: {m.topic}: a message payload is not valid CDR of '
                           f'{m.schema_name} ({exc})') from None
    stamps = np.array([s for s, _ in samples], dtype=np.int64)
    rate = imu_sample_rate_hz or imu_rate_hz(path, m.topic, stamps)
    items = [(t, int(s), rate, np.array([v], dtype=np.float64), block_checks.sample_problem(v))
             for t, (s, v) in zip(m.log_time_ns, samples)]
    return _kept(items, max_stamp_offset_s)


def imu_rate_hz(path: str, topic: str, stamps_ns: np.ndarray) -> float:
    """
    Return an Imu topic's sample rate: 1 / the median interval between stamps.

    An Imu message carries no sample interval; the median is immune to the odd late or
    lost sample. AnalyzeError when the stamps give none (one sample, or all equal).
    """
    steps = np.diff(np.sort(stamps_ns))
    steps = steps[steps > 0]
    if not steps.size:
        raise AnalyzeError(f'{path}: {topic}: the Imu stamps give no sample interval')
    return 1e9 / float(np.median(steps))


def _speed_reference(path: str, messages, speed: SpeedSource):
    if speed.joint_states:
        m = messages[speed.joint_states]
        try:
            kept, velocity, effort, _, _, stamps = cdr.joint_samples(
                [m.payload(i) for i in range(len(m.log_time_ns))], speed.joint_name)
        except (cdr.CdrError, UnicodeDecodeError) as exc:
            raise AnalyzeError(f'{path}: {speed.joint_states}: a message payload is not '
                               f'valid CDR of {JOINT_STATE_TYPE} ({exc})') from None
        if not kept.size:
            raise AnalyzeError(f'{path}: no joint {speed.joint_name!r} in '
                               f'{speed.joint_states}')
        t_ns, _ = sample_times_ns(stamps, m.log_time_ns[kept].astype(np.int64),
                                  STAMP_SOURCE_HEADER, speed.max_stamp_offset_s)
        return t_ns, velocity / RPM_TO_RAD_S, effort
    if speed.speed_unit not in SPEED_UNITS:
        raise AnalyzeError(f'speed unit must be one of {", ".join(SPEED_UNITS)}, not '
                           f'{speed.speed_unit!r}')
    s, q = messages[speed.speed_topic], messages[speed.torque_topic]
    t_ns = s.log_time_ns.astype(np.int64)
    torque_t = q.log_time_ns.astype(np.int64)
    try:
        rpm = fast_mcap.decode_float64(s) * SPEED_UNITS[speed.speed_unit]
        torque = fast_mcap.decode_float64(q)
    except cdr.CdrError as exc:
        raise AnalyzeError(f'{path}: a payload of {speed.speed_topic} or '
                           f'{speed.torque_topic} is not valid CDR of {FLOAT64_TYPE} '
                           f'({exc})') from None
    latest = np.searchsorted(torque_t, t_ns, side='right') - 1
    paired = np.where(latest >= 0, torque[np.clip(latest, 0, None)], np.nan)
    return t_ns, rpm, paired
