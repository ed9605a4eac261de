"""
diagnostic_msgs from the monitor node's plain reports (levels, KeyValues, arrays).

A /diagnostics status is first a :class:`StatusReport` of plain values (strings, a Level),
which any thread may read: the node's timer gathers them, its diagnostics thread
(hypoid_ros/ros/diagnostics_thread.py) turns them into messages with :func:`status_message`.
The mesh dynamics status leaves the timer as a :class:`CoreStatusReport`, the core's values
still numbers: the diagnostics thread writes them as text too.
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

from typing import Iterable, NamedTuple, Optional, Tuple

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from hypoid_ros.common.levels import Level
from hypoid_ros.monitor.core import bool_text, DiagnosticNumbers, DiagnosticReport, WarningEvent
from hypoid_ros.monitor.report import format_values, ReportNumbers

LEVEL_BYTES = {
    Level.OK: DiagnosticStatus.OK,
    Level.WARN: DiagnosticStatus.WARN,
    Level.ERROR: DiagnosticStatus.ERROR,
    Level.STALE: DiagnosticStatus.STALE,
}

TASK_MESH_DYNAMICS = 'mesh dynamics'
TASK_RECORDER = 'mcap recorder'
TASK_FATIGUE_DAMAGE = 'fatigue damage'


class StatusReport(NamedTuple):
    """One /diagnostics status as plain values (immutable: safe to hand to another thread)."""

    name: str
    hardware_id: str
    level: Level
    message: str
    values: Tuple[Tuple[str, str], ...]

    def formatted(self) -> 'StatusReport':
        """Return the status with its values as text: this one."""
        return self


class CoreStatusReport(NamedTuple):
    """
    The mesh dynamics status as the node's timer gathers it: the core's values as numbers.

    Formatting them is most of the work of a report (a hundred numbers written as text);
    :meth:`formatted` does it on the diagnostics thread. ``values``: the key/value text
    pairs that follow the core's (the inputs').
    """

    name: str
    hardware_id: str
    level: Level
    message: str
    numbers: ReportNumbers
    values: Tuple[Tuple[str, str], ...] = ()

    def formatted(self) -> StatusReport:
        """Return the StatusReport: the core's numbers as text, then ``values``."""
        return StatusReport(self.name, self.hardware_id, self.level, self.message,
                            format_values(self.numbers) + tuple(self.values))


def status_name(node_name: str, task: str) -> str:
    """Return the stable status name ``'<node name>: <task>'``."""
    return f'{node_name}: {task}'


def key_values(pairs: Iterable) -> list:
    """Build KeyValue messages from (key, value) string pairs."""
    return [KeyValue(key=k, value=v) for k, v in pairs]


def _status(name: str, hardware_id: str, level: Level, message: str,
            values: Iterable) -> DiagnosticStatus:
    return DiagnosticStatus(
        level=LEVEL_BYTES[level], name=name, message=message, hardware_id=hardware_id,
        values=key_values(values))


def status_message(report) -> DiagnosticStatus:
    """Build the DiagnosticStatus of a StatusReport or a CoreStatusReport."""
    report = report.formatted()
    return _status(report.name, report.hardware_id, report.level, report.message,
                   report.values)


def core_status(name: str, hardware_id: str, report: DiagnosticReport) -> StatusReport:
    """Return the StatusReport of a core DiagnosticReport."""
    return StatusReport(name, hardware_id, report.level, report.message, tuple(report.values))


def core_numbers_status(name: str, hardware_id: str, report: DiagnosticNumbers,
                        values: Tuple[Tuple[str, str], ...] = ()) -> CoreStatusReport:
    """Return the CoreStatusReport of the core's DiagnosticNumbers, ``values`` after its own."""
    return CoreStatusReport(name, hardware_id, report.level, report.message, report.numbers,
                            tuple(values))


def warning_status(name: str, hardware_id: str, event: WarningEvent) -> DiagnosticStatus:
    """Build the resonance_warning DiagnosticStatus of a core WarningEvent."""
    values = (('state', ','.join(event.state)),
              ('repeat', bool_text(event.periodic))) + tuple(
        kv for kv in event.values if kv[0] != 'state')
    return _status(name, hardware_id, event.level, event.message, values)


def with_warning(status: StatusReport, warning: Optional[str]) -> StatusReport:
    """Return ``status`` with ``warning`` appended to its message, OK raised to WARN."""
    if warning is None:
        return status
    level = Level.WARN if status.level == Level.OK else status.level
    message = f'{status.message}; {warning}' if status.message else warning
    return status._replace(level=level, message=message)


def recorder_status(name: str, hardware_id: str, stats, failure: Optional[str] = None
                    ) -> StatusReport:
    """
    Status of the in-process MCAP recorder: ERROR on a recorder error, else OK.

    ``stats`` is the recorder's stats snapshot (written, dropped, files, error,
    current_file); ``failure`` a start-up error when there is no recorder at all.
    """
    if stats is None:
        return StatusReport(name, hardware_id, Level.ERROR, f'recorder not running: {failure}',
                            (('error', failure or ''),))
    error = stats.error
    level = Level.ERROR if error else Level.OK
    if error:
        message = f'recording failed: {error}'
    elif stats.dropped:
        message = f'recording, {stats.dropped} messages dropped'
    else:
        message = 'recording'
    values = (
        ('messages written', str(stats.written)),
        ('messages dropped', str(stats.dropped)),
        ('files', str(len(stats.files))),
        ('bag folder', getattr(stats, 'bag_directory', None) or ''),
        ('current file', stats.current_file or ''),
        ('error', error or ''),
    )
    return StatusReport(name, hardware_id, level, message, values)


def diagnostic_array(stamp, statuses: Iterable[DiagnosticStatus]) -> DiagnosticArray:
    """Build a DiagnosticArray with ``stamp`` (builtin_interfaces/Time) and the statuses."""
    msg = DiagnosticArray()
    msg.header.stamp = stamp
    msg.status = list(statuses)
    return msg
