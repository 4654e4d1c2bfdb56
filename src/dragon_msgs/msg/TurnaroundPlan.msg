# The latest turnaround plan, as the planner publishes it on ~/plan (transient local, depth 1).
std_msgs/Header header
# Spiral pitch (m) and turnaround circle radius (m) the plan was made for.
float64 pitch
float64 turnaround_radius
# Radius ratio first arc / second arc, and the radius (m) at which the head leaves the coil-in spiral.
float64 radius_ratio
float64 entry_radius
# The shape (srv/PlanTurnaround): R_i / R_n of the first n - 1 of its n arcs, and their signed
# sweep weights.
float64[] radius_ratios
float64[] sweep_weights
# The arcs, in the order the head meets them (the contest's S-curve: the larger first).
ArcSegment[] arcs
# Length of the arcs (m).
float64 total_length
# True when no two non-adjacent benches touch at any moment of the turnaround motion.
bool collision_free
