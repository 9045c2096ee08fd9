# Contact readings of the whole e-skin at one instant.
# Only units that are in contact are listed; unit_count tells how many units the skin has.

std_msgs/Header header       # stamp: sim time of the reading; frame_id: world
uint32 unit_count            # number of skin units on the arm
TactileElement[] elements    # units in contact, ordered by unit_id
