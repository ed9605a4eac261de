"""The node, build_surface and analyze find a gear pair's surface file in one place."""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import os
from pathlib import Path
import shutil
import subprocess
import sys

from hypoid_ros.cli import build_surface as build_cli
from hypoid_ros.common.paths import share_path
from hypoid_ros.surface.location import (
    load_configured_surface, surface_files, SurfaceLoadError)
from hypoid_testing import groups
from hypoid_testing.real_surface import COARSE_OPTIONS
import pytest

# The child processes are command-line tools without rclpy: spread over the workers.
pytestmark = groups.no_dds

ROOT = Path(__file__).resolve().parents[2]


@pytest.mark.unit
def test_bundled_files():
    files = surface_files()
    assert files.gear_pair_path == share_path('config', 'gear_pair.yaml')
    assert files.options_path == share_path('config', 'surface.yaml')
    assert os.path.basename(files.surface_path) == 'gear_pair_surface.npz'


@pytest.mark.unit
def test_build_surface_writes_where_the_node_looks(tmp_path, capsys):
    gear_pair = tmp_path / 'axle.yaml'
    shutil.copy(ROOT / 'config' / 'gear_pair.yaml', gear_pair)
    assert surface_files(str(gear_pair)).surface_path == str(tmp_path / 'axle_surface.npz')
    # A coarse surface: where it goes is the point here, not its resolution.
    options = tmp_path / 'coarse.yaml'
    lines = ''.join(f'  {k}: {v}\n' for k, v in COARSE_OPTIONS.items())
    options.write_text('surface:\n' + lines)
    files = surface_files(str(gear_pair), options_path=str(options))
    assert build_cli.main([str(gear_pair), '--options', str(options)]) == 0
    assert os.path.isfile(files.surface_path)
    messages = []
    surface = load_configured_surface(files, allow_build=False, log=messages.append)
    assert surface.metadata['origin'] == 'loaded' and 'loaded' in messages[0]


@pytest.mark.unit
def test_errors_name_the_file(tmp_path):
    missing = str(tmp_path / 'none.npz')
    with pytest.raises(SurfaceLoadError, match='surface_path=.*none.npz'):
        load_configured_surface(surface_files(surface_path=missing), allow_build=False)
    with pytest.raises(SurfaceLoadError, match='surface_options_path'):
        load_configured_surface(surface_files(options_path=str(tmp_path / 'no.yaml')), False)


@pytest.mark.process
def test_analyze_reads_params_and_surface_without_rclpy(tmp_path):
    params = tmp_path / 'p.yaml'
    params.write_text('/**:\n  ros__parameters:\n    kv_warn: 1.6\n')
    code = (
        'import sys\n'
        'from hypoid_ros.cli import analyze as a\n'
        f'monitor, node = a.load_params({str(params)!r})\n'
        f'node = node.with_values(surface_path={str(tmp_path / "none.npz")!r}, '
        'allow_build=False)\n'
        'try:\n'
        '    a.load_surface_for(node)\n'
        'except a.AnalyzeError:\n'
        '    pass\n'
        'assert monitor.kv_warn == 1.6\n'
        "assert 'rclpy' not in sys.modules, 'rclpy imported'\n")
    proc = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True,
                          timeout=120)
    assert proc.returncode == 0, proc.stderr
