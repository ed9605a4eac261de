"""
The operations the judging steps are written over: one sample's numbers, or arrays of samples.

hypoid_ros.monitor.judging writes each step of judging once, over one of these two (as
hypoid_ros.surface.separating does for its query): :class:`NumberOps` for the live core's
one sample in plain Python floats and bools (numpy on arrays of one judged three times
slower), :class:`ArrayOps` for a block of samples in numpy arrays (the offline pass). Both
do the same arithmetic in the same order, so they give the same numbers bit for bit.
Besides the element-wise operations (hypoid_ros.common.elementwise):

- the operations along the samples, in which judging's recurrences from sample to sample
  are written: ``previous`` (each sample's predecessor's value; the state's before the
  first), ``running_sum`` (sequential sums on from the state's), ``latest`` (the value at
  the latest sample up to each where a flag held; the state's before any) and ``last``
  (what the state keeps after the block). On arrays: a shift, a cumulative sum, a forward
  fill and the last entry; on one sample, the recurrence's single step;
- the readings of the two records and their shapes: a SurfaceSample names its status and
  validity where SurfaceArrays holds codes; ToothSafety has a scalar and an array form
  (held against each other by its own tests); a sample's safety triple and cycles pair are
  tuples, a block's [sample, 3] and [sample, 2] arrays.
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

from hypoid_ros.common import elementwise
from hypoid_ros.monitor import conditions as cond
from hypoid_ros.surface.nonlinear_nodes import VALID_NONLINEAR, VALIDITY_NAMES
from hypoid_ros.surface.table import STATUS_OF_CODE
import numpy as np

_CODE_OF_STATUS = {status: code for code, status in enumerate(STATUS_OF_CODE)}
_JUDGED_OF_CODE = tuple(cond.surface_judged(status) for status in STATUS_OF_CODE)
_NONLINEAR = VALIDITY_NAMES[VALID_NONLINEAR]
_UNKNOWN_SAFETY = (math.nan, math.nan, math.nan)


class NumberOps(elementwise.NumberOps):
    """The operations on one sample's plain numbers (a SurfaceSample, floats and bools)."""

    # -- along the samples: of one sample, the recurrence's step --------------------------

    @staticmethod
    def previous(value, before):
        """Return the value at the sample before: the state's ``before``."""
        return before

    @staticmethod
    def running_sum(step, start):
        """Return the sum on from ``start``: ``step`` added to it."""
        return step + start

    @staticmethod
    def latest(flag, value, before):
        """Return ``value`` if ``flag`` holds at the sample, else the state's ``before``."""
        return value if flag else before

    @staticmethod
    def last(value, before):
        """Return what the state keeps after the sample: its value."""
        return value

    @staticmethod
    def any(flag):
        """Return whether the flag holds at the sample."""
        return flag

    # -- the record and the shapes --------------------------------------------------------

    @staticmethod
    def status_code(sample):
        """Return the sample's status code (an index into table.STATUS_OF_CODE)."""
        return _CODE_OF_STATUS[sample.status]

    @staticmethod
    def surface_judged(code):
        """Return whether a status code's numbers are judged (conditions.surface_judged)."""
        return _JUDGED_OF_CODE[code]

    @staticmethod
    def nonlinear(sample):
        """Return whether the nonlinear mesh describes the sample (its validity)."""
        return sample.validity == _NONLINEAR

    @staticmethod
    def filled(like, value):
        """Return ``value`` for the sample."""
        return value

    @staticmethod
    def columns(*values):
        """Return the sample's values as one tuple (a safety triple, the cycles pair)."""
        return values

    @staticmethod
    def ratios(rating, peak_force_n, speed, solved):
        """Return ToothSafety.ratios of a solved sample (None if not solved)."""
        return rating.ratios(peak_force_n, speed) if solved else None

    @staticmethod
    def with_life(rating, ratios, solved, *cycles):
        """Return ToothSafety.with_life of a solved sample at ``cycles``; NaN if not solved."""
        return rating.with_life(ratios, *cycles) if solved else _UNKNOWN_SAFETY


class ArrayOps(elementwise.ArrayOps):
    """The same operations, along the samples too, on numpy arrays."""

    # -- along the samples ----------------------------------------------------------------

    @staticmethod
    def previous(values, before):
        """Return each sample's predecessor's value; ``before`` for the first."""
        out = np.empty_like(values)
        if out.size:
            out[0] = before
            out[1:] = values[:-1]
        return out

    @staticmethod
    def running_sum(steps, start):
        """Return sequential sums of ``steps`` on from ``start`` (the first: its step + start)."""
        steps = np.array(steps, dtype=float)
        if steps.size:
            steps[0] += start
        return np.cumsum(steps)

    @staticmethod
    def latest(flags, values, before):
        """
        Return, at each sample, ``values`` at the latest sample up to it where ``flags`` held.

        ``before`` where none has yet: a forward fill.
        """
        at = np.maximum.accumulate(np.where(flags, np.arange(flags.size), -1))
        return np.where(at >= 0, values[np.maximum(at, 0)], before)

    @staticmethod
    def last(values, before):
        """Return the last sample's value as a float; ``before`` for a block of none."""
        return float(values[-1]) if values.size else before

    @staticmethod
    def any(flags):
        """Return whether the flag holds at any sample."""
        return bool(flags.any())

    # -- the record and the shapes --------------------------------------------------------

    @staticmethod
    def status_code(arrays):
        """Return the status codes of SurfaceArrays as int8."""
        return arrays.status.astype(np.int8)

    surface_judged = staticmethod(cond.surface_judged_array)

    @staticmethod
    def nonlinear(arrays):
        """Return where the nonlinear mesh describes the samples (their validity codes)."""
        return arrays.validity == VALID_NONLINEAR

    @staticmethod
    def filled(like, value):
        """Return ``value`` at each sample of ``like``."""
        return np.full(like.shape, value)

    @staticmethod
    def columns(*values):
        """Return the values of each sample as one row: [sample, len(values)]."""
        return np.column_stack(values)

    @staticmethod
    def ratios(rating, peak_force_n, speed, solved):
        """Return ToothSafety.ratios_array of the solved samples, [sample, 4]; NaN rows else."""
        out = np.full((solved.size, 4), np.nan)
        out[solved] = rating.ratios_array(peak_force_n[solved], speed[solved])
        return out

    @staticmethod
    def with_life(rating, ratios, solved, *cycles):
        """Return ToothSafety.with_life_array at ``cycles``, [sample, 3]; NaN where not solved."""
        out = rating.with_life_array(ratios, *cycles)
        out[~solved] = np.nan
        return out
