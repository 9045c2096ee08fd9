# impedance_controller (paip_control). Every parameter is declared with its range and meaning in
# paip_control/impedance_controller_node.py (PARAMS); robot facts must match paip_sim_bridge
# (docs/architecture.md, "Robot facts").
/**:
  ros__parameters:
    use_sim_time: true
    # Robot model: the bridge's URDF and base pose, control point = link 6 frame origin.
    urdf: kuka_iiwa/model.urdf
    robot_base_xyz: [0.575, -0.03, 0.25]
    robot_base_rpy: [0.0, 0.0, 0.0]
    ee_link_index: 6
    ee_offset_m: [0.0, 0.0, 0.0]
    ee_height_m: 0.10
    tool_tilt_rate_rad_s: 0.2     # rad/s the commanded tilt moves from the arm's own to its goal
    tool_tilt_trigger: always     # always | contact_ahead (tilted once the skin meets an object ahead)
    #                               | held_ahead (once held 1 s pressing on past the plan's end at one)
    tool_tilt_contact_n: 2.0      # N of skin force that counts as that contact
    tool_tilt_held_s: 1.0         # held_ahead: sim s held (closing on the plan's end < 5 mm/s)
    home_joint_positions: [1.5708, 1.9279, 0.0, -2.0014, 0.0, -0.7877, 0.0]
    tool_tilt_rad: 0.0            # tool tilted about world x, top towards -y (all nodes agree)
    # Impedance law (world axes). 300 N/m in the plane: see architecture.md for why not 100.
    stiffness_n_m: [300.0, 300.0, 600.0]
    damping_ns_m: [40.0, 40.0, 60.0]
    rot_stiffness_nm_rad: [15.0, 15.0, 3.0]
    rot_damping_nms_rad: [0.3, 0.3, 0.05]
    nullspace_stiffness_nm_rad: 10.0
    nullspace_damping_rate_1_s: 10.0
    max_planar_force_n: 10.0
    max_vertical_force_n: 30.0
    torque_limits_nm: [176.0, 176.0, 110.0, 110.0, 110.0, 40.0, 40.0]
    damping_dt_limit: 0.3
    physics_dt_s: 0.004166666666666667
    compensate_coriolis: true
    runaway_speed_rad_s: 2.0
    resume_speed_rad_s: 0.2
    # Path following.
    speed_m_s: 0.05
    accel_m_s2: 0.25
    end_tolerance_m: 0.002     # at the plan's end, an arm further than this from the goal...
    end_press_rate_m_s: 0.01   # ...has the reference move past the goal this fast (0: never)
    end_press_limit_m: 0.05    # ...but never more than this past it, m (off the plan)
    plan_timeout_s: 1.0
    # Contact safety (fractions of force_limit_n).
    force_limit_n: 15.0
    slowdown_fraction: 0.4
    backoff_fraction: 0.8
    resume_fraction: 0.4
    backoff_speed_m_s: 0.05
    backoff_distance_m: 0.01
    tactile_timeout_s: 0.5
    # Body guard (paip_control.body_guard): the arm's point nearest the cabinet, closer than
    # body_guard_distance_m, is pushed away along the normal with stiffness x the intrusion,
    # at most body_guard_max_force_n. The cabinet is the workspace box (walls, back, top).
    workspace_min_xy: [0.30, 0.05]
    workspace_max_xy: [0.85, 0.60]
    cabinet_height_m: 0.75
    body_guard_distance_m: 0.02   # m (the planners' arm_clearance_m); 0: off
    body_guard_stiffness_n_m: 1000.0
    body_guard_damping_ns_m: 400.0
    body_guard_max_force_n: 30.0
    body_guard_damping_rate_limit_1_s: 72.0   # damper <= this x the point's effective mass
    # From this clearance in, before the spring, the damper alone brakes the body's approach:
    # a held arm's self-motion snapped the elbow from over 2 cm to the wall in 0.1 s (E3 9 s5)
    body_guard_braking_distance_m: 0.05   # m; 0: the damper acts with the spring only
    # Closer than this the task yields: the reference stops at the arm until the clearance is
    # 1.5 times this (the guard's 15 N alone lost to a 26 N push, E3 9 s5 bag, 2026-12-22).
    body_yield_distance_m: 0.01   # m; 0: never
    # true: across the guard's band the task's planar force clamp falls with the clearance, to 0
    # at body_yield_distance_m (a held push bent the elbow into the left wall in E3 9 s5)
    body_press_scaling: true
    # Loop.
    trigger: joint_state
    control_rate_hz: 240.0
    joint_state_timeout_s: 0.05
    diagnostics_rate_hz: 10.0
    publish_reference: true
    latency_window_cycles: 2400
