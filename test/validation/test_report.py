"""The ``validation_report`` command: sections, every case passing, and no stale report."""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

from pathlib import Path
import re

from hypoid_ros.cli import validation_report as validation_report_cli
from hypoid_ros.validation import cases
from hypoid_ros.validation import report as validation_report
from hypoid_testing import groups
import pytest

# The report reads the session's fresh surface build and the validation cases that the
# dynamics tests assert: one worker computes both once.
pytestmark = groups.validation

ROOT = Path(__file__).resolve().parents[2]
COMMITTED = ROOT / 'docs' / 'validation.md'


# Generating the report runs every validation case and needs a fresh surface build: the
# tests that need it are goldens (the report is a golden file), out of the quick `-m unit`
# loop.
@pytest.fixture(scope='module')
def generated(tmp_path_factory, fresh_surface):
    # One generation serves every test here; the surface is the session's fresh build (the
    # one the bundled file is compared with), which `validation_report` would build itself.
    base = tmp_path_factory.mktemp('validation')
    # Same layout as docs/validation.md and docs/img, so the relative plot links match.
    output, plots = base / 'validation.md', base / 'img'
    code = validation_report_cli.main(['--output', str(output), '--plots', str(plots)],
                                      surface=fresh_surface)
    return code, output.read_text(encoding='utf-8'), plots


@pytest.mark.golden
def test_report_has_every_section(generated):
    code, text, _ = generated
    assert code == 0
    for heading in ('# Validation report', '## Configuration',
                    '## Validation cases of the dynamics core', '## Response surface accuracy',
                    "## K_v against the article's table",
                    '## Natural frequencies and critical speeds', '## Plots'):
        assert re.search('^{}$'.format(re.escape(heading)), text, re.M), heading
    assert 'do not edit' in text and '`validation_report`' in text
    assert re.search(r'SHA-256 `[0-9a-f]{64}`', text)
    assert 'docs/theory.md section 10' in text
    for rpm, kv in validation_report.ARTICLE_KV:
        assert re.search(r'^\| {:.0f} \| {:.2f} \| \d\.\d{{3}} \|'.format(rpm, kv), text, re.M)
    for statistic in ('K_v relative error, max', 'K_v relative error, 99th percentile',
                      'K_v relative error, mean', 'worst point',
                      'contact-loss flag disagreements'):
        assert '| {} |'.format(statistic) in text


@pytest.mark.golden
def test_every_case_is_listed_and_passed(generated):
    _, text, _ = generated
    section = text.split('## Validation cases of the dynamics core')[1].split('\n## ')[0]
    rows = [line for line in section.splitlines() if line.startswith('| ')][1:]
    titles = {r.title for r in cases.all_cases()}
    assert len(rows) == len(titles)
    for title in titles:
        assert any(row.startswith('| {} |'.format(title.replace('|', '\\|'))) for row in rows)
    assert all(row.endswith('| pass |') for row in rows)
    count = re.search(r'^(\d+) of (\d+) case variants pass\.$', section, re.M)
    assert count and count.group(1) == count.group(2)


@pytest.mark.golden
def test_plots_are_written_and_linked(generated):
    _, text, plots = generated
    total = 0
    for name in validation_report.PLOT_FILES:
        data = (plots / name).read_bytes()
        assert data[:8] == b'\x89PNG\r\n\x1a\n' and len(data) > 10000
        total += len(data)
        assert '](img/{})'.format(name) in text
    assert total < 1.5e6


# Errors at round-off level (1e-6 and below) depend on the BLAS build and the CPU; every
# other figure must match exactly.
ROUND_OFF = re.compile(r'\b\d(?:\.\d+)?e-(?:0[6-9]|[1-9]\d)\b')


@pytest.mark.golden
def test_committed_report_is_current(generated):
    """docs/validation.md is what the code produces now: regenerate with validation_report."""
    _, text, _ = generated
    committed = COMMITTED.read_text(encoding='utf-8')
    assert ROUND_OFF.sub('<round-off>', committed) == ROUND_OFF.sub('<round-off>', text), (
        'docs/validation.md is stale: run `validation_report` from the repository root')
    assert ROUND_OFF.search(text), 'the round-off mask no longer matches the report'


@pytest.mark.unit
def test_round_off_mask_keeps_other_figures():
    assert ROUND_OFF.sub('x', '| 1.84e-13 | 1e-06 | 3.82e-07 |') == '| x | x | x |'
    assert ROUND_OFF.sub('x', '| 0.00148 | 7.31e-05 | 1.05 | 2625.3 |') == (
        '| 0.00148 | 7.31e-05 | 1.05 | 2625.3 |')


@pytest.mark.unit
def test_help_exits_zero(capsys):
    assert validation_report_cli.main(['--help']) == 0
    assert '--output' in capsys.readouterr().out
