"""docs/rating.md's K_v table of the bundled pair is what the code gives now."""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

from pathlib import Path
import re

from hypoid_ros.common.paths import share_path
from hypoid_ros.dynamics.analysis import GearPairAnalysis
from hypoid_ros.rating import load_rating_data
from hypoid_ros.rating.speed_curves import AGMA, ISO_B_INERTIA, ISO_B_SOLID, ISO_C, \
    kv_over_speed
import numpy as np
import pytest

pytestmark = pytest.mark.golden

DOC = Path(__file__).resolve().parents[2] / 'docs' / 'rating.md'
# Columns of the table after rpm and the article's value.
COLUMNS = ('14dof', '2dof', ISO_B_SOLID, ISO_B_INERTIA, ISO_C, AGMA)


def _table():
    section = DOC.read_text(encoding='utf-8').split('## 11.')[1]
    rows = re.findall(r'^\| (\d+) \| (\d\.\d+) \|((?: \d\.\d{3} \|){6})\s*$', section, re.M)
    assert len(rows) == 5, 'docs/rating.md section 11: K_v table not found'
    speeds = np.array([float(r[0]) for r in rows])
    cells = np.array([[float(c) for c in r[2].strip(' |').split(' | ')] for r in rows])
    return speeds, cells


def test_kv_table_is_current():
    speeds, cells = _table()
    rating = load_rating_data(share_path('config', 'rating', 'gear_pair_rating.yaml'))
    standards = kv_over_speed(rating, speeds)
    computed = {name: standards[name] for name in COLUMNS[2:]}
    for dof in ('14dof', '2dof'):
        computed[dof] = GearPairAnalysis(dof_model=dof, warn=False).kv(speeds)
    for j, name in enumerate(COLUMNS):
        np.testing.assert_allclose(
            cells[:, j], computed[name], atol=6e-4,
            err_msg='docs/rating.md section 11, column {}: stale'.format(name))
