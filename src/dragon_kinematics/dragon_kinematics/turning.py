"""
How far a route's tangent turns: the prefix sums the chain's certificates read in O(1).

Angles rad, from s = 0, corners included. Design notes: docs/kinematics.md#turning
"""

import math

import numpy as np

from . import spiral
from .pieces import ARC, SPIRAL, spiral_parts

__all__ = []

#: A joint whose tangent turns by more than this (rad) is a corner.
CORNER_TOL = 1e-9
#: Most rows a link's stretch may cross for ``Turning.spread`` (beyond: not certified by it).
MAX_SPREAD_ROWS = 256


def _signed_corners(end_angle, start_angle):
    """Return the signed turn (rad, in (-pi, pi]) from each end angle to the next start."""
    turn = np.remainder(start_angle - end_angle + math.pi, 2.0 * math.pi) - math.pi
    return np.where(turn == -math.pi, math.pi, turn)


class Turning:
    """
    The turning prefix sums of a route's rows, built by ``route.Route`` (docs/kinematics.md).

    >>> from dragon_kinematics.route import Route
    >>> turns = Route.from_points([(0, 0), (3, 0), (3, 4)]).turns   # a right angle after 3 m
    >>> turns.absolute(np.array([1, 2]), np.array([1.0, 1.0])).round(12).tolist()
    [0.0, 1.570796326795]
    """

    def __init__(self, kind, sign, omega, table, first_infinite, spiral_rows):
        self._kind, self._sign, self._spiral_rows = kind, sign, spiral_rows
        # the arcs' rate of turning per native parameter (their arc length), 0 elsewhere
        self._rate = np.where(kind == ARC, omega, 0.0)
        self._abs_rate = np.abs(self._rate)
        p_ref = np.concatenate(([0.0], table['p_ref']))
        self._tau_ref = np.where(kind == SPIRAL, spiral.tangent_angle(p_ref), 0.0)
        signed = np.zeros(table['kind'].size)
        arcs, spirals = table['kind'] == ARC, table['kind'] == SPIRAL
        signed[arcs] = table['omega'][arcs] * table['length'][arcs]
        with np.errstate(invalid='ignore'):
            end_tau = spiral.tangent_angle(np.where(table['sign'] > 0, table['p_hi'],
                                                    table['p_lo']))
            signed[spirals] = (end_tau - spiral.tangent_angle(table['p_ref']))[spirals]
        corner = np.zeros(signed.size)
        corner[1:] = _signed_corners(table['end_angle'][:-1], table['start_angle'][1:])
        self.has_corners = bool((np.abs(corner) > CORNER_TOL).any())
        absolute = np.abs(signed)
        if first_infinite:
            signed[0] = absolute[0] = 0.0       # both measured from its end, s = 0
        # TV and SV at each row's start (its reference; the first row's end if infinite)
        tv = np.concatenate(([0.0], np.cumsum(absolute)[:-1])) + np.cumsum(np.abs(corner))
        sv = np.concatenate(([0.0], np.cumsum(signed)[:-1])) + np.cumsum(corner)
        self._tv_ref = np.concatenate(([0.0], tv))
        self._sv_ref = np.concatenate(([0.0], sv))
        self._sv_end = self._sv_ref + np.concatenate(([0.0], signed))
        for array in (self._tau_ref, self._tv_ref, self._sv_ref, self._sv_end):
            array.setflags(write=False)

    def _sum(self, ref, row, p, absolute):
        """Return ref[row] plus the turn since each row's reference (|.| along the motion)."""
        p = np.asarray(p, dtype=float)
        rate = self._abs_rate if absolute else self._rate
        out = np.asarray(ref[row] + rate[row] * p)
        for where, k in spiral_parts(self._kind, self._spiral_rows, row):
            turn = spiral.tangent_angle(p[where]) - self._tau_ref[k]
            out[where] += self._sign[k] * turn if absolute else turn
        return out

    def absolute(self, row, p):
        """Return the total absolute turning TV (rad) at native parameters p on rows ``row``."""
        return self._sum(self._tv_ref, row, p, True)

    def signed(self, row, p):
        """Return the signed direction angle SV (rad, from s = 0) at p on rows ``row``."""
        return self._sum(self._sv_ref, row, p, False)

    def spread(self, rear_row, rear_p, front_row, front_p):
        """Return how far (rad) SV spreads (max - min) over each stretch (N,), rear to front."""
        rear = self.signed(rear_row, rear_p)
        front = self.signed(front_row, front_p)
        out = np.abs(front - rear)
        for i in np.flatnonzero(front_row != rear_row):
            b, f = int(rear_row[i]), int(front_row[i])
            if f - b > MAX_SPREAD_ROWS:
                out[i] = math.inf
                continue
            values = np.concatenate(([rear[i], front[i]], self._sv_end[b:f],
                                     self._sv_ref[b + 1:f + 1]))
            out[i] = float(values.max() - values.min())
        return out
