# Output of the motion-intention module (paper IV-D): where the planner is heading and why.

uint8 MOTION=0               # heading for the task target
uint8 PERCEPTION=1           # heading for an unmodelled object's centre to perceive it kinesthetically
uint8 UNREACHABLE=2          # the task target lies in an inoperable object or no path exists

std_msgs/Header header       # frame_id: world
uint8 mode                   # one of the constants above
geometry_msgs/Point target   # current planning target in world, m
uint32 object_id             # memory-pool id of the object being perceived (PERCEPTION only)
geometry_msgs/Point task_target  # the user's goal, m
string reason                # human-readable reason for the current mode
