"""
The housing vibration of a bag, offline: order tracking, resonances, the model's critical speeds.

The bag's vibration blocks and speed reference (:mod:`hypoid_ros.analysis.vibration_inputs`)
go through the same :class:`~hypoid_ros.vibration.tracking.OrderTracker` the node runs
(``track_orders``); the mesh-harmonic order cuts of each loaded flank are searched for
resonances (``identify_gear_and_path``: the housing path's peaks from the raw cuts, the
gear pair's from the cuts with that path taken out), matched to the gear pair model's
critical speeds of that flank and harmonic, or left to the housing transfer path.
:func:`summary_lines` is what ``analyze`` prints; the files are written by
:mod:`hypoid_ros.analysis.vibration_writers`.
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
from typing import Optional, Tuple

from hypoid_ros.analysis.errors import AnalyzeError
from hypoid_ros.analysis.vibration_inputs import (
    DEFAULT_VIBRATION_TOPIC, read_vibration_inputs, SpeedSource, VibrationInputs)
from hypoid_ros.common.conventions import FLANKS
from hypoid_ros.vibration.path_corrected import identify_gear_and_path
from hypoid_ros.vibration.records import SOURCE_GEAR
from hypoid_ros.vibration.settings import TrackingSettings
from hypoid_ros.vibration.tracking import track_orders
import numpy as np

# Critical speeds are listed up to this multiple of the run's top speed: a peak is matched
# within identify_resonances' tolerance (10 %), so a mode just above the run still counts.
CRITICAL_SPEED_MARGIN = 1.2
# A flank is searched for resonances when it has at least this many revolution blocks
# (the SDOF fit needs 12 points across a peak; fewer blocks cannot hold one).
MIN_BLOCKS_PER_FLANK = 24


@dataclass(frozen=True)
class VibrationJob:
    """
    Where a bag's housing vibration is and how it is tracked (picklable, for Dask workers).

    ``topic``: the LaserScan or Imu topic; ``required``: a bag without it is an error (the
    topic was asked for) rather than a bag without vibration; ``imu_axis``: the
    linear_acceleration axis of an Imu topic; ``imu_sample_rate_hz`` its rate as the node's
    ``imu_sample_rate_hz`` parameter declares it (None, without the node's params: taken
    from the stamps); ``settings``: the tracker's (None: the defaults with the gear pair's
    pinion teeth).
    """

    topic: str = DEFAULT_VIBRATION_TOPIC
    required: bool = False
    imu_axis: str = 'x'
    imu_sample_rate_hz: Optional[float] = None
    settings: Optional[TrackingSettings] = None


@dataclass(frozen=True, eq=False)
class VibrationResult:
    """
    What the housing vibration of one bag gave.

    ``amplitudes``: the OrderAmplitudes of every revolution block; ``mesh_orders`` the
    mesh harmonics' orders searched for resonances; ``resonances`` the identified ones of
    every flank, by flank then speed; ``critical_speeds`` the model's of the flanks the run
    loaded (mesh harmonics, up to CRITICAL_SPEED_MARGIN x the top speed); ``flanks`` the
    loaded flanks searched; ``speed_range_rpm`` the run's |speed| range over the blocks;
    ``refused`` the blocks left out by reason (VibrationInputs).
    """

    topic: str
    settings: TrackingSettings
    amplitudes: tuple
    mesh_orders: Tuple[float, ...]
    resonances: tuple
    critical_speeds: tuple
    flanks: Tuple[str, ...]
    speed_range_rpm: Tuple[float, float]
    refused: dict = field(default_factory=dict)


def has_topic(mcap_summary, topic: str) -> bool:
    """Return whether a bag's MCAP summary lists ``topic``."""
    return any(channel.topic == topic for channel in mcap_summary.channels.values())


def speed_source_of(job, node_config) -> SpeedSource:
    """Return the speed reference the monitor reads (joint states or Float64 topics)."""
    from hypoid_ros.params.node_config import INPUT_MODE_JOINT_STATE
    if job.joint_states or node_config.input_mode == INPUT_MODE_JOINT_STATE:
        return SpeedSource(joint_states=job.joint_states or '/joint_states',
                           joint_name=job.joint_name or node_config.joint_name,
                           max_stamp_offset_s=node_config.max_stamp_offset_s)
    return SpeedSource(joint_states=None, speed_topic=job.speed_topic,
                       torque_topic=job.torque_topic,
                       max_stamp_offset_s=node_config.max_stamp_offset_s)


def params_vibration_job(path: str, node_name: str, namespace: str, gear_pair_path=None
                         ) -> VibrationJob:
    """
    Return the VibrationJob of a params file's vibration parameters, as the node reads them.

    The LaserScan topic (else the Imu topic) resolved in ``namespace``, the Imu axis, the
    tracker's settings (``vibration_tracking.<field>``) for the gear pair's pinion.
    ParamsError names the file and the parameter.
    """
    from hypoid_ros.analysis.errors import ParamsError
    from hypoid_ros.common.errors import ConfigError
    from hypoid_ros.dynamics.config import load_gear_pair
    from hypoid_ros.params.params_file import load_vibration_config, ParamsFileError
    teeth = load_gear_pair(gear_pair_path or None).pinion.teeth
    try:
        config, settings = load_vibration_config(path, node_name, teeth, namespace)
    except (ConfigError, ParamsFileError) as exc:
        raise ParamsError(f'{path}: {exc}') from None
    topic = config.vibration_topic or config.imu_topic
    if not topic.startswith('/'):
        topic = namespace.rstrip('/') + '/' + topic
    return VibrationJob(topic=topic, required=False, imu_axis=config.imu_axis,
                        imu_sample_rate_hz=config.imu_sample_rate_hz, settings=settings)


