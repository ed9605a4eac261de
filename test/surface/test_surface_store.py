"""Surface files: round trip, integrity, input hash, load-or-build, bad files."""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import dataclasses
import json
import os
from pathlib import Path
import subprocess
import sys

from hypoid_ros.dynamics import config as dyn_config
from hypoid_ros.surface import nonlinear_nodes as nln, store
from hypoid_ros.surface.levels import tolerance_n
from hypoid_ros.surface.options import (
    load_surface_options, surface_options_from_dict, SurfaceOptions, SurfaceOptionsError)
from hypoid_testing import groups
from hypoid_testing.real_surface import COARSE_OPTIONS, coarse_options
import numpy as np
import pytest

# The child processes are command-line tools without rclpy: spread over the workers.
pytestmark = groups.no_dds

ROOT = Path(__file__).resolve().parents[2]
GEAR_PAIR = ROOT / 'config' / 'gear_pair.yaml'
PAIR = dyn_config.load_gear_pair(GEAR_PAIR)


@pytest.fixture(scope='module')
def saved(example_surface, tmp_path_factory):
    path = tmp_path_factory.mktemp('surface') / 'surface.npz'
    store.save_surface(example_surface, path)
    return path


@pytest.mark.unit
def test_round_trip_is_exact(example_surface, saved):
    loaded = store.load_surface(saved, expected_hash=example_surface.metadata['input_hash'])
    assert np.array_equal(loaded.speeds_rad_s, example_surface.speeds_rad_s)
    for flank, table in example_surface.tables.items():
        other = loaded.tables[flank]
        assert np.array_equal(other.force_max_n, table.force_max_n)
        assert np.array_equal(other.force_min_n, table.force_min_n)
        assert other.floor_force_n == table.floor_force_n
        for name in ('nonlinear_force_max_n', 'nonlinear_force_min_n', 'validity',
                     'separation_fraction', 'impact', 'separation_torque_n_m'):
            assert np.array_equal(getattr(other, name), getattr(table, name)), name
        assert other.validity.dtype == table.validity.dtype
    assert loaded.critical_speeds == example_surface.critical_speeds
    assert loaded.query(400.0, 120.0) == example_surface.query(400.0, 120.0)
    # The file carries the full model parameters it was built from.
    assert loaded.metadata['gear_pair']['mesh_stiffness_n_per_m'] == 5.0e8
    assert os.stat(saved).st_mode & 0o644 == 0o644


@pytest.mark.unit
def test_input_hash_tracks_configuration_and_options(tmp_path):
    config = dyn_config.load_gear_pair(GEAR_PAIR)
    base = store.input_hash(config, SurfaceOptions())
    assert base == store.input_hash(dyn_config.load_gear_pair(GEAR_PAIR), SurfaceOptions())
    moved = tmp_path / 'elsewhere.yaml'
    moved.write_bytes(GEAR_PAIR.read_bytes())
    assert store.input_hash(dyn_config.load_gear_pair(moved), SurfaceOptions()) == base
    stiffer = dataclasses.replace(config, mesh_stiffness_n_per_m=6.0e8)
    assert store.input_hash(stiffer, SurfaceOptions()) != base
    assert store.input_hash(config, SurfaceOptions(torque_nodes=17)) != base


@pytest.mark.unit
def test_stale_surface_is_never_used_silently(saved):
    with pytest.raises(store.SurfaceError, match='built from other inputs'):
        store.load_surface(saved, expected_hash='0' * 64)


