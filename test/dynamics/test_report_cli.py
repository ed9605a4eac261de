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
