"""
The main job's demonstration of a path of your own: a parade loop, as a navigation stack sends it.

A stadium (two 30 m straights joined by half circles of 8 m, 110.27 m round) traced once and then
its first straight again, sampled every ``STEP_M`` along the arcs: a ``nav_msgs/Path`` polyline
of 140.26 m. The head enters it from the straight line behind its first point (the whole chain
lined up there), goes once round and meets its own body where the loop closes; the planner's
``first_contact`` says when and which benches. The points are in the dragon's frame (m).

>>> points = parade_points()
>>> points.shape, round(float(np.hypot(*np.diff(points, axis=0).T).sum()), 3)
((204, 2), 140.263)
"""

import math

import numpy as np

__all__ = ['PARADE_TEXT', 'parade_path', 'parade_points', 'STEP_M']

STRAIGHT_M = 30.0
RADIUS_M = 8.0
#: Spacing (m of arc) of the samples on the half circles.
STEP_M = 0.25
PARADE_TEXT = ('a parade loop: a stadium of two %g m straights and %g m half circles, once '
               'round and along its first straight again' % (STRAIGHT_M, RADIUS_M))


def _half_circle(center_x, start_angle):
    n = int(math.ceil(math.pi * RADIUS_M / STEP_M))
    angles = start_angle + np.linspace(0.0, math.pi, n + 1)[1:]
    return np.column_stack((center_x + RADIUS_M * np.cos(angles),
                            RADIUS_M + RADIUS_M * np.sin(angles)))


def parade_points():
    """Return the parade loop's (N, 2) polyline points (m), counter-clockwise from (0, 0)."""
    return np.vstack(([(0.0, 0.0)], _half_circle(STRAIGHT_M, -math.pi / 2.0),
                      _half_circle(0.0, math.pi / 2.0), [(STRAIGHT_M, 0.0)]))


def parade_path(frame_id='dragon'):
    """Return the parade loop as a ``nav_msgs/Path`` (``dragon_client.requests.path_of``)."""
    from dragon_client.requests import path_of     # ROS messages: only when a path is sent
    return path_of(parade_points(), frame_id)
