"""
Gear resonances identified with the housing transfer path taken out of the order cuts.

The housing acceleration is the path's accelerance times the gear pair's bearing force,
so a gear-pair peak read from the raw cut is tilted by the path's slope: on the virtual
rig the mesh mode at order 20 (2747 Hz) sits on the falling side of the 2000 Hz housing
mode, whose |H| falls as f^-4 there, and its raw peak reads 0.1-0.2 % low with intervals
that miss the truth. The path's mode and damping are identified from its own peaks (a
resonance no gear-pair mode explains); dividing every cut by the shape of that path
(|H| / gain) leaves the gear pair's own response, whose peaks are then identified again.
docs/vibration.md, "Identification".
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

from dataclasses import replace
import math

from hypoid_ros.vibration.records import HousingPath, order_frequency_hz, SOURCE_GEAR
from hypoid_ros.vibration.records import SOURCE_PATH
from hypoid_ros.vibration.resonance import flag_shared_frequencies, identify_in_cuts
from hypoid_ros.vibration.transfer_path import estimate_path
import numpy as np


def _without_path(amplitudes, shape):
    """Return the OrderAmplitudes divided by the path's |H(f)| / gain at each order."""
    out = []
    for item in amplitudes:
        frequency = order_frequency_hz(item.orders, abs(item.speed_rpm))
        out.append(replace(item, amplitude=item.amplitude / np.abs(shape.response(frequency))))
    return out


def identify_gear_and_path(amplitudes, orders, flank, critical_speeds, *,
                           frequency_tolerance=0.02, **options):
    """
    Identify the resonances of a run's order cuts, the gear pair's with the path taken out.

    The path resonances (SOURCE_PATH) come from the raw cuts; the gear-pair resonances
    (SOURCE_GEAR) from the cuts divided by the shape of the path they give, each with its
    peak amplitude as measured (the path's |H| / gain multiplied back). Without a path
    resonance the raw cuts' results stand. ``options`` go to identify_resonances.
    """
    raw = identify_in_cuts(amplitudes, orders, flank, critical_speeds,
                           frequency_tolerance=frequency_tolerance, **options)
    path = [item for item in raw if item.source == SOURCE_PATH]
    if not path:
        return raw
    estimate = estimate_path(path)
    shape = HousingPath(gain=1.0, mode_hz=estimate.mode_hz,
                        damping_ratio=estimate.damping_ratio)
    corrected = identify_in_cuts(_without_path(amplitudes, shape), orders, flank,
                                 critical_speeds, frequency_tolerance=frequency_tolerance,
                                 **options)
    gear = []
    for item in corrected:
        if item.source != SOURCE_GEAR:
            continue
        gain = abs(shape.response(item.frequency_hz))
        gear.append(replace(item, peak_amplitude=item.peak_amplitude * gain))
    # A gear resonance the correction lost (its peak flattened into the background) keeps
    # its raw identification rather than disappearing.
    for item in raw:
        if item.source == SOURCE_GEAR and not any(
                other.order == item.order and math.isclose(
                    other.speed_rpm, item.speed_rpm, rel_tol=frequency_tolerance)
                for other in gear):
            gear.append(item)
    found = sorted(path + gear, key=lambda item: (item.order, item.speed_rpm))
    return flag_shared_frequencies(found, frequency_tolerance)
