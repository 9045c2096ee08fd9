# Proximity rays of the e-skin at one instant, as flat arrays for speed (like sensor_msgs/LaserScan).
# Ray i starts at origins[3i:3i+3] and points along directions[3i:3i+3], both in the header frame.

std_msgs/Header header       # stamp: sim time of the cast; frame_id: world
uint32[] unit_ids            # skin unit carrying ray i
float32[] origins            # ray origins, 3 per ray (x, y, z), m
float32[] directions         # unit ray directions, 3 per ray
float32[] ranges             # distance to the first hit along the ray, m; equal to max_range_m when nothing was hit
float32 min_range_m          # readings below this are not trusted
float32 max_range_m          # sensing range of every ray, m (5 cm in the authors' setup)
