# Parameters of paip_perception (node tactile_estimator). Meanings and ranges: PARAMS in
# paip_perception/tactile_estimator_node.py (each ParamSpec carries its description).
/**:
  ros__parameters:
    workspace_min_xy: [0.3, 0.05]
    workspace_max_xy: [0.85, 0.6]
    grid_size: 100
    frame_id: 'world'
    publish_rate_hz: 20.0
    theta_max: [400.0, 400.0, 20.0]
    trace_conf: 100.0
    min_samples: 30
    force_noise_std_n: 0.2
    prior_std_scale: 1.0
    forgetting_factor: 1.0
    velocity_deadband_m_s: 0.004
    gate_sigma: 4.0
    gate_warmup_samples: 30
    max_consecutive_rejections: 20
    stall_force_n: 21.0
    stall_samples: 6
    stall_max_displacement_m: 0.01
    blocked_force_n: 21.0
    blocked_samples: 240
    confidence_z: 2.0
    bound_min_samples: 15
    reuse_angle_deg: 30.0
    onset_skip_samples: 2
    velocity_source: 'contact'
    direction_mode: 'onset'
    block_samples: 8
    velocity_window_samples: 24
    robot_base_xyz: [0.575, -0.03, 0.25]
    cluster_radius_m: 0.02
    contact_association_m: 0.03
    point_resolution_m: 0.003
    max_points_per_object: 400
    # no pool object wider than this (m): neighbours a few mm apart are one blob to the
    # proximity rings otherwise (E3 run 14: 19 of 60 episodes had a pool object wider than
    # any in the cabinet, up to 31.5 cm; the generated objects are at most 14.4 cm across)
    max_object_extent_m: 0.16
    wall_margin_m: 0.006
    shelf_hit_max_z_m: 0.005
    carve_radius_m: 0.003
    carve_margin_m: 0.01
    sweep_max_z_m: 0.14
    unmodelled_prior_cost: 0.5
    restart_jump_s: 1.0
    warn_throttle_s: 2.0
    input_queue_depth: 100
    diagnostics_rate_hz: 1.0
