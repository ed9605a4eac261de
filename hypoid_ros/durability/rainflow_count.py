"""
Rainflow counting of the torque, chunk by chunk, docs/durability.md section 4.

The counting is the ``rainflow`` library's (ASTM E1049-85 section 5.4.4, three-point
method). A stream is counted in chunks by keeping the residue: the reversals still on the
algorithm's stack after a chunk. The next chunk is counted as residue + chunk, which
re-forms the same stack (the residue's ranges strictly decrease towards its end, so
re-reading it closes no cycle) and continues exactly as the whole series would. The cycles
the library reports as half cycles of the residue are provisional; :meth:`cycles` adds them
at half count, as the standard counts a residue.
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import math

from hypoid_ros.common.errors import ConfigurationError
import numpy as np

# What an install without the library is told (requirements.txt pins it; README).
MISSING = ('the Python package rainflow is not installed (pip install rainflow==3.2.0, as '
           'README says)')


class RainflowMissing(ConfigurationError):
    """The rainflow library is not installed: counting is not possible (one line)."""


def rainflow_installed() -> bool:
    """Whether the rainflow library can be imported (a broken install may lack it)."""
    try:
        _rainflow()
    except RainflowMissing:
        return False
    return True


def _rainflow():
    # Imported when counting: the node starts without the library, its damage off.
    try:
        import rainflow
    except ImportError:
        raise RainflowMissing(MISSING) from None
    return rainflow


def _reversals(values):
    """
    Return the reversals of ``values`` (numpy; first and last point included).

    The same points as ``rainflow.reversals``, which the library would find itself, found
    in numpy first because the library's per-point Python loop dominates the cost on long
    bags; equal neighbours are one point, as the library reads them.
    """
    x = np.asarray(values, dtype=float)
    if x.size == 0:
        return []
    u = x[np.concatenate([[True], x[1:] != x[:-1]])]
    if u.size < 3:
        return u.tolist()
    d = np.diff(u)
    turn = np.concatenate([[True], d[:-1] * d[1:] < 0.0, [True]])
    return u[turn].tolist()


def _split_residue(cycles):
    """
    Split the library's cycles into (final cycles, residue reversal values).

    The library ends with the residue as consecutive half cycles, each starting where the
    previous one ended, with strictly decreasing ranges; a half cycle counted earlier
    (the start point discarded) does not continue that chain with a larger range.
    """
    k = len(cycles)
    while k > 0:
        rng, _, count, _, i_end = cycles[k - 1]
        if count != 0.5:
            break
        if k < len(cycles):
            nxt = cycles[k]
            if not (i_end == nxt[3] and rng > nxt[0]):
                break
        k -= 1
    return cycles[:k], cycles[k:]


class RainflowCounter:
    """
    Closed cycles of a torque stream in a range x mean matrix, and the open residue.

    :param range_edges: torque range bin edges (N*m); :param mean_edges: mean edges (N*m).
    The outer bins are open (values beyond the edges land in the first or last bin).

    :raises RainflowMissing: the library is not installed (said before any counting, so a
        bag without reversals cannot hide it).
    """

    def __init__(self, range_edges, mean_edges):
        _rainflow()
        self.range_edges = np.asarray(range_edges, dtype=float)
        self.mean_edges = np.asarray(mean_edges, dtype=float)
        self.matrix = np.zeros((self.range_edges.size - 1, self.mean_edges.size - 1))
        self.residue = []

    def _add(self, cycles, matrix):
        # A zero range (a constant stretch read as a half cycle) is no load cycle.
        arr = np.array([(c[0], c[1], c[2]) for c in cycles if c[0] > 0.0], dtype=float)
        if arr.size == 0:
            return
        i = np.clip(np.searchsorted(self.range_edges, arr[:, 0], side='right') - 1, 0,
                    matrix.shape[0] - 1)
        j = np.clip(np.searchsorted(self.mean_edges, arr[:, 1], side='right') - 1, 0,
                    matrix.shape[1] - 1)
        np.add.at(matrix, (i, j), arr[:, 2])

    def update(self, torque_n_m):
        """Count a chunk of the stream (finite values, in order)."""
        values = np.asarray(torque_n_m, dtype=float)
        if values.size == 0:
            return
        series = _reversals(np.concatenate([self.residue, values]))
        if len(series) < 3:
            # The library reads a two-point series as one reversal and counts nothing;
            # two points are their own residue.
            self.residue = series
            return
        final, residue = _split_residue(list(_rainflow().extract_cycles(series)))
        self._add(final, self.matrix)
        if residue:
            self.residue = [series[residue[0][3]]] + [series[c[4]] for c in residue]
        else:
            self.residue = [series[-1]]

    def residue_cycles(self):
        """Return the residue as half cycles (range, mean, 0.5), as the library counts it."""
        pairs = zip(self.residue, self.residue[1:])
        return [(abs(a - b), 0.5 * (a + b), 0.5) for a, b in pairs]

    def cycles(self):
        """Return the matrix of closed cycles plus the residue at half count."""
        out = self.matrix.copy()
        self._add(self.residue_cycles(), out)
        return out

    def to_dict(self):
        """State as plain Python values."""
        return {'matrix': self.matrix.tolist(), 'residue': list(self.residue)}

    def load_dict(self, state):
        """Restore :meth:`to_dict`'s state (shapes checked by the caller's config)."""
        matrix = np.asarray(state['matrix'], dtype=float)
        if matrix.shape != self.matrix.shape:
            raise ValueError(f'rainflow matrix shape {matrix.shape}, expected '
                             f'{self.matrix.shape}')
        if not (np.isfinite(matrix) & (matrix >= 0.0)).all():
            raise ValueError('rainflow matrix: expected finite cycle counts >= 0')
        residue = [float(x) for x in state['residue']]
        if not all(math.isfinite(x) for x in residue):
            raise ValueError('rainflow residue: expected finite torques')
        self.matrix, self.residue = matrix, residue
