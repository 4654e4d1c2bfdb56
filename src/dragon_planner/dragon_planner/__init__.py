"""
Bench Dragon planner: minimal pitch, turnaround S-curve by GA, maximum head speed (any path).

Pure core (no rclpy); the ROS 2 node is ``planner_node`` (with ``planner_requests``,
``planner_messages`` and ``bounded_worker``).

The public API is listed in ``__all__`` and importable from the package itself
(``from dragon_planner import search_pitch``); each name is imported from its module on first use
(``dragon_kinematics.exports``).
"""

from dragon_kinematics.exports import lazy_exports

# Public name -> the module that defines it.
_EXPORTS = {
    'GAConfig': 'genetic',
    'HeadSpeedResult': 'head_speed',
    'max_head_speed': 'head_speed',
    'max_head_speed_on_route': 'path_speed',
    'RouteSpeedResult': 'path_speed',
    'pitch_feasibility': 'pitch_search',
    'PitchSearchResult': 'pitch_search',
    'search_pitch': 'pitch_search',
    'evaluate_design': 'turnaround_ga',
    'plan_turnaround': 'turnaround_ga',
    'TurnaroundDesign': 'turnaround_ga',
}

__all__, __getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)
