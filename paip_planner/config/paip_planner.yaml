/**:
  ros__parameters:
    # interactive_planner
    replan_rate_hz: 50.0          # replans per second of (sim) time
    time_limit_s: 0.012           # time budget of one replan, sim s (fits the 20 ms period)
    search_iterations: 600        # RRT-Connect iterations of one replan (0: time only)
    range_cells: 10.0             # RRT-Connect extension length, cells
    cost_weight: 10.0             # w in J = length + w * integral of operational cost
    free_first: true              # plan through free cells first, operable cells when needed
    unknown_cost: 0.0             # cost given to unknown (-1) cells, in [0, 1)
    ee_height_m: 0.10             # z of the published plan, m above the shelf
    workspace_min_xy: [0.30, 0.05]
    workspace_max_xy: [0.85, 0.60]
    grid_size: 100
    goal_tolerance_m: 0.01        # Reach success distance when the goal gives 0
    reach_timeout_s: 120.0        # sim seconds before a Reach goal is aborted
    t_conf: 0.5                   # Tr(P) at or below which an object counts as modelled
    footprint_margin_m: 0.005     # an object lies on the path when within this of it
    perception_timeout_s: 15.0    # sim s one object may be perceived; then its estimate is used
    # m a perception push may move the object before its estimate is used as it is; 0: off
    # (the paper's rule alone). Off: on the demo cabinet it left the plastic bottle in front of
    # the target for the next push to carry on (HISTORY.md, "A perception push that ends at 4 cm")
    perception_push_max_m: 0.0
    # with the wrist at the perceived object (within perception_reach_m of its footprint), Tr(P)
    # must fall by perception_stall_gain every perception_stall_s, or its estimate is used as
    # it is (force without motion; an object not where the pool has it); 0 s: off
    perception_stall_s: 4.0
    perception_stall_gain: 0.2
    perception_reach_m: 0.07
    inflation_radius_m: 0.03      # cells this close to an inoperable cell cost at least...
    inflation_cost: 0.9           # ...this (the wrist around the planned point); 0 m: off
    progress_movement_m: 0.02     # heading for the target, the arm must move this far...
    progress_time_allowance_s: 8.0  # ...within this many sim s, or the path ahead is marked no-go
    nogo_ahead_m: 0.03            # the no-go mark lies this far ahead of the held arm
    nogo_radius_m: 0.02           # radius of a no-go mark
    # held beside the task target (no progress, no jam recovery push): head for a point
    # side_step_m to one side of the target, square to the push, for side_step_s, then for the
    # target again; sides alternate, side_steps per task target (progress.SideStep; 0: press on).
    # Off: with 4, on the 18 E3 cabinets that time out it solved 1 of the 10 it acted in, and E3
    # seeds 0-5 gave 56 of 60 against 57 without it (docs/results/e3_side_step_df79364)
    side_step_m: 0.04
    side_step_s: 3.0
    side_steps: 0
    switch_improvement: 0.1       # a fresh plan replaces the followed one when J is this much lower
    unreachable_confirm_s: 3.0    # sim s a map-based unreachability proof must hold to give up
    # push re-aiming (push_direction.py): when the way the arm comes leaves the pushed object
    # no room (a wall, a neighbour), go round it to a staging point and push along the
    # direction with room. Off: E3 seeds 0-5 gave 52 of 60 with it as without it, and the
    # episodes where it acted took 13 to 30 s longer (README, docs/results/e3_push_staging);
    # seeds 0-11 on 2026-12-24: 108 of 120 with it, 114 without
    # (docs/results/e3_push_staging_seeds0-5_f337827)
    push_staging: false
    # push re-aiming for the task target's host objects only (within wrist_radius_m of it):
    # their clearing push, which their perception push becomes (MotionIntention._perceiving).
    # Off: E3 seeds 0-5 and 12-17 on 2026-12-24 gave 103 of 120 with it, 107 without
    # (docs/results/e3_host_push_staging_seeds*_c8280a9); 21 of the 27 E3 cabinets one
    # sideways push clears against 19, fewer of those needing more than one push
    # (docs/results/e3_wall_cabinets)
    host_push_staging: false
    # the hosts' clearing push re-aimed only once they are perceived: their perception push
    # goes the way the arm comes, and ends once the cost map shows less than
    # perception_room_margin_m of room ahead of the host (before it jams on the back wall)
    host_push_after_perception: false
    perception_room_margin_m: 0.01
    # jam recovery (MotionIntention.recover_jam): held without progress beside the task target,
    # or the target's host found inoperable under the push, go round that object once and push
    # it at least 60 degrees away from the jammed way, straight through the task target and
    # ending there (objects spring back when let go). Off: on the E3 cabinets it was aimed at
    # (scripts/e3_hard_cabinets.sh, 2026-12-16) it acted as designed and solved none, and the
    # full E3 sweep with it on gave 56 of 60, no gain (README, run 14)
    jam_recovery: false
    # its other half alone (MotionIntention._recover_inoperable_host): the target's host found
    # inoperable under the push by friction alone (stall or blocked: a jam looks the same) is
    # pushed once another way before the target is given up; it acts only where the task would
    # otherwise end UNREACHABLE (in E3 every such verdict is a jam)
    inoperable_host_recovery: true
    theta_max: [400.0, 400.0, 20.0]  # [k N/m, c N s/m, f N], as paip_perception: jam recovery
    #                                  pushes an inoperable object again only when friction
    #                                  alone (f at the limit) makes it inoperable
    push_clearance_m: 0.06        # staging point this far behind the object's rear face
    object_min_depth_m: 0.05      # going round, a footprint counts at least this deep along
    #                               the arm's way (the skin often senses the front face only)
    # re-aiming: the way round an object keeps the arm's body up to this height off it, not
    # only the wrist (0: the wrist). Off: with host_push_staging, 19 of the 27 E3 `wall`
    # cabinets against 21 without it (docs/results/e3_wall_cabinets)
    body_shadow_height_m: 0.0
    perception_push_m: 0.04       # room a perception push needs
    wrist_radius_m: 0.055         # an object holding the task target must move this past it
    staging_tolerance_m: 0.015    # staging point reached within this distance
    staging_timeout_s: 8.0        # sim s to reach it before pushing from where the arm is
    seed: 0
    # the arm's reach layer (every planner): cells where the arm's body at rest would come
    # closer than arm_clearance_m to the cabinet's walls, back or top are forbidden (cost 1)
    arm_reach_layer: true
    arm_clearance_m: 0.02         # m (covers the 1.7 cm the moving arm lags its rest posture)
    arm_clearance_sample_m: 0.02  # posture solves this far apart, interpolated onto the cells
    cabinet_height_m: 0.75        # interior height above the shelf, m
    # the arm model (must be the bridge's and the controller's)
    urdf: kuka_iiwa/model.urdf
    robot_base_xyz: [0.575, -0.03, 0.25]
    robot_base_rpy: [0.0, 0.0, 0.0]
    ee_link_index: 6
    ee_offset_m: [0.0, 0.0, 0.0]
    home_joint_positions: [1.5708, 1.9279, 0.0, -2.0014, 0.0, -0.7877, 0.0]
    tool_tilt_rad: 0.0            # tool tilted about world x, top towards -y (all nodes agree)
