"""
Element-wise operations on one sample's plain numbers or on numpy arrays of samples.

A rule written once over one of these two serves both a single sample (the live paths,
where a numpy call on a value of one costs more than the arithmetic) and a block of
samples (the array paths), with the same arithmetic in the same order, so the two give
the same numbers. hypoid_ros.surface.separating and hypoid_ros.monitor.judging_ops add
the operations of their own steps.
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

import numpy as np


class NumberOps:
    """The operations on plain Python numbers and bools."""

    maximum = staticmethod(max)
    minimum = staticmethod(min)
    isfinite = staticmethod(math.isfinite)

    @staticmethod
    def where(condition, a, b):
        """Return ``a`` if ``condition`` else ``b``."""
        return a if condition else b

    @staticmethod
    def negation(flag):
        """Return the logical not of a bool."""
        return not flag


class ArrayOps:
    """The same operations, element-wise, on numpy arrays."""

    maximum = staticmethod(np.maximum)
    minimum = staticmethod(np.minimum)
    isfinite = staticmethod(np.isfinite)
    where = staticmethod(np.where)
    negation = staticmethod(np.logical_not)
