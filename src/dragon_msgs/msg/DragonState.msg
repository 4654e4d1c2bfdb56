# The full state of the dragon at one scenario time.
# Handles are numbered k = 0 (head front handle) ... 223 (tail rear handle); handle k is the front handle of
# bench k. All arrays have one entry per handle.

# Which path segment a handle is on (values of `segments` on the contest's paths; on a path of
# your own, srv/SetPath, the index of the piece: 0 for the first and the line behind it, 255 for
# 255 and beyond).
uint8 SEGMENT_COIL_IN=0
uint8 SEGMENT_ARC1=1
uint8 SEGMENT_ARC2=2
uint8 SEGMENT_COIL_OUT=3

std_msgs/Header header
# Scenario time (s; on a path of your own, from the path's start).
float64 scenario_time
# Handle centre (m) and the yaw of the bench that starts at that handle (the last handle takes the tail's yaw).
geometry_msgs/Pose[] handles
# Handle velocity (m/s, z = 0).
geometry_msgs/Vector3[] velocities
# Handle speed (m/s, >= 0).
float64[] speeds
# Path segment of each handle (SEGMENT_* above, or the piece index on a path of your own).
uint8[] segments
