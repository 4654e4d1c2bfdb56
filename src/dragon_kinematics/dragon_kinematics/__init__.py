"""
Bench Dragon kinematics: paths, the rigid chain, exact velocities.

Pure numpy core (no rclpy); the ROS 2 node is ``kinematics_node``; the contest's numbers are
in ``contest``.

The public API is listed in ``__all__`` and importable from the package itself
(``from dragon_kinematics import place_chain``); each name is imported from its module on first use
(``dragon_kinematics.exports``).
"""

from .exports import lazy_exports

# Public name -> the module that defines it.
_EXPORTS = {
    'BenchGeometry': 'bench',
    'ChainPlacement': 'chain',
    'place_chain': 'chain',
    'solve_chain': 'chain',
    'ChainError': 'errors',
    'ArcPiece': 'paths',
    'LinePiece': 'paths',
    'turnaround_pieces': 'paths',
    'coil_in_path': 'paths',
    'CoilInSpiral': 'paths',
    'CoilOutSpiral': 'paths',
    'NativeTables': 'paths',
    'PiecewisePath': 'paths',
    'turnaround_path': 'paths',
    'repeat_time': 'repeats',
    'ArcSpec': 'route',
    'LineSpec': 'route',
    'Route': 'route',
    'SpiralSpec': 'route',
    'check_followable': 'route_chain',
    'place_on_route': 'route_chain',
    'RouteError': 'route_chain',
    'RoutePlacement': 'route_chain',
    'coil_in_route': 'route_contest',
    'turnaround_route': 'route_contest',
    'RouteScenario': 'route_motion',
    'bounded_minimum': 'roots',
    'bracketed_root': 'roots',
    'Arc': 's_curve',
    'SCurve': 's_curve',
    'Segment': 's_curve',
    'ChainState': 'scenarios',
    'coil_in': 'scenarios',
    'route_scenario': 'scenarios',
    'Scenario': 'scenarios',
    'turnaround': 'scenarios',
    'handle_speeds': 'velocities',
    'speeds_from_placement': 'velocities',
}

__all__, __getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)
