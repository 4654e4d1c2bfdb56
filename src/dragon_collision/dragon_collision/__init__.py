"""
Bench Dragon collision: bench rectangles, SAT, broad phase, contact searches in time.

Pure numpy / scipy core (no rclpy); the ROS 2 node is ``collision_node``. The public API is each
module's ``__all__``, imported from the module itself: ``frame_check`` (``check_frame``: one
frame's contacts), ``contact_search`` (``earliest_contact``, ``coil_in_limit``,
``min_clearance_over``), ``route_contact`` (``first_contact_on_route``), ``rectangles``
(``bench_rectangles``), ``sat`` (``sat_gap``), ``broad_phase`` (``candidate_pairs``). Nothing
is imported here, so importing one module does not pay for the others.
"""
