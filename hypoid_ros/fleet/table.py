"""The fleet table (Parquet and CSV, a row per bag) and the fleet summary plot."""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import math
from typing import List

FLEET_STEM = 'fleet'


def columns_of(rows: List[dict]) -> List[str]:
    """Every column of ``rows`` in first-seen order (failed rows have fewer)."""
    return list(dict.fromkeys(key for row in rows for key in row))


def to_table(rows: List[dict]):
    """Return a pyarrow Table of ``rows``; a column a row lacks is null there."""
    import pyarrow as pa
    names = columns_of(rows)
    return pa.table({name: [row.get(name) for row in rows] for name in names})


def write_table(rows: List[dict], base: str) -> List[str]:
    """Write ``base``.parquet and ``base``.csv; return their paths."""
    import pyarrow.csv as pacsv
    import pyarrow.parquet as pq
    table = to_table(rows)
    pq.write_table(table, base + '.parquet')
    pacsv.write_csv(table, base + '.csv')
    return [base + '.parquet', base + '.csv']


def _band_seconds_by_asset(rows: List[dict]):
    ok = [r for r in rows if r.get('status') == 'ok']
    bands = [c for c in columns_of(ok) if c.startswith('band_')]
    assets = sorted({r['asset_id'] for r in ok})
    totals = {a: [sum(r.get(b) or 0.0 for r in ok if r['asset_id'] == a) for b in bands]
              for a in assets}
    return assets, bands, totals


def write_plot(rows: List[dict], path: str) -> None:
    """Time in each critical band per asset (stacked) and the highest K_v per asset."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    import numpy as np
    assets, bands, totals = _band_seconds_by_asset(rows)
    fig, (top, bottom) = plt.subplots(2, 1, figsize=(max(8.0, 0.35 * len(assets) + 4), 8),
                                      sharex=True)
    x = np.arange(len(assets))
    floor = np.zeros(len(assets))
    cmap = plt.get_cmap('tab20')
    for j, band in enumerate(bands):
        values = np.array([totals[a][j] for a in assets])
        if not values.any():
            continue
        top.bar(x, values, bottom=floor, color=cmap(j % 20), label=band[len('band_'):-2])
        floor += values
    top.set_ylabel('time in critical bands [s]')
    top.grid(True, axis='y', alpha=0.3)
    if floor.any():
        top.legend(fontsize=6, ncol=4, loc='upper right', title='mode, harmonic')
    kv = []
    for a in assets:
        values = [r['kv_max'] for r in rows if r.get('status') == 'ok' and r['asset_id'] == a
                  and r.get('kv_max') is not None and not math.isnan(r['kv_max'])]
        kv.append(max(values) if values else math.nan)
    bottom.bar(x, kv, color='tab:red')
    bottom.set_ylabel('max K_v [-]')
    bottom.grid(True, axis='y', alpha=0.3)
    finite = [v for v in kv if not math.isnan(v)]
    if finite:
        bottom.set_ylim(min(1.0, min(finite)) * 0.98, max(finite) * 1.02)
    bottom.set_xticks(x, assets, rotation=90, fontsize=7)
    bottom.set_xlabel('asset')
    failed = sum(1 for r in rows if r.get('status') != 'ok')
    top.set_title(f'fleet: {len(rows)} bags, {len(assets)} assets'
                  + (f', {failed} failed' if failed else ''))
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
