/**:
  ros__parameters:
    # cost_map (see paip_mapping/cost_map_node.py PARAMS for meaning and ranges)
    workspace_min_xy: [0.30, 0.05]   # m, the cost map origin; must match the observed grid
    workspace_max_xy: [0.85, 0.60]   # m
    grid_size: 100                   # cells along x
    geometry_tolerance_m: 1.0e-6     # allowed origin / resolution difference, m
    publish_rate_hz: 10.0            # republish (and recompute on pool change) rate
    publish_on_grid: true            # also publish on every accepted observed grid
    network_config: '8-32'           # shipped GridTopoNet weights: 4-16, 8-32 or 16-64
    weights_file: ''                 # empty: share/paip_mapping/weights/gridtoponet_<config>.pt
    inference_threads: 1             # torch CPU threads
    occupancy_threshold: 0.5         # predicted probability that counts as occupied
    association_radius_m: 0.05       # predicted occupancy this far along an object is that object
    unmodelled_prior_d: 0.5          # D of occupied cells of no modelled object
    unseen_as_unknown: false         # unseen, unpredicted cells: -1 (true) or free 0 (false)
    theta_max: [400.0, 400.0, 20.0]  # [k N/m, c N s/m, f N], as paip_perception
    frame_id: 'world'
    restart_jump_s: 1.0              # older grid stamps: out of order (refused) unless this far back
