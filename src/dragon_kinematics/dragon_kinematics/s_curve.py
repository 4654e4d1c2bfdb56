"""
The S-shaped turnaround: two tangent circular arcs joining the coil-in and coil-out spirals.

The head leaves the coil-in spiral r = b * theta (b = pitch / (2 pi)) at the point A where it
crosses the circle r = entry_radius, and rejoins the coil-out spiral (the point reflection of
the coil-in one) at B = -A. Because of the reflection the direction of motion T is the same at
A and B. With N the unit normal at A towards the turn (the right-hand normal: the coil-in motion
is clockwise), the first arc has centre C1 = A + R1 N and the second C2 = B - R2 N; the arcs
touch when |C1 - C2| = R1 + R2, i.e. |2 A + R N|^2 = R^2 with R = R1 + R2, which gives
R = -|A|^2 / (A . N) (A . N < 0). The touching point is C1 + R1 * w with w = (C2 - C1) / R,
which depends on R only, and both arcs sweep the same angle phi (between -N and w), so the total
length R * phi does not depend on the radius ratio R1 / R2.

An ``SCurve`` holds its pieces as a sequence (``arcs``: ``Arc`` and ``Segment`` pieces joined
tangentially from A to B); the contest's is two arcs (``arc1``, ``arc2``), and a third arc or a
line between them is one more entry of that sequence (``paths.turnaround_path`` builds the path
from it).
"""

from dataclasses import dataclass
import math

import numpy as np

from . import contest, spiral
from .arguments import positive


@dataclass(frozen=True, eq=False)
class Arc:
    """
    Circular arc (m, rad).

    center (2,), radius, start_angle (polar angle of the arc's start point about its centre),
    sweep_angle (signed, + = counter-clockwise) and length = radius * |sweep_angle|.

    A quarter circle of radius 2 m about the origin, counter-clockwise from (2, 0): half way
    along it is at 2 (cos 45 deg, sin 45 deg) = (sqrt 2, sqrt 2).

    >>> import math
    >>> arc = Arc(center=np.zeros(2), radius=2.0, start_angle=0.0, sweep_angle=math.pi / 2.0,
    ...           length=math.pi)
    >>> arc.point([0.0, math.pi / 2.0, math.pi]).round(12) + 0.0
    array([[2.        , 0.        ],
           [1.41421356, 1.41421356],
           [0.        , 2.        ]])
    """

    center: np.ndarray
    radius: float
    start_angle: float
    sweep_angle: float
    length: float

    def point(self, u) -> np.ndarray:
        """Point (m) at arc length u (m) from the start, shape u.shape + (2,)."""
        u = np.asarray(u, dtype=float)
        a = self.start_angle + math.copysign(1.0, self.sweep_angle) * u / self.radius
        return np.stack((self.center[0] + self.radius * np.cos(a),
                         self.center[1] + self.radius * np.sin(a)), axis=-1)


@dataclass(frozen=True, eq=False)
class Segment:
    """
    Straight piece from ``start`` to ``end`` (m, (2,) each), ``length`` = |end - start|.

    >>> seg = Segment(start=np.zeros(2), end=np.array([3.0, 4.0]), length=5.0)
    >>> seg.point([0.0, 5.0]).tolist()
    [[0.0, 0.0], [3.0, 4.0]]
    """

    start: np.ndarray
    end: np.ndarray
    length: float

    def point(self, u) -> np.ndarray:
        """Point (m) at arc length u (m) from the start, shape u.shape + (2,)."""
        u = np.asarray(u, dtype=float)
        direction = (np.asarray(self.end) - np.asarray(self.start)) / self.length
        return np.asarray(self.start) + u[..., None] * direction


