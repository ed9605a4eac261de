# Parameters of the hypoid_ros monitor node (ros2 run hypoid_ros monitor --ros-args
# --params-file config/monitor.yaml, or launch/monitor.launch.py).
#
# Every key is a declared parameter with a description and a range: `ros2 param describe
# /hypoid_monitor <name>` shows them. SI units unless the key says otherwise. Doubles are
# written with a decimal point or an exponent (2.0, 1.0e4): the node refuses 2 for a double
# parameter. `analyze --params` reads this file as the node does.
/**:
  ros__parameters:
    # --- inputs (read-only: fixed at start-up) ---
    # float64: pinion_speed and pinion_torque (std_msgs/Float64);
    # joint_state: velocity and effort of joint_name on joint_states (sensor_msgs/JointState).
    input_mode: float64
    joint_name: pinion
    # Time of a joint state: its header stamp (header) when set and within
    # max_stamp_offset_s [s] of the clock at arrival, else its arrival (arrival).
    stamp_source: header
    # sensor_data (best effort) or reliable (nothing lost while the node keeps up).
    input_qos: sensor_data
    max_stamp_offset_s: 1.0
    # Input rate and loss (publisher sequence gaps) on /diagnostics over this window [s];
    # WARN when more than input_loss_warn_percent of an input's samples was lost in it.
    input_rate_window_s: 1.0
    input_loss_warn_percent: 1.0
    # rad_s (REP-103) or rpm, for stacks that publish rpm.
    speed_unit: rad_s
    # Oldest torque [s] paired with a new speed sample.
    max_pairing_age_s: 0.05
    # STALE when an input is older than this [s].
    input_timeout_s: 0.5
    # Sensor limits: samples beyond them are invalid (reported, never published).
    speed_limit_rad_s: 2000.0
    torque_limit_n_m: 20000.0

    # --- alerts ---
    # Below this |torque| the mesh is lightly loaded: rattle risk, K_v not defined.
    light_load_torque_n_m: 2.0
    # Light load WARNs (rattle risk) only while the pinion turns faster than this [rad/s]
    # and only once it has lasted light_load_dwell_s: torque crosses zero at every change
    # between drive and overrun.
    light_load_min_speed_rad_s: 10.0
    light_load_dwell_s: 2.0
    # Tooth stress at the dynamic mesh force (ISO 10300-2/-3, docs/rating.md section 13):
    # WARN / ERROR below these safety factors (0 turns one off).
    s_h_warn: 1.1
    s_h_error: 1.0
    s_f_warn: 1.56
    s_f_error: 1.3
    # WARN when the force amplitude (F_max - F_min)/2 exceeds this fraction of the static
    # mesh force at the rating torque (0: off).
    amplitude_warn_fraction: 0.5
    # Safety alerts clear above (1 + this) x their minimum, amplitude below (1 - this) x limit.
    criteria_clear_fraction: 0.05
    # ERROR when the teeth separate, above this |speed| [rad/s].
    separation_alert: true
    separation_min_speed_rad_s: 10.0
    # K_v thresholds: set / clear (clear <= set) for WARN and ERROR; 0.0 = off (default).
    kv_warn: 0.0
    kv_warn_clear: 1.4
    kv_error: 0.0
    kv_error_clear: 1.9
    # Which K_v peak makes a critical band dangerous: p95 (over the assumed ranges,
    # docs/theory.md section 14) or nominal.
    band_statistic: p95
    # Band around a critical speed omega_c: +/- multiple * zeta * omega_c (1.0 = half-power).
    band_set_zeta_multiple: 1.0
    band_clear_zeta_multiple: 1.5
    # A condition must hold this long before an alert is raised / cleared [s].
    raise_dwell_s: 0.1
    clear_dwell_s: 1.0
    # Early WARN when the speed trend reaches a dangerous band within the horizon [s]
    # (0 disables); the trend is a least-squares slope over trend_window_s.
    trend_horizon_s: 3.0
    trend_window_s: 0.5
    trend_min_rate_rad_s2: 5.0
    # resonance_warning repeat period while WARN or ERROR [s].
    warning_period_s: 1.0

    # --- outputs ---
    # Publish every n-th sample (alerts still see every one).
    decimation: 1
    # Frame of pinion_mesh_force: origin at the mean mesh point, x tangential (pinion
    # rotation), y radial (out of the pinion axis), z along the pitch-cone generator, away
    # from the pinion's apex. launch/monitor.launch.py can publish it as a static transform
    # (publish_mesh_frame).
    frame_id: pinion_mesh
    # hardware_id of the /diagnostics and resonance_warning statuses; empty: the node's
    # fully qualified name without the leading '/' (rear/hypoid_monitor), also the default
    # asset of the damage state, so that monitors in namespaces of their own differ.
    hardware_id: ""
    # /diagnostics period [s] (at most 1.0).
    diagnostics_period_s: 0.5
    log_throttle_s: 1.0

    # --- surface (read-only) ---
    # Empty: config/gear_pair.yaml of the package share.
    gear_pair_path: ''
    # Empty: the bundled surface (config/gear_pair_surface.npz, as build_surface writes it)
    # for the bundled gear pair, else <gear pair name>_surface.npz next to the gear pair
    # file; in ~/.cache/hypoid_ros when that directory is read-only.
    surface_path: ''
    # Empty: config/surface.yaml of the package share (coverage and resolution; part of the
    # surface's input hash, so other options mean a rebuild).
    surface_options_path: ''
    # Build the surface at start-up when the cache is missing or stale.
    allow_build: true

    # --- fatigue damage (read-only; docs/durability.md) ---
    # Load spectrum and Miner sums (pitting, root bending; dynamic and K_v = 1) on
    # fatigue_damage and /diagnostics, persisted per asset in
    # <damage_state_directory>/<asset_id>.durability.json.
    damage_enabled: true
    # e.g. truck_0042/rear; empty: hardware_id.
    asset_id: ''
    # Empty: $ROS_HOME/hypoid_ros/durability.
    damage_state_directory: ''
    # Save period [s] of the node clock (also saved at shutdown).
    damage_save_period_s: 5.0
    # The samples are accumulated as one block every this many s of the node clock.
    damage_flush_period_s: 1.0
    # Damage rate (per hour) over this window [s] of the node clock.
    damage_rate_window_s: 60.0
    # ISO 10300 rating data of the gear pair (tooth stress alerts and the damage's S-N
    # curves). Empty: config/rating/gear_pair_rating.yaml of the package share.
    rating_path: ''
    # YAML mapping of bins, max_gap_s, below_endurance; empty: the defaults.
    damage_options_path: ''

    # --- MCAP recording inside the node (read-only) ---
    # One rosbag2 bag folder per run, <mcap_directory>/<mcap_prefix>_<date-time>/, with
    # metadata.yaml and <folder>_<n>.mcap files (ros2 bag info / play open the folder).
    mcap_enabled: true
    # Empty: $ROS_HOME/hypoid_ros/mcap (ROS_HOME defaults to ~/.ros).
    mcap_directory: ''
    # A plain name (no '/'): the bag folder stays inside mcap_directory.
    mcap_prefix: hypoid_monitor
    mcap_topics:
      - pinion_speed
      - pinion_torque
      - joint_states
      - dynamic_load_factor
      - dynamic_mesh_force
      - pinion_mesh_force
      - resonance_warning
      - fatigue_damage
      - housing_vibration
      - housing_imu
      - vibration_orders
      - /diagnostics
    mcap_flush_period_s: 1.0
    mcap_queue_size: 10000
    # A new file past 256 MiB or 10 min of log time (0: no rotation by size / by duration);
    # rotation keeps the in-memory chunk index of the open file bounded.
    mcap_max_file_bytes: 268435456
    mcap_max_file_duration_s: 600.0

    # --- housing vibration (read-only; README, Housing vibration) ---
    # Order-track a housing accelerometer against the pinion speed: vibration_orders and
    # the 'housing vibration' status on /diagnostics.
    vibration_enabled: false
    # sensor_msgs/LaserScan blocks (5-50 kHz, at most 10 ms); empty: none.
    vibration_topic: housing_vibration
    # sensor_msgs/Imu, one sample per message, at imu_sample_rate_hz [Hz]; empty: none.
    imu_topic: ''
    imu_axis: x
    imu_sample_rate_hz: 1000.0
    # Speed bins [rpm] of the running order cut in which resonances are looked for.
    vibration_cut_bin_rpm: 20.0
    # HousingPath YAML (gain, mode_hz, damping_ratio); empty: amplitudes not compared.
    vibration_transfer_path: ''
    # WARN when a mesh order exceeds this multiple of the model's prediction.
    vibration_warn_ratio: 2.0
    # The tracker's settings, each a parameter vibration_tracking.<field> of
    # hypoid_ros.vibration.settings.TrackingSettings (defaults there), e.g.:
    # vibration_tracking:
    #   revolutions_per_block: 10
    #   reorder_window_s: 0.1
