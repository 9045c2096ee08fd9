# One e-skin unit's contact reading (paper section V: the multimodal e-skin).
# A unit reports the strongest contact on its patch of the arm surface.

uint32 unit_id               # index of the skin unit, stable for a given arm model
string link_name             # robot link the unit is mounted on
bool in_contact              # false: the geometric fields below are zero
geometry_msgs/Point contact_point   # contact location in the header frame (world), m
geometry_msgs/Vector3 normal        # unit contact normal in the header frame, pointing from the object into the skin
float64 normal_force_n       # normal contact force magnitude, N (>= 0)
