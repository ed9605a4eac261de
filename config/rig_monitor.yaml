# Parameters of the hypoid_ros monitor node for the virtual rig's bags (bags/rig_runup.mcap,
# bags/rig_coastdown.mcap): their speed and torque come on joint_states (sensor_msgs/
# JointState, joint "pinion", header stamp = measurement time), not on the Float64 topics
# the node reads by default. Every other parameter keeps its default (config/monitor.yaml
# lists them all). `analyze --params config/rig_monitor.yaml bags/rig_runup.mcap` reads the
# bag as the node does; live: `replay bags/rig_runup.mcap` beside
# `ros2 run hypoid_ros monitor --ros-args --params-file config/rig_monitor.yaml
# -p use_sim_time:=true`.
/**:
  ros__parameters:
    input_mode: joint_state
    joint_name: pinion
    # The tacho speed is stamped at the middle of its 10 ms counting window, ~5 ms before it
    # is delivered: the stamp is the measurement time.
    stamp_source: header
