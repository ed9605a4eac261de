"""
The monitor node's own recording: the topics of ``mcap_topics`` into an McapRecorder.

Inputs are recorded as the raw subscription received them, outputs as they were published
(the same bytes), each at the time of its input sample. A recorder that cannot start or
fails later never stops the monitoring: the failure is logged once when it starts and once
when recording resumes, and shows in the node's recorder status on /diagnostics.
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

from typing import Optional

from hypoid_ros.monitor.input_loss import NO_SEQUENCE
from hypoid_ros.ros import diagnostics as diag
from hypoid_ros.ros.monitor_startup import default_mcap_directory


def sequence_number(sequence) -> int:
    """Return a publisher sequence number for the recorder (0: none given)."""
    return 0 if sequence in NO_SEQUENCE else int(sequence)


# Graph look-ups for the publishers' QoS of an input topic before the subscription's is kept.
QOS_LOOKUPS = 20


class NodeRecording:
    """What the node records, and where; inactive until :meth:`start`."""

    def __init__(self, node):
        """Keep the node (its config, logger and graph); nothing is recorded yet."""
        self._node = node
        self.recorder = None
        # Why the recorder could not be created at all (None: it was, or not asked for).
        self.failure: Optional[str] = None
        self._error: Optional[str] = None
        # Recordable name -> topic of the recorder.
        self._topics = {}
        # Input topic -> graph look-ups left for its publishers' offered QoS.
        self._qos_lookups = {}

    @property
    def active(self) -> bool:
        """Whether anything is recorded."""
        return bool(self._topics)

    def start(self, inputs, outputs) -> None:
        """
        Create the recorder and declare the wanted topics among ``inputs`` and ``outputs``.

        Both are (recordable name, subscription or publisher) pairs.
        """
        node = self._node
        cfg = node.node_config
        wanted = set(cfg.mcap_topics)
        input_names = {name for name, _ in inputs}
        directory = cfg.mcap_directory or default_mcap_directory()
        try:
            from hypoid_ros.ros.mcap_recorder import McapRecorder
            recorder = McapRecorder(
                directory, prefix=cfg.mcap_prefix,
                flush_period_s=cfg.mcap_flush_period_s, queue_size=cfg.mcap_queue_size,
                max_file_bytes=cfg.mcap_max_file_bytes or None,
                max_file_duration_s=cfg.mcap_max_file_duration_s or None)
            for name, endpoint in list(inputs) + list(outputs):
                if name in wanted:
                    qos = getattr(endpoint, 'qos_profile', None)
                    recorder.add_topic(endpoint.topic_name, endpoint.msg_type, qos)
                    self._topics[name] = endpoint.topic_name
                    if name in input_names:
                        self._qos_lookups[endpoint.topic_name] = QOS_LOOKUPS
        except Exception as exc:  # noqa: B902 - recording must never stop the monitoring
            self.failure = f'{type(exc).__name__}: {exc}'
            node.get_logger().error(f'MCAP recording disabled: {self.failure}')
            self._topics = {}
            return
        self.recorder = recorder
        stats = recorder.stats
        self._error = stats.error
        if stats.error:
            node.get_logger().error(
                f'MCAP recording cannot start: {stats.error} (retrying every '
                f'{recorder.retry_period_s:g} s; the monitoring goes on)')
        else:
            node.get_logger().info(
                f'recording {", ".join(sorted(self._topics.values()))} to '
                f'{stats.bag_directory}')

    def record_input(self, name: str, data: bytes, t_ns: int, sequence=None) -> None:
        """
        Record the CDR bytes of an input sample, with its publishers' offered QoS.

        ``sequence``: the publisher's sequence number of the sample (None: not given); the
        log keeps it as the message's sequence, so its gaps are the samples lost.
        """
        topic = self._topics.get(name)
        if topic is None:
            return
        lookups = self._qos_lookups.get(topic)
        if lookups:
            # The offered QoS of the publishers, as ros2 bag record stores it, so that a
            # playback reaches the same (e.g. reliable) subscribers.
            publishers = self._node.get_publishers_info_by_topic(topic)
            if publishers:
                self.recorder.set_offered_qos(
                    topic, [p.qos_profile for p in publishers],
                    str(publishers[0].topic_type_hash))
                lookups = 0
            else:
                lookups -= 1
            self._qos_lookups[topic] = lookups
        self.recorder.write_serialized(topic, data, t_ns, t_ns, sequence_number(sequence))

    def record_output(self, name: str, data: bytes, t_ns: int) -> None:
        """Record the CDR bytes of a published output."""
        topic = self._topics.get(name)
        if topic is not None:
            self.recorder.write_serialized(topic, data, t_ns, t_ns)

    def check(self) -> None:
        """Log a recording failure once when it starts and once when recording resumes."""
        if self.recorder is None:
            return
        stats = self.recorder.stats
        if stats.error == self._error:
            return
        if stats.error:
            self._node.get_logger().error(
                f'MCAP recording failed: {stats.error} ({stats.dropped} messages dropped so '
                f'far; retrying every {self.recorder.retry_period_s:g} s)')
        else:
            self._node.get_logger().info(
                f'MCAP recording resumed: writing {stats.current_file}')
        self._error = stats.error

    def status(self, name: str, hardware_id: str) -> diag.StatusReport:
        """Return the recorder's StatusReport (``mcap_enabled`` nodes only)."""
        stats = self.recorder.stats if self.recorder is not None else None
        return diag.recorder_status(name, hardware_id, stats, self.failure)

    def close(self) -> None:
        """Finish the bag (summary, statistics); nothing is recorded afterwards."""
        recorder, self.recorder = self.recorder, None
        self._topics = {}
        if recorder is not None:
            recorder.close()
