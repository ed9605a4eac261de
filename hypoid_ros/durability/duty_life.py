"""
Life at the observed duty by three readings of the S-N curve, docs/durability.md section 3.1.

The duty (the load cycles and forces of the intervals of an accumulation) is repeated until
the Miner sum reaches 1: life = duty / D, in km of the vehicle and in running hours. The
readings differ only below the curve's lowest life factor (SNCurve.below_endurance):

- ``iso_10300``: the life factors Z_NT / Y_NT of ISO 10300-2/-3 alone, no damage below
  the lowest factor (``none``; Miner's original rule with an endurance limit);
- ``miner_elementary``: the last sloped segment continued with its exponent k
  (``elementary``);
- ``haibach``: exponent 2k - 1 below it (``haibach``, Haibach's modified rule).

Each life is also given at every stress times 1.05 and 0.95 (a 5 % stress error), and the
duty's severity as an equivalent constant torque per mode: the constant pinion torque whose
stress (K_v = 1) does the duty's damage D in the duty's cycles N, N / N_f(sigma(T_eq)) = D.
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import math

from hypoid_ros.durability.damage import DamageModel, MODE_COLUMN, MODE_NAMES
import numpy as np

# (output name, SNCurve.below_endurance) of the three readings.
READINGS = (('iso_10300', 'none'), ('miner_elementary', 'elementary'),
            ('haibach', 'haibach'))
STRESS_FACTORS = (0.95, 1.0, 1.05)
# Search range of the equivalent torque (N*m), in log10.
_LOG_TORQUE_RANGE = (-6.0, 7.0)
# log10 of the damage taken for zero damage in the search (far below any double's range).
_LOG_ZERO = -1000.0
# Largest |log10| mismatch of the damage at the equivalent torque (the search's accuracy
# is far finer; a larger one is the jump of a curve without a tail).
_MATCH_LOG = 1e-6


def reading_models(data):
    """Return {reading name: DamageModel} of the rating data (one stress table shared)."""
    return {name: DamageModel(data, below) for name, below in READINGS}


def _life(damage, duty):
    return duty / damage if damage > 0.0 else math.inf


def equivalent_torque(model, mode, cycles, damage):
    """
    Return the constant pinion torque (N*m) doing ``damage`` in ``cycles`` of ``mode``.

    ``model``: the reading's DamageModel; the stress of the torque is K_v = 1 (F_mt1 =
    2000 T / d_m1). None when there is no damage (or no cycles) to match, or when no
    constant torque does it (the ISO reading below 1 / N_end per cycle).
    """
    if not (damage > 0.0 and cycles > 0.0):
        return None
    j = MODE_NAMES.index(mode)
    target = math.log10(damage / cycles)

    def excess(log_torque):
        force = 10.0 ** log_torque * model.tangential_per_torque
        per_cycle = float(model.damage_per_cycle(force)[0, j])
        return (math.log10(per_cycle) if per_cycle > 0.0 else _LOG_ZERO) - target
    from scipy.optimize import brentq    # here: its import costs start-ups that need none
    root = brentq(excess, *_LOG_TORQUE_RANGE, xtol=1e-12, rtol=1e-13)
    # A curve without damage below its endurance stress (the ISO reading) has no torque
    # of a mean damage per cycle below 1 / N_end: the search ends at that jump.
    return 10.0 ** root if abs(excess(root)) < _MATCH_LOG else None


def duty_lives(models, iv, distance_km, running_h):
    """
    Return the lives at the duty of Intervals ``iv`` by each reading of ``models``.

    :param models: {reading name: DamageModel} (:func:`reading_models`).
    :param iv: the accumulation's :class:`~hypoid_ros.durability.accumulator.Intervals`.
    :param distance_km: the duty's distance (None: not a vehicle); running_h its hours.
    :returns: {reading: {mode: dict}}; each mode's dict holds, for the dynamic force,
        ``damage`` and ``km``, ``hours`` (life to D = 1; None where the reading gives no
        damage: an infinite life) at stress factor 1, ``km_at``/``hours_at`` and
        ``damage_at`` per factor of STRESS_FACTORS (keys '0.95', '1', '1.05'),
        ``damage_kv1`` and ``hours_kv1`` with K_v = 1, ``cycles``,
        ``equivalent_torque_n_m`` and ``highest_stress_ratio``: the duty's largest stress
        over the curve's lowest permissible stress (sigma_end f_end; above 1 the ISO reading
        has damage).
    """
    table = next(iter(models.values())).table
    # Only the intervals that add damage; their cycles per mode as contiguous rows.
    loaded = iv.cycles.max(axis=1, initial=0.0) > 0.0
    cycles_of = np.ascontiguousarray(iv.cycles[loaded].T)
    cycles = cycles_of.sum(axis=1)
    log_dyn = table.log_stress(iv.force_dynamic_n[loaded]).T
    log_static = table.log_stress(iv.force_static_n[loaded]).T
    highest = log_dyn.max(axis=1, initial=-np.inf)
    out = {}
    for name, model in models.items():
        per_factor = {factor: _sums(model, cycles_of, log_dyn + math.log10(factor))
                      for factor in STRESS_FACTORS}
        static = _sums(model, cycles_of, log_static)
        modes = {}
        for j, mode in enumerate(MODE_NAMES):
            damage = {f'{f:g}': float(d[j]) for f, d in per_factor.items()}
            km = {k: _finite(_life(d, distance_km)) if distance_km else None
                  for k, d in damage.items()}
            hours = {k: _finite(_life(d, running_h)) for k, d in damage.items()}
            modes[mode] = dict(
                damage=damage['1'], km=km['1'], hours=hours['1'], damage_at=damage,
                km_at=km, hours_at=hours, damage_kv1=float(static[j]),
                hours_kv1=_finite(_life(float(static[j]), running_h)),
                cycles=float(cycles[j]),
                equivalent_torque_n_m=equivalent_torque(model, mode, float(cycles[j]),
                                                        damage['1']),
                highest_stress_ratio=_stress_ratio(model.curves[j], highest[MODE_COLUMN[j]]))
        out[name] = modes
    return out


def _sums(model, cycles_of, log_sigma):
    """Return the Miner sum per mode: cycles [mode, k] and log10 sigma [stress, k]."""
    sums = np.empty(len(MODE_NAMES))
    for j, curve in enumerate(model.curves):
        # A product and a sum: a BLAS dot product waits for its threads on a busy machine.
        sums[j] = (cycles_of[j] * curve.damage_at_log_stress(log_sigma[MODE_COLUMN[j]])).sum()
    return sums


def _stress_ratio(curve, log_sigma):
    """Return sigma / (sigma_end f_end), f_end the lowest life factor of the curve."""
    return float(10.0 ** log_sigma / (curve.sigma_end_mpa * curve.lowest_factor))


def _finite(value):
    """None for an infinite life (JSON has no infinity)."""
    return value if math.isfinite(value) else None
