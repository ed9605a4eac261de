"""The analyze command on the WLTC and US06 bags: no sample where the teeth separate undefined."""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import collections
import csv

from hypoid_ros.cli import analyze as analyze_cli
from hypoid_ros.cli import make_sample_bags as msb
from hypoid_ros.common.paths import share_path
from hypoid_testing import groups
import pytest

# Command-line tools without rclpy: spread over the workers.
pytestmark = groups.no_dds


def _bag(name, tmp_path):
    """Return the drive cycle's bag: WLTC as bundled, US06 made from EPA's schedule."""
    if name == 'wltc_class3b':
        return share_path('bags', 'wltc_class3b.mcap')
    schedule = share_path('bags', 'drive_cycles', name + '.csv')
    assert msb.main(['--output-dir', str(tmp_path), '--drive-cycle', schedule,
                     '--only', 'drive_cycle']) == 0
    return str(tmp_path / (name + '.mcap'))


@pytest.mark.unit
@pytest.mark.parametrize('name,separating', [('wltc_class3b', 1500), ('us06', 600)])
def test_no_sample_is_undefined_where_the_teeth_separate(real_surface, tmp_path, capsys,
                                                         name, separating):
    """
    The analysis of a drive cycle: its samples below their separation torque are all defined.

    Light-load cruise, coast and the torque's sign changes put the moving, loaded samples
    of both cycles below T_sep (measured: WLTC class 3b at 50 Hz 1,628 of 90,001, up to
    456 rad/s; US06 at 50 Hz 707 of 30,001, up to 459 rad/s); the bundled surface holds
    a defined motion there (docs/theory.md 12.4), so analyze reports none of them, nor
    any other sample, as undefined, and each has a finite peak force.
    """
    bag = _bag(name, tmp_path)
    assert analyze_cli.main([bag, '--output-dir', str(tmp_path), '--surface', real_surface[0],
                             '--no-plot']) == 0
    capsys.readouterr()
    with open(tmp_path / (name + '_analysis.csv'), newline='') as stream:
        rows = list(csv.DictReader(stream))
    validity = collections.Counter(row['validity'] for row in rows)
    assert validity['undefined'] == 0
    below = [row for row in rows if row['validity'] == 'nonlinear' and
             float(row['speed_rad_s']) > 0.0 and float(row['torque_n_m']) != 0.0]
    assert len(below) > separating
    assert max(float(row['speed_rad_s']) for row in below) > 400.0
    assert all(float(row['peak_force_n']) > 0.0 for row in below)
