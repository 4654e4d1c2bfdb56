"""
The contest's two paths as routes of pieces: the coil-in spiral; spiral, S-curve, spiral.

A route starts with its straight extension, while the contest's chain lies on the spiral at
t = 0, so each route here begins ``behind`` metres of spiral before the head's place at the
contest's t = 0 (further than the chain is long: the chain is then on the spiral as in the
contest), and that place's arc length s0 on the route comes with it: the contest's head is at
route arc length s0 + v t. Lengths m, angles rad.
"""

import numpy as np

from . import contest, spiral
from .route import ArcSpec, LineSpec, Route, SpiralSpec
from .s_curve import Arc, s_curve

__all__ = ['coil_in_route', 'turnaround_route']

#: Spiral taken before the contest's start by default (m): more than the contest's chain
#: (2.86 + 222 x 1.65 = 369.16 m between its first and last handle).
BEHIND_M = 400.0


def _theta_at(arc_length, b):
    return float(spiral.unchecked_theta_from_arc_length(np.array([arc_length]), b)[0])


def coil_in_route(pitch=contest.COIL_IN_PITCH_M, theta0=contest.COIL_IN_THETA0_RAD,
                  behind=BEHIND_M):
    """
    Return (route, s0): the coil-in spiral from ``behind`` m before theta0 to the centre.

    s0 is the route arc length at theta0 (the head at the contest's t = 0).

    >>> route, s0 = coil_in_route()
    >>> route.kinds.tolist(), round(s0, 9), (route.position(s0).round(9) + 0.0).tolist()
    ([2], 400.0, [8.8, 0.0])
    """
    b = pitch / (2.0 * np.pi)
    theta_start = _theta_at(float(spiral.arc_length(theta0, b)) + behind, b)
    route = Route.from_pieces([SpiralSpec((0.0, 0.0), pitch, theta_start, 0.0)])
    s0 = float(spiral.arc_length(theta_start, b) - spiral.arc_length(theta0, b))
    return route, s0


def turnaround_route(pitch=contest.TURNAROUND_PITCH_M, curve=None, behind=BEHIND_M,
                     after=100.0):
    """
    Return (route, s0): coil-in spiral, the S-curve's pieces, ``after`` m of coil-out spiral.

    ``curve``: an ``s_curve.SCurve`` (default: the contest's); its pieces become ARC and LINE
    pieces, the coil-out a spiral of negative pitch (the point reflection). s0 is the route
    arc length where the head enters the S-curve (the contest's t = 0).

    >>> route, s0 = turnaround_route()
    >>> route.kinds.tolist(), round(s0, 9)
    ([2, 1, 1, 2], 400.0)
    >>> curve = s_curve(contest.TURNAROUND_PITCH_M)
    >>> bool(np.allclose(route.position(s0), curve.entry_point, rtol=0, atol=1e-9))
    True
    """
    curve = s_curve(pitch) if curve is None else curve
    b = pitch / (2.0 * np.pi)
    theta_start = _theta_at(float(spiral.arc_length(curve.entry_theta, b)) + behind, b)
    theta_end = _theta_at(float(spiral.arc_length(curve.exit_theta, b)) + after, b)
    middle = [ArcSpec(tuple(p.center), p.radius, p.start_angle, p.sweep_angle)
              if isinstance(p, Arc) else LineSpec(tuple(p.start), tuple(p.end))
              for p in curve.arcs]
    route = Route.from_pieces([SpiralSpec((0.0, 0.0), pitch, theta_start, curve.entry_theta),
                               *middle,
                               SpiralSpec((0.0, 0.0), -pitch, curve.exit_theta, theta_end)])
    s0 = float(spiral.arc_length(theta_start, b) - spiral.arc_length(curve.entry_theta, b))
    return route, s0
