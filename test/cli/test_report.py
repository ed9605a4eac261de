"""The ``report`` command: output sections, plots and error handling."""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import contextlib
import io
import re

from hypoid_ros.cli import report as report_cli
from hypoid_ros.validation import model_report
import pytest

pytestmark = pytest.mark.unit


@pytest.fixture(scope='module')
def default_output():
    buffer = io.StringIO()
    with contextlib.redirect_stdout(buffer):
        code = report_cli.main([])
    return code, buffer.getvalue()


def test_default_report_sections(default_output):
    code, text = default_output
    assert code == 0
    for heading in ('Geometry checks', 'Static loads', 'Natural frequencies',
                    'Critical pinion speeds', 'Dynamic load factor', 'Assumptions in use'):
        assert heading in text
    assert 'z_g/z_p = 4.100' in text and '= 5.506' in text
    # Every article speed appears with the article's value next to the model's.
    for rpm, kv in model_report.ARTICLE_KV:
        row = re.search(r'^\s*{:.0f}\s+{:.2f}\s+(\d+\.\d+)'.format(rpm, kv), text, re.M)
        assert row, 'no K_v row for {} rpm'.format(rpm)
        assert float(row.group(1)) >= 1.0
    assert 'assumed.excitation.transmission_error_um' in text


def test_plots_are_written(tmp_path, capsys):
    assert report_cli.main(['--plot', str(tmp_path / 'plots'), '--dof', '10dof']) == 0
    for name in ('kv_vs_speed.png', 'campbell.png'):
        data = (tmp_path / 'plots' / name).read_bytes()
        assert data[:8] == b'\x89PNG\r\n\x1a\n' and len(data) > 10000
    assert '10dof' in capsys.readouterr().out


def test_help_exits_zero(capsys):
    assert report_cli.main(['--help']) == 0
    assert '--plot' in capsys.readouterr().out


@pytest.mark.parametrize('argv, needle', [
    (['/nonexistent/gear_pair.yaml'], 'No such file'),
    (['--dof', '12dof'], 'invalid choice'),
    (['--speed-max', '-5'], 'speed-max'),
    (['--torque', 'abc'], 'invalid float'),
    (['--torque', '0'], 'non-zero'),
])
def test_bad_arguments_give_one_line_and_nonzero(capsys, argv, needle):
    assert report_cli.main(argv) != 0
    err = capsys.readouterr().err
    assert err.count('\n') == 1 and err.startswith('report: error:')
    assert needle in err
    assert 'Traceback' not in err


def test_bad_file_content(tmp_path, capsys):
    path = tmp_path / 'bad.yaml'
    path.write_text('pinion: {teeth: 3}\n')
    assert report_cli.main([str(path)]) == 2
    err = capsys.readouterr().err
    assert err.count('\n') == 1 and 'invalid gear pair data' in err


def test_report_lists_the_campbell_shifts_and_both_flanks(default_output):
    _, text = default_output
    assert 'Speed-dependent modes with gyroscopic coupling' in text
    section = text.split('Critical pinion speeds at the Campbell intersections')[1]
    assert 'drive flank' in section and 'coast flank' in section


def test_standards_beside_the_model(default_output):
    code, text = default_output
    assert code == 0
    section = text.split('K_v beside ISO 10300-1 and AGMA 2003')[1].split('Assumptions')[0]
    header = re.search(r'^\s*rpm\s+model\s+(.*)$', section, re.M).group(1)
    assert header.split() == ['ISO', 'B', '(solid)', 'ISO', 'B', '(inertias)', 'ISO', 'C',
                              'AGMA', '2003']
    rows = re.findall(r'^\s*(\d+)\s+(\d\.\d{3})\s+(\d\.\d{3})\s+(\d\.\d{3})\s+(\d\.\d{3})'
                      r'\s+(\d\.\d{3})\s*$', section, re.M)
    assert [float(r[0]) for r in rows] == list(model_report.STANDARD_SPEEDS_RPM)
    for row in rows:
        solid, inertias = float(row[2]), float(row[3])
        # The article's pinion inertia is 50 times a solid disc's: Method B's resonance
        # speed falls into the speed range and lifts K_v far above the solid-blank value.
        assert 1.0 < solid < inertias
    assert 'resonance speed n_E1' in section
    assert ('model stays within the envelope' in section
            or 'model above the envelope' in section)


