"""The `calibrate` executable: files written and exit 0; a bad field named and exit 2."""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import json
import shutil

from hypoid_ros.cli.calibrate import main
from hypoid_ros.dynamics.config import default_config_path, load_gear_pair
from hypoid_testing.calibration_truth import nominal_config, truth_resonances
from hypoid_testing.calibration_truth import with_peak_amplitudes
import pytest
import yaml

pytestmark = pytest.mark.unit


def _entries():
    out = []
    for r in truth_resonances(nominal_config(), flanks=('drive',), harmonics=(2,)):
        out.append({'order': r.order, 'flank': r.flank, 'speed_rpm': r.speed_rpm,
                    'speed_ci_rpm': list(r.speed_ci_rpm), 'damping_ratio': r.damping_ratio,
                    'damping_ci': list(r.damping_ci), 'source': r.source})
    out.append({'order': 20, 'flank': 'drive', 'speed_rpm': 6000.0,
                'speed_ci_rpm': [5988.0, 6012.0], 'damping_ratio': 0.03,
                'damping_ci': [0.027, 0.033], 'source': 'transfer path'})
    return out


def test_calibrate_writes_the_file_table_and_plot(tmp_path, capsys):
    shutil.copy(default_config_path(), tmp_path / 'pair.yaml')
    source = tmp_path / 'resonances.json'
    source.write_text(json.dumps({'gear_pair': 'pair.yaml', 'resonances': _entries()}))
    assert main([str(source)]) == 0
    out = capsys.readouterr().out
    written = tmp_path / 'pair.calibrated.yaml'
    assert written.is_file() and (tmp_path / 'pair.calibrated.png').stat().st_size > 10000
    assert load_gear_pair(written).mesh_stiffness_n_per_m == pytest.approx(5.3e8, rel=0.01)
    assert 'mesh_stiffness_scale' in out and 'transfer path: housing mode 2000.0 Hz' in out
    # The table row: drive, order 20, mode 13, shift before ~ +2.76 %, after ~ 0.
    row = [line for line in out.splitlines() if line.startswith('drive')][0].split()
    assert row[:3] == ['drive', '20', '13']
    assert float(row[5]) == pytest.approx(2.76, abs=0.05) and abs(float(row[7])) < 0.01


def test_a_bad_field_is_one_line_naming_it_and_exit_2(tmp_path, capsys):
    entries = _entries()
    entries[0]['speed_ci_rpm'] = [8300.0, 8200.0]
    source = tmp_path / 'resonances.yaml'
    source.write_text(yaml.safe_dump({'resonances': entries}))
    assert main([str(source), '--no-plot', '-o', str(tmp_path / 'out.yaml')]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith('calibrate: error: ')
    assert 'resonances[0].speed_ci_rpm' in err[0]
    assert list(tmp_path.iterdir()) == [source]
    entries = _entries()
    del entries[1]['damping_ratio']
    source.write_text(yaml.safe_dump({'resonances': entries}))
    assert main([str(source), '--no-plot']) == 2
    err = capsys.readouterr().err
    assert 'resonances[1].damping_ratio' in err and 'missing' in err
    source.write_text('resonances: [unclosed')
    assert main([str(source)]) == 2
    assert 'valid YAML or JSON' in capsys.readouterr().err


def test_a_known_transfer_gain_fits_the_te_scale_into_the_file(tmp_path, capsys):
    config = nominal_config()
    shutil.copy(default_config_path(), tmp_path / 'pair.yaml')
    entries = [e for e in _entries() if e['source'] == 'transfer path']
    resonances = with_peak_amplitudes(config, truth_resonances(
        config, flanks=('drive',), harmonics=(2, 3)))
    for r in resonances:
        entries.append({'order': r.order, 'flank': r.flank, 'speed_rpm': r.speed_rpm,
                        'speed_ci_rpm': list(r.speed_ci_rpm), 'damping_ratio': r.damping_ratio,
                        'damping_ci': list(r.damping_ci), 'source': r.source,
                        'peak_amplitude': r.peak_amplitude})
    source = tmp_path / 'resonances.yaml'
    source.write_text(yaml.safe_dump({'gear_pair': 'pair.yaml', 'resonances': entries,
                                      'torques_n_m': {'drive': 200.0}}))
    assert main([str(source), '--no-plot', '--transfer-gain', '0.02']) == 0
    out = capsys.readouterr().out
    row = [line for line in out.splitlines() if line.startswith('transmission_error')][0]
    assert float(row.split()[1]) == pytest.approx(1.3, rel=0.03) and 'yes' in row
    written = tmp_path / 'pair.calibrated.yaml'
    loaded = load_gear_pair(written)
    scale = loaded.excitation.te_amplitude_m[0] / config.excitation.te_amplitude_m[0]
    assert scale == pytest.approx(1.3, rel=0.03)
    assert loaded.excitation.te_amplitude_m == pytest.approx(
        [scale * v for v in config.excitation.te_amplitude_m], rel=1e-5)
    # The TE list spans two lines in the original: replaced, the comments around it kept.
    text = written.read_text()
    assert '# ASSUMPTIONS' in text and '# Mesh-stiffness variation a_n' in text
    assert main([str(source), '--no-plot', '--transfer-gain', '-1']) == 2
    assert 'gain' in capsys.readouterr().err
