"""
Bench Dragon kinematics: the one path model, the rigid chain on it, exact velocities.

Pure numpy core (no rclpy); the ROS 2 node is ``kinematics_node``; the contest's numbers are in
``contest``. The public API is each module's ``__all__``, imported from the module itself:
``route`` (the path: lines, arcs, spirals), ``chain`` (``place_chain``, the speeds),
``scenarios`` (a head moving along a route: ``coil_in``, ``turnaround``, ``route_scenario``),
``turnaround_shape`` (the turnaround's arcs), ``followability``, ``dragon`` and ``inputs`` (the
dragon description and every input's range). Nothing is imported here, so importing one module
does not pay for the others.
"""
