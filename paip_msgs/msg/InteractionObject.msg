# One object of the memory pool (paper IV-C), or of the simulator's ground truth.
# theta = [k, c, f] of F = k dx + c dx/dt + f sign(dx/dt) along the push direction (paper eq. 1 to 3).

uint8 UNMODELLED=0           # seen by proximity only, no interaction yet
uint8 ESTIMATING=1           # in contact, Tr(P) above T_conf
uint8 MODELLED=2             # Tr(P) <= T_conf: theta is trusted

uint32 id                    # stable id within the pool (or the scenario, for ground truth)
uint8 state                  # one of the constants above (ground truth: MODELLED)
string shape                 # contour class: box, cylinder, bottle, irregular; empty when unknown
geometry_msgs/Pose pose      # object pose in world (pool: centroid position, identity orientation)
geometry_msgs/Point centroid # footprint centroid in world, m
geometry_msgs/Polygon footprint  # footprint contour in the shelf plane, world, m (z = shelf height)
float64[3] theta             # [k N/m, c N s/m, f N]
float64[9] covariance        # 3x3 row-major covariance P of theta
float64 trace                # Tr(P)
uint32 sample_count          # interaction pairs used for theta
bool operable                # false when any component of theta reaches theta_max (or the object is fixed);
                             # pool: once perception has proven it (a stall, or an estimate at the
                             # limit backed by min_samples pairs or its confidence bound); the cost
                             # map goes by this verdict
bool fixed                   # ground truth only: attached to the world; always false in the pool
float64 operational_cost     # D = mean(theta / theta_max) in [0, 1), 1 when inoperable (paper eq. 5)
geometry_msgs/Vector3 displacement  # pool: where the skin has seen this object pushed since it
                             # was first sensed, world xy, m (ends a perception push); truth: 0
