"""
Bench Dragon collision: bench rectangles, SAT, broad phase, contact searches in time.

Pure numpy / scipy core (no rclpy); the ROS 2 node is ``collision_node``.

The public API is listed in ``__all__`` and importable from the package itself
(``from dragon_collision import check_frame``); each name is imported from its module on first use
(``dragon_kinematics.exports``).
"""

from dragon_kinematics.exports import lazy_exports

# Public name -> the module that defines it.
_EXPORTS = {
    'candidate_pairs': 'broad_phase',
    'coil_in_limit': 'contact_search',
    'CoilInLimitResult': 'contact_search',
    'ContactEvent': 'contact_search',
    'earliest_contact': 'contact_search',
    'first_contact_on_route': 'contact_search',
    'min_clearance_over': 'contact_search',
    'MinClearance': 'contact_search',
    'check_frame': 'frame_check',
    'check_rectangles': 'frame_check',
    'FrameCheck': 'frame_check',
    'bench_rectangles': 'rectangles',
    'Rectangles': 'rectangles',
    'rectangle_contact': 'sat',
    'signed_clearance': 'sat',
}

__all__, __getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)
