"""hypoid_ros: dynamic load monitoring of hypoid gear pairs for ROS 2."""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import os

# The model's linear algebra is thousands of small (14 x 14) solves and eigenproblems, where a
# multi-threaded BLAS only adds threads that spin for work: on a busy 2-core machine the
# bundled surface build took over 300 s with OpenBLAS's default threads and 29 s with one
# (test/benchmarks/bench_blas_threads.py). The limit must be in the environment before numpy
# loads its BLAS, so it is set here, where every hypoid_ros import starts; a value the user
# set is kept. See README "Performance" for a process that imported numpy before hypoid_ros.
for _name in ('OPENBLAS_NUM_THREADS', 'OMP_NUM_THREADS', 'MKL_NUM_THREADS'):
    os.environ.setdefault(_name, '1')
del _name
