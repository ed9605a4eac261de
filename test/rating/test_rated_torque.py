"""Rated torque per flank: S = S_min at T_R, and the stresses scale as ISO 10300-2 says."""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import math

from hypoid_ros.common import safe_yaml
from hypoid_ros.common.paths import share_path
from hypoid_ros.rating.data import load_rating_data, rating_data_from_dict
from hypoid_ros.rating.rated_torque import rated_torque, safety_ratios
import pytest

pytestmark = pytest.mark.unit


def _bundled():
    return load_rating_data(share_path('config', 'rating', 'gear_pair_rating.yaml'))


@pytest.mark.parametrize('flank', ['drive', 'coast'])
def test_safety_factor_meets_its_minimum_at_the_rated_torque(flank):
    data = _bundled()
    rated = rated_torque(data, flank)
    ratios, out = safety_ratios(data, rated.torque_n_m)
    assert ratios[rated.governing] == pytest.approx(1.0, abs=1e-6)
    assert min(ratios.values()) == pytest.approx(1.0, abs=1e-6)
    # The bundled pair: pitting governs (S_H = 2.42 at 100 N*m, S_F1 / S_Fmin = 7.0).
    assert rated.governing == 'S_H'
    assert out['S_H'] == pytest.approx(data.S_Hmin, rel=1e-6)
    assert out['S_F1'] > data.S_Fmin and out['S_F2'] > data.S_Fmin


def test_rated_torque_by_hand_from_the_contact_stress_law():
    """
    sigma_H = sigma_H0 sqrt(K_A K_v K_H-beta K_H-alpha) with sigma_H0 ~ sqrt(F_n) (2:1, 2:2).

    Between the data's T_1 and T_R only F, K_v and K_H-alpha change, so
    S_H(T_1) / S_H(T_R) = sqrt(T_R K_v(T_R) K_H-alpha(T_R) / (T_1 K_v(T_1) K_H-alpha(T_1))),
    and with S_H(T_R) = S_Hmin that fixes T_R from the T_1 rating alone.
    """
    data = _bundled()
    rated = rated_torque(data)
    _, at_t1 = safety_ratios(data, data.T_1_N_m)
    at_tr = rated.stresses
    by_hand = data.T_1_N_m * (at_t1['S_H'] / data.S_Hmin) ** 2 * (
        at_t1['K_v'] * at_t1['K_H_alpha'] / (at_tr['K_v'] * at_tr['K_H_alpha']))
    assert rated.torque_n_m == pytest.approx(by_hand, rel=1e-9)
    # 100 x 2.424873^2 x 1.122585 / 1.038707 = 635.48 N*m: S_H = 2.42 at 100 N*m, K_v falls
    # from 1.123 to 1.039 with the load; the 45 mm offset holds K_H-alpha at 1.
    assert rated.torque_n_m == pytest.approx(635.48, abs=0.01)


def test_coast_flank_is_the_drive_flank_of_the_mirrored_data():
    path = share_path('config', 'rating', 'iso_tr_10300_30_sample1.yaml')
    raw = safe_yaml.load_file(path)
    raw['pair'].update(alpha_nD_deg=20.0, alpha_nC_deg=22.0, alpha_lim_deg=1.0)
    mirrored = safe_yaml.load_file(path)
    mirrored['pair'].update(alpha_nD_deg=22.0, alpha_nC_deg=20.0, alpha_lim_deg=-1.0)
    data = rating_data_from_dict(raw, 'asymmetric')
    coast = rated_torque(data, 'coast')
    drive = rated_torque(data, 'drive')
    reference = rated_torque(rating_data_from_dict(mirrored, 'mirrored'), 'drive')
    assert coast.torque_n_m == pytest.approx(reference.torque_n_m, rel=1e-9)
    assert not math.isclose(coast.torque_n_m, drive.torque_n_m, rel_tol=1e-3)


def test_unknown_flank_is_refused():
    with pytest.raises(ValueError, match='flank'):
        rated_torque(_bundled(), 'none')
