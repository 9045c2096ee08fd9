# Episode bookkeeping of the simulator (for experiments and tests; never read by a PaiP node).

std_msgs/Header header
uint32 episode               # increments at every scenario load or reset
uint32 seed                  # scenario seed
geometry_msgs/Point[] targets    # task targets in world, m
bool[] targets_reached       # per target: the end effector came within tolerance_m of it
float64 tolerance_m          # success tolerance (authors: 0.005 m)
float64 distance_to_target_m # end-effector distance to the first unreached target, m
bool success                 # every target reached and nothing catastrophic
bool catastrophic            # a catastrophic event happened in this episode
string[] events              # catastrophic events so far: force_limit, inoperable_pushed, left_cabinet
float64 max_contact_force_n  # largest skin contact force so far, N
float64 sim_time_s           # sim time since the episode started, s
