"""The ``rating`` command: trace, --json keys, bad input as one line and exit code 2."""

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
import json

from hypoid_ros.cli import rating as cli
from hypoid_ros.common.paths import share_path
import pytest
import yaml

pytestmark = pytest.mark.unit

JSON_KEYS = ('K_v_method_b', 'K_v_method_c', 'K_v_agma', 'n_E1_rpm', 'N', 'F_mt1_N',
             'sigma_H_MPa', 'sigma_F1_MPa', 'sigma_F2_MPa', 'S_H', 'S_F1', 'S_F2')


def _run(argv):
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = cli.main(argv)
    return code, out.getvalue(), err.getvalue()


def test_json_on_the_bundled_pair():
    code, out, err = _run(['--json'])
    assert code == 0, err
    data = json.loads(out)
    for key in JSON_KEYS:
        assert isinstance(data[key], float), key
    assert data['source'] == 'gear_pair_rating.yaml'
    assert 1.0 < data['K_v_method_b'] < 1.3
    assert data['K_v_method_c'] > 1.0 and data['K_v_agma'] > 1.0
    symbols = {row['symbol'] for row in data['trace']}
    assert {'n_E1', 'Z_LS', 'Y_Fa1', 'sigma_FP2'} <= symbols
    assert all(row['equation'] for row in data['trace'])


def test_text_trace_names_equations():
    path = share_path('config', 'rating', 'iso_tr_10300_30_sample1.yaml')
    code, out, _ = _run([path])
    assert code == 0
    assert '1:9' in out and 'n_E1' in out and '2:1' in out and 'sigma_H' in out
    assert '== Summary' in out and 'K_v_method_b' in out


def _bad_file(tmp_path, section, key, value):
    path = share_path('config', 'rating', 'iso_tr_10300_30_sample1.yaml')
    with open(path, encoding='utf-8') as stream:
        raw = yaml.safe_load(stream)
    if value is None:
        del raw[section][key]
    else:
        raw[section][key] = value
    bad = tmp_path / 'bad.yaml'
    bad.write_text(yaml.safe_dump(raw), encoding='utf-8')
    return str(bad)


@pytest.mark.parametrize('section,key,value,accepted', [
    ('pair', 'z_1', 2, '[5, 200]'),
    ('pinion', 'beta_m_deg', 75.0, '[0.0, 60.0)'),
    ('factors', 'K_A', 0.5, '[1.0, 5.0]'),
    ('factors', 'mounting', 'floating', 'one of both_straddle'),
    ('material', 'nu', 'steel', 'a number'),
    ('wheel', 'f_pt_um', None, 'missing'),
])
def test_bad_input_is_one_line_naming_key_and_range(tmp_path, section, key, value,
                                                    accepted):
    code, out, err = _run([_bad_file(tmp_path, section, key, value)])
    assert code == 2 and out == ''
    assert err.count('\n') == 1
    assert '{}.{}'.format(section, key) in err and accepted in err


def test_unknown_key_and_missing_file(tmp_path):
    code, _, err = _run([_bad_file(tmp_path, 'pair', 'b_in', 1.0)])
    assert code == 2 and 'pair.b_in' in err and 'no such field' in err
    code, _, err = _run([str(tmp_path / 'absent.yaml')])
    assert code == 2 and err.count('\n') == 1


def test_help_exits_zero():
    code, out, _ = _run(['--help'])
    assert code == 0 and '--json' in out


def test_data_without_a_valid_tooth_form_exit_2(tmp_path):
    # A tool edge radius of 20 mm on a 3.2 mm module: no root fillet exists.
    code, out, err = _run([_bad_file(tmp_path, 'pinion', 'rho_a0_mm', 20.0)])
    assert code == 2 and out == ''
    assert err.count('\n') == 1 and 'no valid gear geometry' in err


def test_trace_refuses_values_that_are_not_finite_reals():
    from hypoid_ros.rating.trace import Trace
    trace = Trace()
    for bad in (float('nan'), float('inf'), (-1.0) ** 0.5):
        with pytest.raises(ArithmeticError, match='Y_Sa1'):
            trace.add('Y_Sa1', bad, '-', '3:24', 'stress correction factor')
    assert trace.entries == []
