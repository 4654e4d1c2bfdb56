# One piece of a path of our own, in the dragon's frame (m, rad, z = 0). A path is a sequence of
# pieces, each starting where the one before ends (within 1e-6 m), followed by the head in
# order; the contest's coil-in and turnaround are such paths (spiral; spiral, arc, arc, spiral).
uint8 LINE=0
uint8 ARC=1
uint8 SPIRAL=2
uint8 kind
# LINE: from start to end (a length in (0, 100000] m).
geometry_msgs/Point start
geometry_msgs/Point end
# ARC and SPIRAL: the centre (m).
geometry_msgs/Point center
# ARC: radius, in [0.001, 100000] m; polar angle of the start about the centre (rad), and the
# signed angle swept (rad, counter-clockwise positive, 0 < |sweep_angle| <= 2 pi).
float64 radius
float64 start_angle
float64 sweep_angle
# SPIRAL: r = pitch / (2 pi) * theta about the centre (|pitch| in [0.05, 10] m; a negative pitch
# is the point reflection through the centre), from polar angle theta_start to theta_end, each
# in [0, 10000] rad (theta_end < theta_start: inward).
float64 pitch
float64 theta_start
float64 theta_end
