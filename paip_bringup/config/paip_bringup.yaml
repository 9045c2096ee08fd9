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

sim_bridge:
  ros__parameters:
    # Reported results run paced at real time (shared/DESIGN.md: latencies count as on the arm).
    mode: paced
    real_time_factor: 1.0

episode_supervisor:
  ros__parameters:
    episode_budget_s: 120.0
    ready_timeout_s: 120.0
    bag_storage: mcap
    shutdown_when_done: true
    tick_rate_hz: 10.0

interactive_planner:
  ros__parameters:
    t_conf: 100.0  # the loop's one T_conf: the same as tactile_estimator's trace_conf