@dataclass(frozen=True, eq=False)
class SCurve:
    """
    The turnaround between the spirals (m, rad): a sequence of pieces from A to B.

    arcs: the pieces in the order the head meets them (``Arc`` or ``Segment``, tangent at
    every joint; ``s_curve`` gives arc1 of radius R1, clockwise, then arc2 of radius R2,
    counter-clockwise, also ``arc1`` and ``arc2``); entry_theta / exit_theta: theta on the
    coil-in / coil-out spiral at A / B (equal, = entry_radius / b); entry_point A (2,),
    exit_point B = -A (2,); total_length: the pieces' lengths summed.

    The contest's turnaround (pitch 1.7 m, circle 4.5 m, R1 = 2 R2): the spiral crosses the
    circle at the pitch angle gamma = atan(pitch / (2 pi r)), the radii sum to r / cos gamma
    and the length is r (pi - 2 gamma) / cos gamma (``dragon_planner.turnaround_ga``):

    >>> import math
    >>> curve = s_curve(1.7, 4.5, 2.0)
    >>> gamma = math.atan(1.7 / (2.0 * math.pi * 4.5))
    >>> round(curve.total_length, 9), round(4.5 * (math.pi - 2.0 * gamma) / math.cos(gamma), 9)
    (13.621244907, 13.621244907)
    >>> round(curve.arc1.radius + curve.arc2.radius, 9), round(4.5 / math.cos(gamma), 9)
    (4.508126502, 4.508126502)
    >>> round(curve.arc1.radius / curve.arc2.radius, 12), round(math.hypot(*curve.exit_point), 12)
    (2.0, 4.5)
    """

    arcs: tuple
    entry_theta: float
    exit_theta: float
    entry_point: np.ndarray
    exit_point: np.ndarray
    total_length: float

    @property
    def arc1(self):
        """Return the first piece (the contest's first arc)."""
        return self.arcs[0]

    @property
    def arc2(self):
        """Return the second piece (the contest's second arc)."""
        return self.arcs[1]


def s_curve(pitch: float, entry_radius: float = contest.TURNAROUND_RADIUS_M,
            radius_ratio: float = contest.RADIUS_RATIO) -> SCurve:
    """
    Build the S-curve for a spiral of ``pitch`` (m) entered at r = ``entry_radius`` (m).

    ``radius_ratio`` = R1 / R2 > 0. Raises ValueError for non-finite or non-positive inputs or
    when the arcs do not fit (no positive radius sum).
    """
    pitch = positive('pitch', pitch)
    entry_radius = positive('entry_radius', entry_radius)
    radius_ratio = positive('radius_ratio', radius_ratio)
    b = spiral.spiral_b(pitch)
    theta = entry_radius / b
    a = entry_radius * np.array([math.cos(theta), math.sin(theta)])
    t = -spiral.tangent(theta)                      # coil-in direction of motion at A
    n = np.array([t[1], -t[0]])                     # right-hand normal: towards the turn
    a_dot_n = float(a @ n)
    if not a_dot_n < 0.0:
        raise ValueError('the arcs do not fit: the turn normal does not point inward')
    r_sum = -float(a @ a) / a_dot_n
    if not math.isfinite(r_sum) or r_sum <= 0.0:
        raise ValueError(f'the arcs do not fit: radius sum {r_sum!r}')
    r2 = r_sum / (1.0 + radius_ratio)
    r1 = r_sum - r2
    c1 = a + r1 * n
    c2 = -a - r2 * n
    w = (c2 - c1) / r_sum
    start1 = math.atan2(-n[1], -n[0])
    phi1 = (start1 - math.atan2(w[1], w[0])) % (2.0 * math.pi)      # clockwise from -N to w
    start2 = math.atan2(-w[1], -w[0])
    phi2 = (math.atan2(n[1], n[0]) - start2) % (2.0 * math.pi)      # counter-clockwise to N
    if not (phi1 > 0.0 and phi2 > 0.0):
        raise ValueError('the arcs do not fit: zero sweep')
    arc1 = Arc(center=c1, radius=r1, start_angle=start1, sweep_angle=-phi1, length=r1 * phi1)
    arc2 = Arc(center=c2, radius=r2, start_angle=start2, sweep_angle=phi2, length=r2 * phi2)
    return SCurve(arcs=(arc1, arc2), entry_theta=theta, exit_theta=theta, entry_point=a,
                  exit_point=-a, total_length=arc1.length + arc2.length)
