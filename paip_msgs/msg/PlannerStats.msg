# One replan of the interactive planner.

std_msgs/Header header
string planner               # e.g. rrtconnect
bool solved                  # a path was produced (fresh or reused)
bool exact                   # the fresh path reaches the target exactly and never crosses an inoperable cell
bool reused_last_path        # the replan failed and the last valid path was kept
float64 solve_time_s         # wall time of this replan, s
float64 cost_map_age_s       # age of the cost map the plan used, at publication (sim time), s
float64 path_length_m        # length of the published path, m
float64 path_operational_cost  # integral of operational cost along the path, m (cost in [0, 1] times length)
uint64 replans               # replans since start
uint64 failures              # failed replans since start
float64 replan_rate_hz       # replans per second of sim time over the last second
string failure_reason        # empty when solved exactly
