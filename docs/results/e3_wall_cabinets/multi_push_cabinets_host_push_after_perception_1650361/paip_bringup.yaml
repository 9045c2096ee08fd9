# The closed loop's parameters: what the whole graph shares and what differs from each
# package's own defaults (<package>/config/<package>.yaml). `paip graph`, `paip demo` and
# `paip experiment` merge: package defaults < this file < the run's options, and write the result
# beside the run as params.yaml. Sections are node names; '/**' applies to every node.
/**:
  ros__parameters:
    use_sim_time: true
    # The workspace grid every node agrees on (docs/architecture.md, conventions).
    workspace_min_xy: [0.30, 0.05]
    workspace_max_xy: [0.85, 0.60]
    grid_size: 100
    # The tool's tilt about world x, the wrist's top towards the entrance, for the controller
    # and every planner's arm reach layer alike (paip_control.impedance.tool_rotation). At
    # 0.1745 (10 degrees) the wrist's front stays at 5.3 cm where objects are touched, which
    # solves the jams a few mm short of a target; but its back leans 2.5 cm further towards the
    # entrance at the tall objects' tops, and held all the time it cost the demo cabinet
    # (docs/results/HISTORY.md, "The tool tilted 10 degrees"). So the controller tilts only
    # once held pressing on at such a jam (impedance_controller's tool_tilt_trigger below).
    tool_tilt_rad: 0.1745

sim_bridge:
  ros__parameters:
    use_sim_time: false  # the bridge is the clock: it publishes /clock
    # Lockstep paced at real time: each physics step waits for the controller's torques and the
    # simulation never runs ahead of real time. Plain `paced` applies whatever torques arrived,
    # and on this 2-core machine with six Python nodes they arrive 5 to 25 steps late in bursts
    # and the arm goes unstable (paip_control's finding); paced lockstep runs at real time when
    # the machine keeps up and slows sim time, never the torques, when it does not. Each
    # episode reports its wall and sim time, so the achieved real-time factor is on record.
    mode: lockstep
    real_time_factor: 1.0
    # Every node on sim time wakes for each /clock, and rclpy's executor costs CPU per wake: at
    # 240 Hz (every step) the clock alone woke the six nodes 1440 times per sim second. 60 Hz
    # still gives the planner's 50 Hz timer its rate (it fires on the first /clock at or after
    # it is due, 0 to 17 ms late) and the arm state of every skin frame stays at 120 Hz.
    # Measured with the lean nodes (paip_bringup/paip_node.py), docs/architecture.md "Where the
    # loop's CPU goes": 0.21 -> 0.29 of real time for the same episode.
    clock_rate_hz: 60.0
    ee_odom_rate_hz: 120.0

episode_supervisor:
  ros__parameters:
    episode_budget_s: 120.0
    ready_timeout_s: 120.0
    bag_storage: mcap
    record_proximity: false
    shutdown_when_done: true
    tick_rate_hz: 10.0

interactive_planner:
  ros__parameters:
    t_conf: 100.0  # the loop's one T_conf: the same as tactile_estimator's trace_conf
    host_push_after_perception: true

# The arm's force capability and perception's stall bound must agree: the stall test (force
# above k_max dx + c_max dx_dot + stall_force_n for 6 tactile frames proves an object
# inoperable) must lie below the force the arm actually reaches against an object it cannot
# move, and the arm must be able to push what the generator calls operable out of the way.
# History: with paip_control's 10 N planar clamp (back-off at 0.8 x 15 = 12 N) the stall bound
# had to come down to 8 N, and a target inside an object was often out of reach: clearing it
# takes the object's radius plus the wrist's, about 0.1 m, and k dx + c v + f reaches 16 N for
# the generator's operable range (k <= 80, c <= 60, f <= 5). Raising the arm (clamp 25 N) had
# sent its force through the elbow into the side walls (115-192 N, damage limit 80 N); the
# planners' arm reach layer (paip_control.reachability) now keeps the elbow off the walls, so
# the arm pushes with 20 N (force limit 25 N: slow down from 10 N, back off at 20 N) and the
# stall bound sits at 16 N, below what a blocked push reaches. Measured on the same E3
# cabinets (scripts/experiments_small.sh's E3, seeds 0-3, 6/10/15 objects, 2026-12-13):
# 10 N: 9 of 12 solved; 20 N: 11 of 12; no catastrophic event and at most 14 N on the skin
# in either.
# The blocked test catches what the bound cannot: an object that slid and then jammed (against
# a wall, a fixed object, its neighbours) and that the arm presses at rest, held at rest under
# blocked_force_n for 2 s (an operable object of the generator moves under f + c v <= 8 N).
impedance_controller:
  ros__parameters:
    max_planar_force_n: 20.0
    force_limit_n: 25.0
    # Tool down until the arm has been held 1 s pressing on past its plan's end against an
    # object ahead, tilted by tool_tilt_rad from then on until a contact from behind
    # (docs/results/HISTORY.md, "The tilt once held pressing ahead"; 'always' holds the tilt
    # throughout, and with tool_tilt_rad 0 every trigger keeps the tool down).
    tool_tilt_trigger: held_ahead

tactile_estimator:
  ros__parameters:
    stall_force_n: 16.0
    blocked_force_n: 12.0
    blocked_samples: 240

# The Fig. 7 baselines (paip_bringup.baselines), run instead of interactive_planner by
# `--planner model|simulation` (the runner sets `method`).
baseline_planner:
  ros__parameters:
    method: model                 # model (potential field, no pushing) | simulation (rollouts)
    ee_height_m: 0.10             # z of the published plan, m above the shelf
    workspace_min_xy: [0.30, 0.05]
    workspace_max_xy: [0.85, 0.60]
    grid_size: 100
    goal_tolerance_m: 0.01        # Reach success distance when the goal gives 0
    reach_timeout_s: 120.0        # sim seconds before a Reach goal is aborted
    give_up_after_s: 20.0         # sim seconds of failed replans before UNREACHABLE (0: never)
    seed: 0
    apf:                          # model-based planner (paper ref. [37])
      replan_rate_hz: 10.0        # sim-time replans per second (one plan takes ~5-20 ms)
      attractive_gain: 1.0        # k_att, per cell^2
      quadratic_radius_m: 0.055   # quadratic attraction within, conic beyond
      repulsive_gain: 200.0       # k_rep
      influence_distance_m: 0.033 # rho0
      goal_tolerance_m: 0.008     # descent success radius
      unknown_is_obstacle: false  # unknown (-1) cells as objects
      border_is_obstacle: true    # the cabinet walls repel
      shortcut: true              # string-pull the descent path where it stays clear
      shortcut_clearance_m: 0.0055
      follow_partial_path: true   # publish the descent into a local minimum (classical APF)
    sim:                          # simulation-based planner (paper ref. [13])
      replan_rate_hz: 1.0         # sim-time replans per second (one plan takes ~0.1-1.5 s)
      candidate_count: 8          # straight line + random B-splines (+ the last chosen path)
      via_count: 2
      lateral_spread_m: 0.1
      path_spacing_m: 0.01
      push_weight: 5.0            # J = length + w * sum of pushed distances
      time_budget_s: 1.5          # sim s after which no more candidates start (wall: / sim rate)
      fail_if_goal_occupied: true # the paper: both baselines fail when the goal is occupied
      goal_occupancy_from: cost_map # cost_map (as the model-based one) | pool (touch hulls only)
      reuse_last_path: true
      time_step_s: 0.016666666666666666
      solver_iterations: 10
      probe_radius_m: 0.03
      probe_speed_m_s: 0.05       # as paip_control moves the arm
      probe_max_force_n: 40.0
      force_limit_n: 25.0         # paip_control's contact force limit (impedance_controller)
      inoperable_contact_n: 0.5
      max_tracking_error_m: 0.03
      grace_distance_m: 0.03
      settle_time_s: 0.5
      rollout_goal_tolerance_m: 0.01
      object_height_m: 0.20
      default_mass_kg: 0.5
      default_friction_n: 2.0
