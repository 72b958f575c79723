# Parameters of the ROS 2 node (ros2 run wallfollow_ros2 wallfollow_node --ros-args
# --params-file ...), as launch/wallfollow.launch.py passes them. Every value below is the
# default; delete what you do not change. Names are the fields of wallfollow.DVWParams
# (SI units in the names; the two angle lists may be given as *_deg in degrees or *_rad in
# radians, not both) plus the node's own parameters. "/**" applies them to the node
# whatever its name.
/**:
  ros__parameters:
    # --- the controller (DVWParams; the paper's simulation values) ---
    side: right                 # the wall to follow: right | left (left mirrors every angle)
    v_max_mps: 1.0              # eq. (8) top speed; the paper's robot used 0.6
    d_wall_m: 0.8               # eq. (9) distance to keep from the wall
    r_safe_m: 0.3               # eq. (8) stop distance ahead
    d_effect_m: 5.0             # eq. (8) distance ahead at which v reaches v_max
    kp_theta: 0.3               # eq. (12) gains; D terms act on the change per control step
    kd_theta: 0.05
    kp_d: 0.2
    kd_d: 0.35
    axle_m: 0.3                 # eq. (11) wheel separation b (for the wheel speeds)
    fit_range_m: 5.0            # a wall beam counts only below this range
    front_clip_m: 5.0           # front beams are clipped to this (eq. 3)
    wall_beam_angles_deg: [0.0, -4.5, -6.0, -9.0, -18.0, -45.0, -60.0, -90.0]   # P_w, right-wall angles
    front_beam_angles_deg: [-18.0, 0.0, 18.0]                                  # P_o
    hold_steps: 5               # scans the last wall is held when no line fits
    search_v_mps: 0.2           # then: search arc toward the wall side
    search_w_radps: 0.5
    stop_turn_w_radps: 0.5      # front stop: turn in place away from the wall at least this fast
    w_max_radps: .inf            # turn-rate limit, v scaled with w (same arc); .inf = none
    body_stop_lead_s: 0.0        # body stop also looks v * this ahead (the drive's latency); 0 = r_safe_m only
    drive_delay_s: 0.0           # stop's drive model: actuation delay, s (0 with the two lines below = off)
    wheel_speed_max_mps: .inf    # drive model: wheel speed limit, m/s
    wheel_accel_max_mps2: .inf   # drive model: wheel acceleration limit, m/s^2
    control_period_s: 0.1        # drive model: the period commands are sent at, s

    # --- the node ---
    # scan_timeout_s: 0.5       # s; unset (default): max(0.5 s, 2.5 measured scan periods)
    watchdog_period_s: 0.05     # s, how often the watchdog is checked
    idle_zero_twists: 3         # zero twists sent when driving stops (no scans, disabled), then silence
    start_enabled: true         # false: wait for the enable service (std_srvs/SetBool)
    base_frame: base_link       # scans are moved into this frame (TF base_frame -> scan frame)
    mount_x_m: 0.0              # lidar pose in base_frame when TF has no transform within tf_wait_s
    mount_y_m: 0.0
    mount_yaw_rad: 0.0
    tf_wait_s: 1.0              # s after the first scan to wait for TF before using mount_*
    twist_stamped: false        # publish geometry_msgs/TwistStamped instead of Twist
    twist_frame_id: base_link   # header.frame_id of a TwistStamped
    publish_markers: true       # markers: visualization_msgs/Marker (virtual wall, points, d)
    publish_diagnostics: true   # /diagnostics: diagnostic_msgs/DiagnosticArray
