"""
The offline analysis's results object: its table, its plot and its files, as analyze writes.

``AnalysisResult.to_frame()`` is the per-sample table of the columns README lists,
``.plot()`` and ``.save()`` write what ``analyze`` writes for the same result (the
same CSV, byte for byte).
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import csv

from hypoid_ros.analysis.offline import analyze_samples
from hypoid_ros.analysis.writers import COLUMNS, sample_table, write_csv
from hypoid_ros.common.conventions import RPM_TO_RAD_S
from hypoid_ros.monitor.config import MonitorConfig
from hypoid_ros.monitor.tooth_safety import load_tooth_safety
import numpy as np
import pytest

pytestmark = pytest.mark.unit


@pytest.fixture(scope='module')
def result(example_surface):
    t = np.arange(0.0, 30.0, 0.02)
    speed = (7500.0 + 20.0 * t) * RPM_TO_RAD_S
    return analyze_samples(example_surface, MonitorConfig(), t, speed, t - 1e-3,
                           np.full(t.size, 510.0),
                           safety=load_tooth_safety('', example_surface))


def test_to_frame_is_the_table_of_the_readme_columns(result):
    table = result.to_frame()
    assert table.column_names == [name for name, _, _ in COLUMNS]
    assert table.num_rows == len(result)
    np.testing.assert_array_equal(table.column('kv').to_numpy(), result.kv)
    np.testing.assert_array_equal(table.column('s_h').to_numpy(), result.safety[:, 0])


def test_save_writes_what_analyze_writes(result, example_surface, tmp_path):
    written = result.save(str(tmp_path / 'pass_analysis'), title='pass')
    assert [p.rsplit('/', 1)[1] for p in written] == [
        'pass_analysis.csv', 'pass_analysis.parquet', 'pass_analysis.png',
        'pass_analysis_risk_map.png']
    # analyze's CSV of the same result, written by the writer directly.
    write_csv(str(tmp_path / 'direct.csv'), sample_table(result, example_surface))
    assert (tmp_path / 'pass_analysis.csv').read_bytes() == (
        tmp_path / 'direct.csv').read_bytes()
    with open(tmp_path / 'pass_analysis.csv', newline='') as stream:
        header = next(csv.reader(stream))
    assert header == [name for name, _, _ in COLUMNS]
    assert (tmp_path / 'pass_analysis.png').read_bytes()[:8] == b'\x89PNG\r\n\x1a\n'
    assert result.save(str(tmp_path / 'bare'), parquet=False, plot=False) == [
        str(tmp_path / 'bare.csv')]
