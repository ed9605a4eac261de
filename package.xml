<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>hypoid_ros</name>
  <version>0.1.0</version>
  <description>
    Hypoid gear pair dynamics for a running vehicle stack: a lumped-parameter model solved in the
    frequency domain, a precomputed dynamic load factor surface over pinion speed and torque, a
    monitor node that publishes live K_v, dynamic mesh force and resonance warnings, MCAP logging,
    bag replay and offline analysis.
  </description>
  <maintainer email="maintainers@hypoid-ros.invalid">hypoid_ros maintainers</maintainer>
  <license>Apache-2.0</license>

  <!-- Every key resolves in rosdistro for Jazzy on Ubuntu Noble (test/test_package_xml.py). -->
  <exec_depend>rclpy</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>
  <exec_depend>builtin_interfaces</exec_depend>
  <exec_depend>rosidl_parser</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>ament_index_python</exec_depend>
  <exec_depend>launch</exec_depend>
  <exec_depend>launch_ros</exec_depend>
  <!-- static_transform_publisher, only with publish_mesh_frame:=true -->
  <exec_depend>tf2_ros</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>python3-numba</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <!-- The mcap Python library (PyPI: mcap, with zstandard) has no rosdep key: README,
       "Installing with rosdep", installs it with pip; requirements.txt pins it. -->
  <!-- Nor have rainflow (PyPI: rainflow) and pyarrow, for the durability outputs: pip
       installs them too; requirements.txt pins them. -->
  <!-- Nor has zlib-ng (PyPI: zlib-ng), the chunk CRC-32 of the bulk MCAP reader: pip,
       pinned in requirements.txt. -->
  <!-- Fleet analysis: Dask's distributed (PyPI: dask[distributed]) has no rosdep key
       either (rosdistro rosdep/python.yaml): pip, pinned in requirements.txt. -->
  <exec_depend>python3-tqdm</exec_depend>

  <test_depend>ament_copyright</test_depend>
  <test_depend>ament_flake8</test_depend>
  <test_depend>ament_pep257</test_depend>
  <test_depend>python3-pytest</test_depend>
  <test_depend>python3-pytest-xdist</test_depend>
  <test_depend>python3-rosbags-pip</test_depend>
  <test_depend>mcap-ros2-support</test_depend>
  <!-- import-linter (PyPI), the layer contract's check, has no rosdep key: pip, pinned in
       requirements.txt. -->

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
