"""ament_python build script for hypoid_ros."""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

from glob import glob
import os

from setuptools import find_packages, setup

package_name = 'hypoid_ros'

# Executables, each reachable as `ros2 run hypoid_ros <name>` once installed.
CONSOLE_SCRIPTS = {
    'report': 'hypoid_ros.cli.report:main',
    'build_surface': 'hypoid_ros.cli.build_surface:main',
    'monitor': 'hypoid_ros.cli.monitor:main',
    'replay': 'hypoid_ros.cli.replay:main',
    'recover': 'hypoid_ros.cli.recover:main',
    'make_sample_bags': 'hypoid_ros.cli.make_sample_bags:main',
    'validation_report': 'hypoid_ros.cli.validation_report:main',
    'analyze': 'hypoid_ros.cli.analyze:main',
    'make_fleet': 'hypoid_ros.cli.make_fleet:main',
    'rating': 'hypoid_ros.cli.rating:main',
    'durability': 'hypoid_ros.cli.durability:main',
    'calibrate': 'hypoid_ros.cli.calibrate:main',
}


def share(subdir, pattern):
    """Install files matching pattern from subdir into share/hypoid_ros/subdir."""
    files = sorted(f for f in glob(os.path.join(subdir, pattern)) if os.path.isfile(f))
    return (os.path.join('share', package_name, subdir), files)


setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test', 'test.*']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
        share('config', '*.yaml'),
        share('config', '*.npz'),
        share('config', '*.json'),
        share(os.path.join('config', 'rating'), '*.yaml'),
        share('launch', '*.launch.py'),
        share('bags', '*'),
        share('bags/drive_cycles', '*'),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='hypoid_ros maintainers',
    maintainer_email='maintainers@hypoid-ros.invalid',
    description='Hypoid gear pair dynamics, K_v response surface and monitor node for ROS 2.',
    license='Apache-2.0',
    tests_require=['pytest'],
    entry_points={
        'console_scripts': [f'{name} = {target}' for name, target in CONSOLE_SCRIPTS.items()],
    },
)
