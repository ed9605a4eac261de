# diagnostic_aggregator analyzers for the hypoid_ros monitor node:
#   ros2 run diagnostic_aggregator aggregator_node --ros-args \
#     --params-file config/diagnostic_aggregator.yaml
# The node publishes its statuses on /diagnostics, named '<node name>: <task>' with the
# hardware_id parameter as hardware_id: 'hypoid_monitor: mesh dynamics' (K_v, S_H, S_F1,
# S_F2, force amplitude, governing criterion, alert state, inputs), 'hypoid_monitor: mcap
# recorder' (only while mcap_enabled is true), 'hypoid_monitor: fatigue damage' (only
# while damage_enabled is true) and 'hypoid_monitor: housing vibration' (only while
# vibration_enabled is true).
# A node started under another name (launch `name:=`, `-r __node:=`) needs the prefix
# below changed to match.
analyzers:
  ros__parameters:
    path: Aggregation
    hypoid_gear_pair:
      type: diagnostic_aggregator/GenericAnalyzer
      path: Hypoid gear pair
      # Shown as 'Hypoid gear pair/mesh dynamics', '.../mcap recorder', '.../fatigue damage',
      # '.../housing vibration'.
      find_and_remove_prefix: ['hypoid_monitor: ']
      # STALE in the aggregate when the monitor stops reporting.
      expected: ['hypoid_monitor: mesh dynamics']
      timeout: 5.0
