"""diagnostic_msgs from the monitor core's plain reports (levels, KeyValues, arrays)."""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

from typing import Iterable, Optional

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from hypoid_ros.common.levels import Level
from hypoid_ros.monitor.core import bool_text, DiagnosticReport, WarningEvent

LEVEL_BYTES = {
    Level.OK: DiagnosticStatus.OK,
    Level.WARN: DiagnosticStatus.WARN,
    Level.ERROR: DiagnosticStatus.ERROR,
    Level.STALE: DiagnosticStatus.STALE,
}

TASK_MESH_DYNAMICS = 'mesh dynamics'
TASK_RECORDER = 'mcap recorder'
TASK_FATIGUE_DAMAGE = 'fatigue damage'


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


def report_status(name: str, hardware_id: str, report: DiagnosticReport) -> DiagnosticStatus:
    """Build the DiagnosticStatus of a core DiagnosticReport."""
    return _status(name, hardware_id, report.level, report.message, report.values)


def warning_status(name: str, hardware_id: str, event: WarningEvent) -> DiagnosticStatus:
    """Build the resonance_warning DiagnosticStatus of a core WarningEvent."""
    values = (('state', ','.join(event.state)),
              ('repeat', bool_text(event.periodic))) + tuple(
        kv for kv in event.values if kv[0] != 'state')
    return _status(name, hardware_id, event.level, event.message, values)


def add_warning(status: DiagnosticStatus, warning: Optional[str]) -> None:
    """Append ``warning`` to the message and raise an OK status to WARN (None: no change)."""
    if warning is None:
        return
    if status.level == DiagnosticStatus.OK:
        status.level = DiagnosticStatus.WARN
    status.message = f'{status.message}; {warning}' if status.message else warning


def recorder_status(name: str, hardware_id: str, stats, failure: Optional[str] = None
                    ) -> DiagnosticStatus:
    """
    Status of the in-process MCAP recorder: ERROR on a recorder error, else OK.

    ``stats`` is the recorder's stats snapshot (written, dropped, files, error,
    current_file); ``failure`` a start-up error when there is no recorder at all.
    """
    if stats is None:
        return _status(name, hardware_id, Level.ERROR, f'recorder not running: {failure}',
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
    return _status(name, hardware_id, level, message, values)


def diagnostic_array(stamp, statuses: Iterable[DiagnosticStatus]) -> DiagnosticArray:
    """Build a DiagnosticArray with ``stamp`` (builtin_interfaces/Time) and the statuses."""
    msg = DiagnosticArray()
    msg.header.stamp = stamp
    msg.status = list(statuses)
    return msg
