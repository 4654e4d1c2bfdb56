# A circular arc of the turnaround, in the dragon's frame.
# Centre of the circle (m, z = 0).
geometry_msgs/Point center
# Radius (m, > 0).
float64 radius
# Polar angle (rad) of the arc's start point about the centre.
float64 start_angle
# Signed angle (rad) swept from the start point: positive counter-clockwise.
float64 sweep_angle
# Arc length (m) = radius * |sweep_angle|.
float64 length
