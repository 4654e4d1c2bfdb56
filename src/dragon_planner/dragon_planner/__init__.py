"""
Bench Dragon planner: minimal pitch, the turnaround's arcs, maximum head speed (any path).

Pure core (no rclpy); the ROS 2 node is ``planner_node`` (with ``planner_requests``,
``turnaround_requests``, ``planner_messages`` and ``bounded_worker``). The public API is each
module's ``__all__``, imported from the module itself: ``pitch_search`` (``search_pitch``),
``pitch_margin`` (one pitch's ``pitch_feasibility`` and ``pitch_margin``), ``turnaround_search``
(``plan_turnaround``), ``turnaround_design`` (one design's evaluation), ``head_speed``
(``max_head_speed``, ``max_head_speed_on_route``), ``genetic``. Nothing is imported here, so
importing one module does not pay for the others.
"""
