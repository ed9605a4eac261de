"""
A rosbag2 bag folder is one run: the files of a split recording analysed as the whole.

The bundled run-up bag, split by log time into three files of one folder (named so that
their sorted order is not the recording order: only metadata.yaml gives it), must give
``analyze`` the per-sample table of the unsplit bag byte for byte and ``durability`` its
damage sums; a directory holding the folder and another bag is a fleet of two.
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import json
from pathlib import Path

from hypoid_ros.bagio.bag_folder import bag_folder_files
from hypoid_ros.bagio.mcap_reading import BagError
from hypoid_ros.cli import analyze as analyze_cli
from hypoid_ros.cli import durability as durability_cli
from hypoid_ros.fleet.inputs import expand_inputs
from hypoid_testing.bag_split import split_bag
from hypoid_testing.real_surface import bundled_copy
import pytest

pytestmark = pytest.mark.unit

ROOT = Path(__file__).resolve().parents[2]
RUNUP = ROOT / 'bags' / 'runup.mcap'
# The split files in recording order.
NAMES = ('c_0.mcap', 'a_1.mcap', 'b_2.mcap')


@pytest.fixture(scope='module')
def surface_path(tmp_path_factory):
    return bundled_copy(tmp_path_factory.mktemp('surface'))


@pytest.fixture(scope='module')
def split_runup(tmp_path_factory):
    return split_bag(RUNUP, tmp_path_factory.mktemp('recording') / 'runup', NAMES)


def test_folder_files_in_recording_order(split_runup):
    assert [Path(f).name for f in bag_folder_files(str(split_runup))] == list(NAMES)
    assert bag_folder_files(str(RUNUP.parent)) is None      # bags/: no metadata.yaml


def test_analyze_of_the_folder_is_the_analysis_of_the_whole(split_runup, surface_path,
                                                            tmp_path, capsys):
    for bag, out in ((RUNUP, 'whole'), (split_runup, 'split')):
        assert analyze_cli.main([str(bag), '--output-dir', str(tmp_path / out),
                                 '--surface', surface_path, '--no-plot']) == 0
    printed = capsys.readouterr().out
    assert f'analysis of {split_runup}' in printed
    whole = (tmp_path / 'whole' / 'runup_analysis.csv').read_bytes()
    assert whole.count(b'\n') == 10002
    assert (tmp_path / 'split' / 'runup_analysis.csv').read_bytes() == whole


def test_durability_of_the_folder_is_that_of_the_whole(split_runup, tmp_path, capsys):
    sums = []
    for bag, out in ((RUNUP, 'whole'), (str(split_runup) + '/', 'split')):
        assert durability_cli.main([str(bag), '--output-dir', str(tmp_path / out), '--json',
                                    '--no-plot']) == 0
        sums.append(json.loads(capsys.readouterr().out))
    assert sums[1]['damage'] == sums[0]['damage'] and sums[1]['totals'] == sums[0]['totals']
    assert sums[0]['totals']['revolutions'] > 1e4
    # The same files, named after the run (the folder's name, its trailing '/' ignored).
    assert sorted(Path(f).name for f in sums[1]['files']) == sorted(
        Path(f).name for f in sums[0]['files'])


def test_a_directory_with_a_folder_is_a_fleet_of_runs(split_runup, tmp_path):
    fleet = tmp_path / 'fleet'
    split_bag(RUNUP, fleet / 'vehicle_a' / 'run_1', names=('x_0.mcap', 'x_1.mcap'))
    (fleet / 'vehicle_b').mkdir()
    (fleet / 'vehicle_b' / 'runup.mcap').write_bytes(RUNUP.read_bytes())
    assert expand_inputs([str(fleet)]) == [str(fleet / 'vehicle_a' / 'run_1'),
                                           str(fleet / 'vehicle_b' / 'runup.mcap')]
    assert expand_inputs([str(split_runup)]) == [str(split_runup)]


def test_a_folder_listing_a_missing_file_is_refused(split_runup, tmp_path, capsys):
    broken = split_bag(RUNUP, tmp_path / 'broken', names=('p.mcap', 'q.mcap'))
    (broken / 'q.mcap').unlink()
    with pytest.raises(BagError, match='metadata.yaml: lists q.mcap'):
        bag_folder_files(str(broken))
    assert analyze_cli.main([str(broken), '--output-dir', str(tmp_path / 'out')]) == 1
    err = capsys.readouterr().err
    assert err.startswith('analyze: error:') and 'q.mcap' in err and err.count('\n') == 1
