# The memory pool (/paip/objects) or the simulator's ground truth (/paip/sim/ground_truth).

std_msgs/Header header       # frame_id: world
InteractionObject[] objects
