# The full state of the dragon at one scenario time.
# Handles are numbered k = 0 (head front handle) ... 223 (tail rear handle); handle k is the front handle of
# bench k. All arrays have one entry per handle.

# `segments` is the index of the path piece each handle is on, whatever the path: on the
# contest's turnaround 0 = the coil-in spiral, 1 .. n = its n arcs in order (two for the
# S-curve), n + 1 = the coil-out spiral; on the coil-in 0; on a path of your own (srv/SetPath)
# 0 for the first piece and the line behind it. 255 stands for 255 and beyond. (Until version
# 0.2 the codes were the constants SEGMENT_COIL_IN = 0, SEGMENT_ARC1 = 1, SEGMENT_ARC2 = 2 and
# SEGMENT_COIL_OUT = 3, the same values on the contest's two-arc S-curve.)

std_msgs/Header header
# Scenario time (s; on a path of your own, from the path's start). Past the end of the playback
# the kinematics node keeps publishing at its rate: scenario_time stays at t_end, velocities and
# speeds are 0 (parameter stop_at_end:=true stops publishing at the end instead). While paused
# (time_scale 0) it publishes the state at the paused scenario time at its rate, as it is.
float64 scenario_time
# Handle centre (m) and the yaw of the bench that starts at that handle (the last handle takes the tail's yaw).
geometry_msgs/Pose[] handles
# Handle velocity (m/s, z = 0).
geometry_msgs/Vector3[] velocities
# Handle speed (m/s, >= 0).
float64[] speeds
# Path piece of each handle (its index, see above).
uint8[] segments
