# Copyright 2026 The hypoid_ros Authors
#
# Licensed under the Apache License, Version 2.0 (the "License");
# you may not use this file except in compliance with the License.
# You may obtain a copy of the License at
#
#     http://www.apache.org/licenses/LICENSE-2.0
#
# Unless required by applicable law or agreed to in writing, software
# distributed under the License is distributed on an "AS IS" BASIS,
# WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express or implied.
# See the License for the specific language governing permissions and
# limitations under the License.

"""The ``report`` command: output sections, plots and error handling."""

import contextlib
import io
import re

from hypoid_ros.dynamics import report_cli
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
    for rpm, kv in report_cli.ARTICLE_KV:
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
    assert [float(r[0]) for r in rows] == list(report_cli.STANDARD_SPEEDS_RPM)
    for row in rows:
        solid, inertias = float(row[2]), float(row[3])
        # The article's pinion inertia is 50 times a solid disc's: Method B's resonance
        # speed falls into the speed range and lifts K_v far above the solid-blank value.
        assert 1.0 < solid < inertias
    assert 'resonance speed n_E1' in section
    assert ('model stays within the envelope' in section
            or 'model above the envelope' in section)


def test_standards_comparison_needs_rating_data_for_another_pair(tmp_path):
    from hypoid_ros.paths import share_path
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
