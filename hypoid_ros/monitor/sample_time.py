"""
Which time a sample is taken at: its header stamp or its arrival.

A message with a header (``sensor_msgs/JointState``) says when it was measured; a burst of
messages delayed together by the transport still carries the measurement times, so dwell
times, trends and the pairing of speed with torque follow the measurement, not the delivery.
The stamp is used when the source is ``header``, the stamp is set (non-zero) and it lies
within ``max_offset_s`` of the node's clock at arrival (a sensor on another clock, or a bag
replayed without ``use_sim_time``, would otherwise shift every time); else the arrival time
is used and the reason is returned, for /diagnostics.
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

from typing import Optional, Tuple

import numpy as np

STAMP_SOURCE_HEADER = 'header'
STAMP_SOURCE_ARRIVAL = 'arrival'
STAMP_SOURCES = (STAMP_SOURCE_HEADER, STAMP_SOURCE_ARRIVAL)

REASON_NO_STAMP = 'header stamp not set'


def sample_time_ns(header_ns: int, arrival_ns: int, source: str,
                   max_offset_s: float) -> Tuple[int, Optional[str]]:
    """
    Return (time [ns], why the stamp was not used or None) of one sample.

    :param header_ns: the message's header stamp [ns]; 0 when not set.
    :param arrival_ns: the node's clock when the message arrived [ns].
    :param source: ``header`` (use the stamp when plausible) or ``arrival``.
    :param max_offset_s: largest accepted |stamp - arrival| [s].
    """
    if source != STAMP_SOURCE_HEADER:
        return arrival_ns, None
    if header_ns == 0:
        return arrival_ns, REASON_NO_STAMP
    offset_s = (header_ns - arrival_ns) * 1e-9
    if abs(offset_s) > max_offset_s:
        return arrival_ns, (f'header stamp {offset_s:+.3g} s from the clock, beyond '
                            f'max_stamp_offset_s {max_offset_s:g}')
    return header_ns, None


def sample_times_ns(header_ns, arrival_ns, source: str, max_offset_s: float):
    """
    Array form of :func:`sample_time_ns`: (times [ns], stamp used [bool]) per sample.

    :param header_ns: header stamps [ns] (int64 array; 0 where not set).
    :param arrival_ns: arrival times [ns] (int64 array, e.g. MCAP log times).
    """
    header_ns = np.asarray(header_ns, dtype=np.int64)
    arrival_ns = np.asarray(arrival_ns, dtype=np.int64)
    if source != STAMP_SOURCE_HEADER:
        return arrival_ns.copy(), np.zeros(arrival_ns.shape, dtype=bool)
    offset_s = (header_ns - arrival_ns) * 1e-9
    used = (header_ns != 0) & (np.abs(offset_s) <= max_offset_s)
    return np.where(used, header_ns, arrival_ns), used