@pytest.mark.unit
def test_truncated_corrupt_and_foreign_files(saved, tmp_path):
    data = saved.read_bytes()
    truncated = tmp_path / 'truncated.npz'
    truncated.write_bytes(data[:len(data) // 2])
    with pytest.raises(store.SurfaceError, match='truncated or corrupt'):
        store.load_surface(truncated)
    foreign = tmp_path / 'foreign.npz'
    foreign.write_bytes(b'not a surface at all\n' * 10)
    with pytest.raises(store.SurfaceError):
        store.load_surface(foreign)
    other_npz = tmp_path / 'other.npz'
    np.savez(other_npz, x=np.arange(3))
    with pytest.raises(store.SurfaceError, match='not a hypoid_ros surface'):
        store.load_surface(other_npz)
    with pytest.raises(store.SurfaceError, match='does not exist'):
        store.load_surface(tmp_path / 'missing.npz')


@pytest.mark.unit
def test_tampered_values_fail_the_checksum(coarse_surface, tmp_path):
    path = tmp_path / 'tampered.npz'
    store.save_surface(coarse_surface, path)
    with np.load(path, allow_pickle=False) as archive:
        arrays = {name: archive[name] for name in archive.files}
    arrays['drive_force_max_n'] = arrays['drive_force_max_n'].copy()
    arrays['drive_force_max_n'][10, 5] *= 1.01
    np.savez(path, **arrays)
    with pytest.raises(store.SurfaceError, match='checksum'):
        store.load_surface(path)


@pytest.mark.unit
def test_load_or_build(saved, tmp_path):
    options = coarse_options()
    target = tmp_path / 'built.npz'
    messages = []
    with pytest.raises(store.SurfaceError, match='does not exist'):
        store.load_or_build(PAIR, target, allow_build=False, options=options)
    built = store.load_or_build(PAIR, target, True, options, log=messages.append)
    assert built.metadata['origin'] == 'built' and target.is_file() and messages
    again = store.load_or_build(PAIR, target, False, options)
    assert again.metadata['origin'] == 'loaded'
    # Other options make the stored file stale: refused, or rebuilt when allowed.
    other = dataclasses.replace(options, torque_nodes=5)
    with pytest.raises(store.SurfaceError, match='other inputs'):
        store.load_or_build(PAIR, target, False, other)
    rebuilt = store.load_or_build(PAIR, target, True, other)
    assert rebuilt.metadata['origin'] == 'built'
    # Five uniform nodes, and those the separating regime adds below T_sep (theory 12.4).
    for flank, table in rebuilt.tables.items():
        base = np.linspace(0.0, other.torque_max_n_m(flank), 5)
        assert np.isin(base, table.torques_n_m).all()
        assert (np.setdiff1d(table.torques_n_m, base) < table.separation_torque_n_m.max()).all()


@pytest.mark.unit
def test_a_damaged_file_is_rebuilt_with_a_warning_a_stale_one_without(tmp_path):
    options = coarse_options()
    target = tmp_path / 'built.npz'
    logs, warns = [], []
    # Missing: the first build, nothing to warn about.
    built = store.load_or_build(PAIR, target, True, options, log=logs.append,
                                warn=warns.append)
    assert 'rebuilt_damaged' not in built.metadata and not warns and logs
    # Damaged (a truncated write): rebuilt, and said as a warning.
    target.write_bytes(target.read_bytes()[:1000])
    logs.clear()
    rebuilt = store.load_or_build(PAIR, target, True, options, log=logs.append,
                                  warn=warns.append)
    assert len(warns) == 1 and 'truncated or corrupt' in warns[0] and not logs
    assert 'truncated or corrupt' in rebuilt.metadata['rebuilt_damaged']
    assert store.load_surface(target).metadata.get('rebuilt_damaged') is None
    # Stale (other options): an expected rebuild, told at the ordinary level.
    warns.clear()
    other = dataclasses.replace(options, torque_nodes=5)
    again = store.load_or_build(PAIR, target, True, other, log=logs.append,
                                warn=warns.append)
    assert not warns and 'other inputs' in logs[0]
    assert 'rebuilt_damaged' not in again.metadata


@pytest.mark.golden
def test_bundled_surface_is_current():
    """The surface shipped in config/ was built from the shipped configuration and code."""
    options = load_surface_options(ROOT / 'config' / 'surface.yaml')
    expected = store.input_hash(dyn_config.load_gear_pair(GEAR_PAIR), options)
    surface = store.load_surface(ROOT / 'config' / 'gear_pair_surface.npz',
                                 expected_hash=expected)
    assert surface.critical_speeds


@pytest.mark.golden
@groups.validation
def test_bundled_surface_equals_a_fresh_build(fresh_surface):
    """
    The shipped numbers are what the code computes now, not only stamped as current.

    The tests start from the bundled file when its input hash matches, so this build is what
    keeps that shortcut honest. Tolerance: the build is deterministic; 1e-9 relative leaves
    room for another BLAS (or another CPU's kernels) summing in another order. An element
    near zero is a difference of terms of the array's size and carries their rounding, so
    the absolute part is 1e-9 of the array's largest magnitude (a minimum force of -0.19 N
    among forces up to 3e4 N differed by 2e-9 N between two machines). The statistics of a
    marched motion (theory 13.9) are another matter: another CPU's rounding moves the
    trajectory, and where the motion is not periodic the difference does not die out (an
    AMD EPYC against the Intel machine that built the file: 0.2 % of the marched nodes over
    1e-9, up to 1.7e-5 relative in force and 0.0027 of the cycle apart). There the values
    must agree within a hundredth of the separating regime's tolerance and 0.01 of the
    cycle, far below the window-to-window scatter of such a statistic (a few per cent).
    """
    # The session's build (store.build_for, shared with the validation report), made from
    # the installed copies of the configuration: the same inputs as the files here.
    options = load_surface_options(ROOT / 'config' / 'surface.yaml')
    fresh = fresh_surface
    assert fresh.metadata['input_hash'] == store.input_hash(PAIR, options)
    bundled = store.load_surface(ROOT / 'config' / 'gear_pair_surface.npz')
    expected, got = store._arrays_of(bundled), store._arrays_of(fresh)
    assert sorted(expected) == sorted(got)
    marched = _marched_tolerances(expected, options)
    for name in expected:
        finite = np.abs(np.asarray(expected[name], dtype=float))
        finite = finite[np.isfinite(finite)]
        scale = float(finite.max()) if finite.size else 0.0
        atol = np.maximum(1e-9 * max(scale, 1.0), marched.get(name, 0.0))
        difference = np.abs(np.asarray(got[name], dtype=float) -
                            np.asarray(expected[name], dtype=float))
        within = (difference <= atol + 1e-9 * np.abs(expected[name])) | (
            np.asarray(got[name]) == np.asarray(expected[name]))
        assert within.all(), (name, int((~within).sum()), np.argwhere(~within)[:5].tolist(),
                              float(np.nanmax(np.where(within, 0.0, difference))))
    assert len(fresh.critical_speeds) == len(bundled.critical_speeds)
    for new, old in zip(fresh.critical_speeds, bundled.critical_speeds):
        for f in dataclasses.fields(old):
            a, b = getattr(new, f.name), getattr(old, f.name)
            if isinstance(b, float):
                assert a == pytest.approx(b, rel=1e-9, abs=1e-12), f.name
            else:
                assert a == b, f.name


def _marched_tolerances(arrays, options):
    """
    Return {array name: absolute tolerance per element} at the marched (time-integration) nodes.

    Forces: a hundredth of the separating regime's tolerance of the node's F_max; the part
    of the cycle apart: 0.01. Zero elsewhere (the 1e-9 of the test applies).
    """
    tolerances = {}
    for flank in ('drive', 'coast'):
        for solver, f_max, names in (
                ('level_solver', 'level_force_max_n',
                 ('level_force_max_n', 'level_force_min_n', 'level_separation_fraction')),
                ('solver', 'nonlinear_force_max_n',
                 ('nonlinear_force_max_n', 'nonlinear_force_min_n', 'separation_fraction'))):
            at = arrays[f'{flank}_{solver}'] == nln.SOLVER_TIME_INTEGRATION
            force = 0.01 * tolerance_n(np.abs(arrays[f'{flank}_{f_max}']),
                                       options.separating_tolerance_fraction,
                                       options.separating_tolerance_n)
            for name in names:
                share = 0.01 if name.endswith('fraction') else force
                tolerances[f'{flank}_{name}'] = np.where(at, share, 0.0)
    return tolerances


@pytest.mark.parametrize('field,value,message', [
    ('speed_max_rpm', -5.0, 'surface.speed_max_rpm'),
    ('torque_nodes', 2.5, 'surface.torque_nodes'),
    ('coast_torque_nodes', 2, 'surface.coast_torque_nodes'),
    ('phase_samples', 4, 'surface.phase_samples'),
    ('points_per_damping_width', 'dense', 'surface.points_per_damping_width'),
    ('grid', 3, 'surface.grid'),
])
@pytest.mark.unit
def test_option_errors_name_the_field(field, value, message):
    with pytest.raises(SurfaceOptionsError, match=message):
        surface_options_from_dict({field: value})


def _cli(*args):
    return subprocess.run([sys.executable, '-m', 'hypoid_ros.cli.build_surface', *args],
                          capture_output=True, text=True, timeout=300)


@pytest.mark.process
def test_build_command_summary_and_plots(tmp_path):
    options = tmp_path / 'coarse.yaml'
    options.write_text('surface:\n' + ''.join(f'  {k}: {v}\n' for k, v in COARSE_OPTIONS.items()))
    result = _cli(str(GEAR_PAIR), '-o', str(tmp_path / 's.npz'), '--options', str(options),
                  '--plot', str(tmp_path))
    assert result.returncode == 0, result.stderr
    assert 'grid: drive' in result.stdout and 'max K_v' in result.stdout
    assert 'critical speeds' in result.stdout and 'build time' in result.stdout
    assert 'building surface: 100 %' in result.stderr
    for name in ('surface_kv_heatmap.png', 'surface_kv_curves.png'):
        assert (tmp_path / name).read_bytes()[:8] == b'\x89PNG\r\n\x1a\n'
    reuse = _cli(str(GEAR_PAIR), '-o', str(tmp_path / 's.npz'), '--options', str(options))
    assert reuse.returncode == 0 and '(loaded)' in reuse.stdout


@pytest.mark.process
def test_build_command_bad_input(tmp_path):
    bad = tmp_path / 'bad.yaml'
    bad.write_text('pinion: {teeth: 3}\n')
    for args in ([str(tmp_path / 'missing.yaml')], [str(bad)],
                 [str(GEAR_PAIR), '--options', str(bad)]):
        result = _cli(*args, '-o', str(tmp_path / 'x.npz'))
        assert result.returncode != 0
        assert 'error' in result.stderr and 'Traceback' not in result.stderr


@pytest.mark.unit
def test_input_hash_follows_build_code_and_model_version_not_prose(monkeypatch):
    build = Path(store.__file__).with_name('build.py').read_text(encoding='utf-8')
    base = store.code_digest(build)
    # Documentation and comments of the build code keep a surface current...
    prose = build.replace('"""\nBuild a response surface', '"""\nBuild the response surface')
    prose = prose.replace('# Speed nodes per dynamics call', '# Speed nodes in one call')
    assert prose != build and store.code_digest(prose) == base
    # ...what it computes does not.
    code = build.replace('_CHUNK = 256', '_CHUNK = 128')
    assert code != build and store.code_digest(code) != base
    config = dyn_config.load_gear_pair(GEAR_PAIR)
    current = store.input_hash(config, SurfaceOptions())
    monkeypatch.setattr(store, '_build_code_digest', lambda: store.code_digest(code))
    assert store.input_hash(config, SurfaceOptions()) != current
    monkeypatch.undo()
    monkeypatch.setattr(store, 'MODEL_VERSION', store.MODEL_VERSION + 1)
    assert store.input_hash(config, SurfaceOptions()) != current


@pytest.mark.unit
def test_a_file_of_the_former_format_is_refused_in_one_line_and_rebuilt(tmp_path):
    options = coarse_options()
    target = tmp_path / 'built.npz'
    store.load_or_build(PAIR, target, True, options)
    with np.load(target) as data:
        arrays = {name: data[name] for name in data.files}
    header = json.loads(str(arrays['header']))
    header['format_version'] = store.FORMAT_VERSION - 1
    arrays['header'] = np.array(json.dumps(header, sort_keys=True))
    np.savez_compressed(target, **arrays)
    with pytest.raises(store.StaleSurfaceError) as refused:
        store.load_surface(target)
    message = str(refused.value)
    assert '\n' not in message
    assert 'format version {}; this version reads {}'.format(
        store.FORMAT_VERSION - 1, store.FORMAT_VERSION) in message
    logs = []
    rebuilt = store.load_or_build(PAIR, target, True, options, log=logs.append)
    assert rebuilt.metadata['origin'] == 'built'
    assert set(store.load_surface(target).tables) == {'drive', 'coast'}
