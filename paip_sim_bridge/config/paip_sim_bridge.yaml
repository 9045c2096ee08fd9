# Parameters of sim_bridge (paip_sim_bridge). Declared with types and ranges in
# paip_sim_bridge/sim_bridge_node.py (PARAMS); use with --ros-args --params-file.
/**:
  ros__parameters:
    # Show the PyBullet GUI (needs a display); false runs DIRECT.
    gui: false
    # paced: step at real_time_factor; lockstep: after each published state wait for the effort
    # command that answers it.
    mode: paced
    # Paced mode: sim seconds per wall second; 0 = as fast as possible.
    real_time_factor: 1.0
    # Lockstep: wall time to wait for a command before stepping once with the safe hold.
    lockstep_timeout_s: 0.5
    # Sim time without a valid effort command after which the bridge holds the arm (joint PD +
    # gravity to where it is).
    command_timeout_s: 0.05
    # Physics rate.
    physics_hz: 240.0
    # PyBullet constraint-solver iterations per step.
    solver_iterations: 50
    # KUKA iiwa base position in world, m.
    robot_base_xyz: [0.575, -0.03, 0.25]
    # Joint positions at start and after reset, rad (control point at (0.575, 0.08, 0.10), tool
    # down).
    home_joint_positions: [1.5708, 1.9279, 0.0, -2.0014, 0.0, -0.7877, 0.0]
    # Joint damping of the simulated arm, N m s/rad.
    joint_damping: 0.05
    # Control-point height above the shelf while working; generated targets lie at this height.
    ee_height_m: 0.1
    # Workspace (map) corner, world, m.
    workspace_min_xy: [0.3, 0.05]
    # Workspace (map) far corner, world, m.
    workspace_max_xy: [0.85, 0.6]
    # Interior height of the cabinet (top panel), m.
    cabinet_height_m: 0.75
    # YAML or JSON scenario to load at start; empty: generate one from the parameters below.
    scenario_file: ''
    # Scenario generator seed.
    seed: 0
    # Objects in a generated scenario.
    object_count: 6
    # Probability that a generated object is fixed.
    fixed_probability: 0.1
    # Probability that a generated movable object is inoperable in one theta component (too
    # stiff, too damped or too heavy for the arm to push).
    inoperable_probability: 0.3
    # Targets in a generated scenario.
    target_count: 1
    # How generated targets are drawn: 'mixed' (half the time at an operable object's centre,
    # else anywhere) or 'occupied' (always inside an operable object where one reaches the
    # target window, the case of Fig. 6); also used by /paip/sim/load_scenario.
    target_placement: mixed
    # Fraction of the workspace the objects should cover; 0: the generator's default sizes.
    fill_ratio: 0.0
    # Allowed object contours.
    shapes: [box, cylinder, bottle, irregular]
    # Rate of /clock, Hz of sim time (at most physics_hz). Every node on sim time wakes for each
    # /clock message; a lower rate costs timer resolution (a timer fires on the first /clock at
    # or after it is due).
    clock_rate_hz: 240.0
    # Rate of /paip/ee_odom, Hz of sim time (at most physics_hz; /joint_states is published every
    # step, the controller answers each). Keep it a multiple of tactile_rate_hz so every skin
    # frame has the arm state of its own step.
    ee_odom_rate_hz: 240.0
    # Proximity rays of the whole skin.
    proximity_rays: 128
    # Proximity sensing range, m.
    proximity_range_m: 0.05
    # Readings below this are not trusted, m.
    proximity_min_range_m: 0.002
    # Proximity cast rate (sim time).
    proximity_rate_hz: 60.0
    # Contact reading rate (sim time).
    tactile_rate_hz: 120.0
    # Standard deviation of the contact-force noise, N.
    tactile_noise_n: 0.0
    # Rate of the bridge's /diagnostics (status 'sim_bridge': steps, lockstep time-outs and
    # expired waits), Hz of sim time; also published at once when a count changes.
    diagnostics_rate_hz: 1.0
    # Ground-truth and episode publication rate.
    ground_truth_rate_hz: 10.0
    # Contact force on the arm counted as damage, N.
    damage_force_limit_n: 80.0
    # Target reached within this planar distance, m.
    success_tolerance_m: 0.005
    # An inoperable object displaced more than this is a catastrophic event, m.
    inoperable_displacement_m: 0.01
    # The control point leaving the workspace by more than this is a catastrophic event, m.
    workspace_margin_m: 0.03
