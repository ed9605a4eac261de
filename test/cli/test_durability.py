"""
The durability command: lives, JSON, the flag above the speed range, refusals.

The refusal and the JSON run are the executable's own, as child processes (exit code,
one line on stderr, stdout parsed as JSON); the other runs call its main() in-process,
which prints the same (a process start-up each cost 2-4 s and checked nothing more).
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
import pathlib
import subprocess
import sys

from hypoid_ros.cli import durability as durability_cli
from hypoid_ros.cli import make_sample_bags
from hypoid_ros.common.paths import share_path
from hypoid_ros.durability.damage import MODE_NAMES
from hypoid_ros.durability.duty_life import READINGS
from hypoid_testing import groups
import pytest

# The child processes are command-line tools without rclpy: spread over the workers.
pytestmark = groups.no_dds

REPO_ROOT = pathlib.Path(__file__).resolve().parents[2]
RUNUP = str(REPO_ROOT / 'bags' / 'runup.mcap')
# Keys the summary had before the lives (durability_report's result).
OLD_KEYS = ('damage', 'damage_kv1', 'damage_per_km', 'damage_kv1_per_km', 'distance_km',
            'files')


def _durability(*args, cwd):
    return subprocess.run([sys.executable, '-m', 'hypoid_ros.cli.durability', *args],
                          capture_output=True, text=True, timeout=300, cwd=cwd)


def _durability_in_process(*args, capsys):
    """Run durability's main() here; return (exit code, stdout)."""
    code = durability_cli.main(list(args))
    out, err = capsys.readouterr()
    assert 'Traceback' not in err, err
    return code, out


@pytest.mark.process
def test_another_pairs_rating_is_refused(tmp_path):
    other = share_path('config', 'rating', 'iso_tr_10300_30_sample1.yaml')
    run = _durability(RUNUP, '--output-dir', str(tmp_path), '--no-plot', '--rating', other,
                      cwd=tmp_path)
    assert run.returncode == 2, run.stderr
    lines = run.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith('durability: error: '), run.stderr
    assert 'another gear pair' in lines[0] and other in lines[0]
    assert run.stdout == '' and not list(tmp_path.glob('*.csv'))


@pytest.mark.process
def test_text_and_json_give_the_lives_of_the_three_readings(tmp_path, capsys):
    code, printed = _durability_in_process(RUNUP, '--output-dir', str(tmp_path / 't'),
                                           '--no-plot', capsys=capsys)
    assert code == 0
    run = _durability(RUNUP, '--output-dir', str(tmp_path / 'j'), '--no-plot', '--json',
                      cwd=tmp_path)
    assert run.returncode == 0, run.stderr
    doc = json.loads(run.stdout)
    assert all(key in doc for key in OLD_KEYS)
    assert set(doc['lives']) == {name for name, _ in READINGS}
    for mode in MODE_NAMES:
        # The default reading (Haibach) is the damage sums' own.
        haibach = doc['lives']['haibach'][mode]
        assert haibach['damage'] == pytest.approx(doc['damage'][mode], rel=1e-12)
        assert haibach['km'] == pytest.approx(doc['distance_km'] / doc['damage'][mode],
                                              rel=1e-12)
        # A larger stress, a shorter life; Haibach's tail between the two others.
        assert haibach['km_at']['1.05'] < haibach['km'] < haibach['km_at']['0.95']
        elementary = doc['lives']['miner_elementary'][mode]['km']
        iso = doc['lives']['iso_10300'][mode]['km']
        assert elementary <= haibach['km'] and (iso is None or haibach['km'] <= iso)
    assert doc['above_speed_range']['samples'] == 0
    for name, _ in READINGS:
        assert printed.count(f'  {name} ') == len(MODE_NAMES)
    assert 'x1.05' in printed and 'T_eq' in printed
    assert 'above the surface speed range' not in printed


@pytest.mark.unit
def test_a_bag_above_the_speed_range_is_flagged(tmp_path, capsys):
    # A drive cycle past the pinion's 10,000 rpm (about 294 km/h with the bundled vehicle).
    cycle = tmp_path / 'fast.csv'
    speeds = [min(8.0 * t, 320.0) for t in range(61)]
    cycle.write_text('time_s,speed_kmh\n' + ''.join(f'{t},{v}\n' for t, v in enumerate(speeds)))
    assert make_sample_bags.main(['--output-dir', str(tmp_path), '--drive-cycle', str(cycle),
                                  '--only', 'drive_cycle']) == 0
    capsys.readouterr()
    bag = str(tmp_path / 'fast.mcap')
    code, out = _durability_in_process(bag, '--output-dir', str(tmp_path / 'j'), '--no-plot',
                                       '--json', capsys=capsys)
    assert code == 0
    doc = json.loads(out)
    above = doc['above_speed_range']
    assert above['samples'] > 100 and above['time_s'] > 2.0
    assert doc['totals']['uncovered_s'] == 0.0
    assert all(0.0 < above['damage'][m] <= doc['damage'][m] for m in MODE_NAMES)
    code, printed = _durability_in_process(bag, '--output-dir', str(tmp_path / 't'),
                                           '--no-plot', capsys=capsys)
    assert code == 0
    assert f'above the surface speed range: {above["samples"]} samples' in printed