def tracking_settings_for(job: VibrationJob, analysis) -> TrackingSettings:
    """Return the job's tracker settings with the gear pair's pinion teeth."""
    settings = job.settings if job.settings is not None else TrackingSettings()
    return settings.with_values(pinion_teeth=int(analysis.pinion_teeth))


def run_vibration(inputs: VibrationInputs, analysis, settings: TrackingSettings
                  ) -> VibrationResult:
    """
    Track the orders of a bag's vibration and identify the resonances of each flank.

    ``analysis``: the nominal model's GearPairAnalysis (its critical speeds are matched);
    ``settings``: the tracker's, with the pair's pinion teeth. AnalyzeError when no
    revolution block could be tracked (no speed over the vibration, or too slow).
    """
    amplitudes = track_orders(inputs.blocks, inputs.speed_t_ns, inputs.speed_rpm,
                              inputs.torque_n_m, settings)
    if not amplitudes:
        raise AnalyzeError(f'{inputs.topic}: no revolution block could be tracked (the '
                           'speed reference does not cover the vibration, or |speed| < '
                           f'{settings.min_speed_rpm:g} rpm throughout)')
    teeth = settings.pinion_teeth
    mesh_orders = tuple(float(teeth * h) for h in range(1, settings.mesh_harmonics + 1))
    speeds = np.abs([item.speed_rpm for item in amplitudes])
    top = float(speeds.max())
    flanks = tuple(f for f in FLANKS
                   if sum(item.flank == f for item in amplitudes) >= MIN_BLOCKS_PER_FLANK)
    critical, resonances = [], []
    for flank in flanks:
        found = analysis.critical_speeds((0.0, CRITICAL_SPEED_MARGIN * top),
                                         harmonics=tuple(range(1, settings.mesh_harmonics
                                                               + 1)), flank=flank)
        critical.extend(found)
        mine = [item for item in amplitudes if item.flank == flank]
        resonances.extend(identify_gear_and_path(mine, mesh_orders, flank, found,
                                                 pinion_teeth=teeth))
    return VibrationResult(
        topic=inputs.topic, settings=settings, amplitudes=tuple(amplitudes),
        mesh_orders=mesh_orders, resonances=tuple(resonances),
        critical_speeds=tuple(critical), flanks=flanks,
        speed_range_rpm=(float(speeds.min()), top), refused=dict(inputs.refused))


def bag_vibration(path: str, job: VibrationJob, speed: SpeedSource, analysis
                  ) -> VibrationResult:
    """Read a bag's vibration and speed reference and run :func:`run_vibration` on them."""
    inputs = read_vibration_inputs(path, job.topic, speed, job.imu_axis,
                                   job.imu_sample_rate_hz)
    return run_vibration(inputs, analysis, tracking_settings_for(job, analysis))


def resonance_line(item) -> str:
    """Return one identified resonance as ``analyze`` prints it."""
    text = ('order {:g} {}: {:.1f} rpm ({:.1f} .. {:.1f}), {:.1f} Hz, damping {:.4f} '
            '({:.4f} .. {:.4f}): '.format(item.order, item.flank, item.speed_rpm,
                                          *item.speed_ci_rpm, item.frequency_hz,
                                          item.damping_ratio, *item.damping_ci))
    if item.source == SOURCE_GEAR:
        text += 'mode {} {} (model {:.1f} rpm, shift {:+.2f} %)'.format(
            item.matched.mode_index + 1, item.matched.mode_label, item.matched.speed_rpm,
            item.shift_percent)
    else:
        text += item.source
    if item.also_on_orders:
        text += '; also on order {}'.format(', '.join('{:g}'.format(o)
                                                      for o in item.also_on_orders))
    return text


def summary_lines(result: VibrationResult) -> list:
    """Return the printed summary of a bag's housing vibration."""
    blocks = result.amplitudes
    unobservable = sum(not item.observable.all() for item in blocks)
    lines = ['housing vibration on {}: {} revolution blocks of {} revolutions, {:.0f} .. '
             '{:.0f} rpm, flank {}{}'.format(
                 result.topic, len(blocks), result.settings.revolutions_per_block,
                 *result.speed_range_rpm, ', '.join(result.flanks) or 'none loaded',
                 '; {} with orders unobservable (NaN)'.format(unobservable)
                 if unobservable else '')]
    if result.refused:
        lines.append('  blocks left out (outside the input contract): {}'.format(', '.join(
            '{} {}'.format(count, reason) for reason, count in sorted(result.refused.items()))))
    if not result.resonances:
        lines.append('  no resonance identified in the mesh-order cuts ({})'.format(
            ', '.join('{:g}'.format(o) for o in result.mesh_orders)))
    lines += ['  ' + resonance_line(item) for item in result.resonances]
    return lines
