# Two non-adjacent benches began or ended touching: seen between two frames the collision node
# checked one after the other (topic contact_events; the per-frame reports stay on contacts).
# header: the stamp and frame of the checked frame where the change was first seen; the change
# happened after the checked frame before it, at or before this one.
std_msgs/Header header
# Scenario time (s) of that frame, NaN when the frame carried none.
float64 scenario_time
uint8 BEGAN=0
uint8 ENDED=1
# BEGAN or ENDED.
uint8 edge
# The pair, bench_a < bench_b (0 = head bench ... 222 = tail bench).
uint32 bench_a
uint32 bench_b
# Penetration depth (m, > 0): in this frame for BEGAN, in the last frame it was seen for ENDED.
float64 depth
