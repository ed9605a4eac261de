"""
The durability outputs of an analysed bag, shared by ``durability`` and ``analyze --durability``.

The damage model of a rating file (built once per process: its stress table is the costly
part), the check that the rating data are the surface's gear pair, and the load spectrum,
rainflow matrix and damage files of one bag
(:func:`hypoid_ros.durability.report.durability_report`).
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import functools
import math

from hypoid_ros.analysis.drive_cycle import VehicleModel
from hypoid_ros.analysis.errors import AnalyzeError, ParamsError
from hypoid_ros.durability.bands import band_per_sample
from hypoid_ros.durability.config import DurabilityConfigError, load_durability_config


def durability_config(path):
    """Return the DurabilityConfig of an options YAML file (None: the defaults)."""
    try:
        return load_durability_config(path)
    except DurabilityConfigError as exc:
        raise ParamsError(str(exc)) from None


@functools.lru_cache(maxsize=8)
def damage_model_for(rating_path: str, below_endurance: str):
    """
    Return the DamageModel of a rating data file, built once per process.

    The stress table behind it is the costly part: a fleet worker builds it for its first
    bag and reuses it. ParamsError names the file for an unreadable or invalid one.
    """
    from hypoid_ros.durability.damage import DamageModel
    from hypoid_ros.rating.data import load_rating_data, RatingDataError
    try:
        data = load_rating_data(rating_path)
    except OSError as exc:
        raise ParamsError(f'{rating_path}: {exc.strerror or exc}') from None
    except RatingDataError as exc:
        raise ParamsError(f'{rating_path}: {exc}') from None
    return DamageModel(data, below_endurance)


def file_durability(output_dir: str, stem: str, result, surface, model, config,
                    vehicle: VehicleModel = VehicleModel(), plots: bool = True) -> dict:
    """
    Write the durability outputs of one analysed bag; return durability_report's result.

    The one path of ``durability`` and ``analyze --durability``: ``result`` is the
    monitor's offline analysis (hypoid_ros.analysis.offline.AnalysisResult) of the bag, the
    critical bands are those of ``surface``, the distance per pinion revolution that of
    ``vehicle`` (2 pi r / i). AnalyzeError names ``output_dir`` when it cannot be written.
    """
    from hypoid_ros.durability.report import durability_report
    from hypoid_ros.durability.speed_bound import with_speed_bound
    band, names = band_per_sample(surface, result.speed_rad_s)
    km_per_rev = 2.0 * math.pi * vehicle.rolling_radius_m / vehicle.axle_ratio / 1000.0
    peak_force, above = with_speed_bound(surface, result.speed_rad_s, result.torque_n_m,
                                         result.peak_force_n)
    try:
        return durability_report(
            output_dir, stem, model, config, result.t_s, result.speed_rad_s,
            result.torque_n_m, peak_force, band, names,
            km_per_revolution=km_per_rev, plots=plots, above_speed_range=above)
    except OSError as exc:
        raise AnalyzeError(f'{output_dir}: {exc.strerror or exc}') from None


def check_same_pair(rating_path, surface):
    """
    Refuse rating data of another gear pair than the surface's: ParamsError, one line.

    The node's and ``analyze``'s rule (hypoid_ros.monitor.tooth_safety.load_tooth_safety:
    the static mesh force per torque of the rating against the surface's).
    """
    from hypoid_ros.monitor.tooth_safety import load_tooth_safety, RatingLoadError
    try:
        load_tooth_safety(rating_path, surface)
    except RatingLoadError as exc:
        raise ParamsError(str(exc)) from None
