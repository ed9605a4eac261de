"""A rating file's ``gear_pair:`` link to a file that cannot be read: the error names it."""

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
import os

from hypoid_ros.cli import rating as cli
from hypoid_ros.common.paths import share_path
import pytest
import yaml

pytestmark = pytest.mark.unit


def _run(argv):
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = cli.main(argv)
    return code, out.getvalue(), err.getvalue()


def _rating_linking(tmp_path, link):
    with open(share_path('config', 'rating', 'gear_pair_rating.yaml'), encoding='utf-8') as f:
        raw = yaml.safe_load(f)
    assert 'gear_pair' in raw
    raw['gear_pair'] = link
    path = tmp_path / 'linked_rating.yaml'
    path.write_text(yaml.safe_dump(raw))
    return path


@pytest.mark.parametrize('link', ['no_such_pair.yaml', 'a_folder'])
def test_an_unreadable_linked_gear_pair_is_named_in_one_line(tmp_path, link):
    (tmp_path / 'a_folder').mkdir()
    rating = _rating_linking(tmp_path, link)
    code, out, err = _run([str(rating)])
    assert code == 2 and not out
    assert err.count('\n') == 1 and 'Traceback' not in err
    assert "gear_pair = '{}'".format(link) in err
    assert os.path.join(str(tmp_path), link) in err
    assert err.startswith('rating: error: invalid rating data: linked_rating.yaml: ')
