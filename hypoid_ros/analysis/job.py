"""
The analysis of one bag: what it needs (FileJob), what it found (FileReport), and the run.

``analyze_file`` is the single path of serial and fleet analysis (hypoid_ros.fleet runs it
on Dask workers): the bag's inputs, the surface and rating the node would use, the offline
monitor pass, the per-sample table and plot, the durability outputs when asked, and the
housing vibration's (order tracking, resonances) when the bag has the vibration topic.
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

from dataclasses import dataclass
import os
import sys
import time
from typing import Optional

from hypoid_ros.analysis.errors import AnalyzeError
from hypoid_ros.analysis.inputs import read_bag, read_inputs
from hypoid_ros.analysis.vibration_run import VibrationJob
from hypoid_ros.monitor.config import MonitorConfig
from hypoid_ros.params.node_config import NodeConfig

DEFAULT_PART_MB = 256


def load_surface_for(node_config: NodeConfig):
    """Load the surface the node would use with this configuration (built where allowed)."""
    from hypoid_ros.surface.location import (
        load_configured_surface, surface_files, SurfaceLoadError)
    files = surface_files(node_config.gear_pair_path, node_config.surface_path,
                          node_config.surface_options_path)
    try:
        return load_configured_surface(files, node_config.allow_build)
    except SurfaceLoadError as exc:
        raise AnalyzeError(str(exc)) from None


@dataclass(frozen=True)
class DurabilityJob:
    """The durability outputs of each bag: options and rating data file."""

    config: object            # hypoid_ros.durability.config.DurabilityConfig
    rating_path: str

    def damage_model(self):
        """Return the DamageModel (built once per process)."""
        from hypoid_ros.analysis.durability_run import damage_model_for
        return damage_model_for(self.rating_path, self.config.below_endurance)


@dataclass(frozen=True)
class FileJob:
    """Everything the analysis of one file needs (picklable: it travels to Dask workers)."""

    monitor_config: MonitorConfig
    node_config: NodeConfig
    output_dir: str
    speed_topic: str = '/pinion_speed'
    torque_topic: str = '/pinion_torque'
    joint_states: str = ''
    joint_name: str = ''
    plot: bool = True
    parquet: bool = True
    durability: Optional[DurabilityJob] = None
    # A fleet bag larger than this is read in parts of about this much compressed chunk
    # data, one task each, then analysed once (0: never).
    part_bytes: int = DEFAULT_PART_MB * 2**20
    # The housing vibration: tracked when the bag has its topic (None: never).
    vibration: Optional[VibrationJob] = VibrationJob()


@dataclass
class FileReport:
    """What ``analyze_file`` found and wrote for one bag."""

    path: str
    result: object            # hypoid_ros.analysis.offline.AnalysisResult
    summary: object           # hypoid_ros.analysis.summary.Summary
    read_s: float
    core_s: float
    written: list
    durability: Optional[dict] = None   # durability_report's result with --durability
    mcap_summary: object = None         # the bag's MCAP summary (channels, metadata index)
    vibration: object = None            # analysis.vibration_run.VibrationResult, or None


def analyze_file(path: str, job: FileJob, get_surface, mcap_summary=None,
                 messages=None) -> FileReport:
    """
    Analyse one bag and write its outputs; the single path of serial and fleet analysis.

    ``get_surface()`` returns the response surface; it is called after the bag is read, so
    a bag that cannot be analysed is reported before any surface build. ``mcap_summary``
    and ``messages``: see read_inputs (a large file read in parts). Raises AnalyzeError or
    BagError (one line, naming the file) for a file that cannot be analysed.
    """
    from hypoid_ros.analysis.offline import analyze_samples
    from hypoid_ros.analysis.summary import summarize
    from hypoid_ros.monitor.tooth_safety import load_tooth_safety, RatingLoadError
    t0 = time.perf_counter()
    if messages is None:
        mcap_summary, messages = read_bag(path, job, job.node_config, mcap_summary)
    bag_s = time.perf_counter() - t0
    inputs, read_s = read_inputs(path, job, job.node_config, mcap_summary, messages)
    read_s += bag_s
    surface = get_surface()
    try:
        # As the node: the rating of the gear pair, checked against the surface.
        safety = load_tooth_safety(job.node_config.rating_path, surface)
    except RatingLoadError as exc:
        raise AnalyzeError(str(exc)) from None
    t0 = time.perf_counter()
    result = analyze_samples(surface, job.monitor_config, safety=safety, **inputs)
    core_s = time.perf_counter() - t0
    summary = summarize(result, surface, job.monitor_config, safety)
    stem = os.path.splitext(os.path.basename(path))[0]
    written = []
    try:
        os.makedirs(job.output_dir, exist_ok=True)
        written += result.save(os.path.join(job.output_dir, f'{stem}_analysis'),
                               parquet=job.parquet, plot=job.plot,
                               title=os.path.basename(path))
    except OSError as exc:
        raise AnalyzeError(f'{job.output_dir}: {exc.strerror or exc}') from None
    durability = None
    if job.durability is not None:
        from hypoid_ros.analysis.durability_run import file_durability
        durability = file_durability(job.output_dir, stem, result, surface,
                                     job.durability.damage_model(), job.durability.config,
                                     plots=job.plot)
        written.extend(durability['files'])
    vibration = file_vibration(path, job, mcap_summary, stem, written)
    return FileReport(path, result, summary, read_s, core_s, written, durability,
                      mcap_summary, vibration)


def file_vibration(path: str, job: FileJob, mcap_summary, stem: str, written: list):
    """
    Track and identify the bag's housing vibration and write its files (None: no topic).

    Run when the bag has the job's vibration topic (or the topic was asked for); the
    speed reference is the one the monitor read. The paths written are added to
    ``written``. A vibration that cannot be tracked is an AnalyzeError when the topic was
    asked for, else a warning on stderr.
    """
    from hypoid_ros.analysis.vibration_run import bag_vibration, has_topic, speed_source_of
    from hypoid_ros.analysis.vibration_writers import write_vibration
    from hypoid_ros.dynamics.analysis import GearPairAnalysis
    from hypoid_ros.dynamics.config import load_gear_pair
    wanted = job.vibration
    if wanted is None or not (wanted.required or has_topic(mcap_summary, wanted.topic)):
        return None
    analysis = GearPairAnalysis(load_gear_pair(job.node_config.gear_pair_path or None),
                                warn=False)
    try:
        result = bag_vibration(path, wanted, speed_source_of(job, job.node_config), analysis)
    except AnalyzeError as exc:
        if wanted.required:
            raise
        # Found by default, not asked for: the monitor's results stand without it.
        print(f'analyze: warning: {path}: housing vibration not tracked: {exc}',
              file=sys.stderr)
        return None
    try:
        written.extend(write_vibration(job.output_dir, stem, result,
                                       f'{os.path.basename(path)}: {result.topic}',
                                       plot=job.plot))
    except OSError as exc:
        raise AnalyzeError(f'{job.output_dir}: {exc.strerror or exc}') from None
    return result