def test_standards_comparison_needs_rating_data_for_another_pair(tmp_path):
    from hypoid_ros.common.paths import share_path
    copy = tmp_path / 'pair.yaml'
    copy.write_text(open(share_path('config', 'gear_pair.yaml'), encoding='utf-8').read(),
                    encoding='utf-8')
    buffer = io.StringIO()
    with contextlib.redirect_stdout(buffer):
        assert report_cli.main([str(copy), '--dof', '2dof']) == 0
    assert 'K_v beside ISO 10300-1' not in buffer.getvalue()
    buffer = io.StringIO()
    rating = share_path('config', 'rating', 'gear_pair_rating.yaml')
    with contextlib.redirect_stdout(buffer):
        assert report_cli.main([str(copy), '--dof', '2dof', '--rating', rating]) == 0
    # The 2-DOF model's mesh mode near 3100 rpm (K_v 1.88) stays under ISO 10300-1 Method B
    # with the article's inertias, whose main resonance starts at 2759 rpm.
    assert 'K_v beside ISO 10300-1' in buffer.getvalue()
    assert 'the model stays within the envelope of the standards' in buffer.getvalue()
    assert '<- mode 1 h=1' in buffer.getvalue()


def test_bad_rating_file_is_one_line(tmp_path, capsys):
    bad = tmp_path / 'rating.yaml'
    bad.write_text('pair: {z_1: 3}\n')
    assert report_cli.main(['--rating', str(bad)]) == 2
    err = capsys.readouterr().err
    assert err.count('\n') == 1 and 'invalid rating data' in err


# Every lumped value the physical envelope bounds (hypoid_ros.dynamics.config), by path.
ENVELOPE = [
    (('pinion', 'mass_kg'), 'MASS_KG'), (('gear', 'mass_kg'), 'MASS_KG'),
    (('pinion', 'polar_inertia_kg_m2'), 'INERTIA_KG_M2'),
    (('gear', 'polar_inertia_kg_m2'), 'INERTIA_KG_M2'),
    (('assumed', 'pinion', 'transverse_inertia_kg_m2'), 'INERTIA_KG_M2'),
    (('assumed', 'gear', 'transverse_inertia_kg_m2'), 'INERTIA_KG_M2'),
    (('pair', 'input_inertia_kg_m2'), 'INERTIA_KG_M2'),
    (('pair', 'output_inertia_kg_m2'), 'INERTIA_KG_M2'),
    (('pinion', 'support_stiffness_tangential_N_per_m'), 'SUPPORT_N_PER_M'),
    (('pinion', 'support_stiffness_radial_N_per_m'), 'SUPPORT_N_PER_M'),
    (('gear', 'support_stiffness_axial_N_per_m'), 'SUPPORT_N_PER_M'),
    (('pinion', 'shaft_torsional_stiffness_N_m_per_rad'), 'SHAFT_N_M_PER_RAD'),
    (('gear', 'shaft_torsional_stiffness_N_m_per_rad'), 'SHAFT_N_M_PER_RAD'),
    (('pair', 'mesh_stiffness_N_per_m'), 'MESH_N_PER_M'),
]


def _gear_pair_with(tmp_path, values):
    import copy
    from hypoid_ros.dynamics.config import default_config_path
    import yaml
    with open(default_config_path(), encoding='utf-8') as stream:
        data = copy.deepcopy(yaml.safe_load(stream))
    for path, value in values.items():
        node = data
        for key in path[:-1]:
            node = node[key]
        node[path[-1]] = value
    out = tmp_path / 'pair.yaml'
    out.write_text(yaml.safe_dump(data))
    return str(out)


@pytest.mark.parametrize('path, bounds', ENVELOPE)
@pytest.mark.parametrize('value', [1e300, 1e-300, -1.0])
def test_values_outside_the_physical_envelope_are_refused_by_name(tmp_path, capsys, path,
                                                                  bounds, value):
    assert report_cli.main([_gear_pair_with(tmp_path, {path: value})]) == 2
    err = capsys.readouterr().err
    assert err.count('\n') == 1 and '.'.join(path) in err and 'expected in [' in err


@pytest.mark.parametrize('corner', ['light_and_stiff', 'heavy_and_soft'])
def test_the_corners_of_the_envelope_give_finite_reports(tmp_path, corner):
    # The two extremes of the eigenproblem's condition: the lightest bodies on the
    # stiffest springs, and the heaviest on the softest.
    from hypoid_ros.dynamics import config
    end = 0 if corner == 'light_and_stiff' else 1
    values = {}
    for path, bounds in ENVELOPE:
        lo, hi = getattr(config, bounds)
        mass_like = bounds in ('MASS_KG', 'INERTIA_KG_M2')
        values[path] = (lo, hi)[end] if mass_like else (hi, lo)[end]
    buffer = io.StringIO()
    with contextlib.redirect_stdout(buffer):
        code = report_cli.main([_gear_pair_with(tmp_path, values)])
    text = buffer.getvalue()
    assert code == 0 and 'nan' not in text.lower() and 'inf' not in text.split()
