"""
One pitch measured: is its coil-in to the turnaround circle contact-free, and by how much.

Feasibility of a pitch p (m): the coil-in scenario of that pitch (head front handle at
theta0 = 32 pi at t = 0, i.e. on ring 16 at r = 16 p, moving inward) has no contact between
two non-adjacent benches at ANY moment from t = 0 until the head front handle reaches the
turnaround circle r = R, at t = T(p) = L(32 pi) - L(R / b) (``coil_in_duration``; head speed
1 m/s, the geometry does not depend on the speed).  ``pitch_feasibility`` decides that with
``dragon_collision.contact_search.earliest_contact`` and its certified step bound, so a brief
contact between samples cannot be missed; ``pitch_margin`` measures it: the least clearance
(m) over the same motion, its sign certified, a continuous function of the pitch.

Checking only the last moment (``final_clearance``) is not enough: the head bench passes the
benches of the next ring out one after the other, and the clearance dips at each pass, so the
last dip before the circle is deeper than the clearance at the circle itself.  The end-only
threshold is about 0.03 m lower than the true one (``search_pitch(..., check='end_only')``;
the tests measure the gap).  ``pitch_search`` searches these for the minimal pitch.

>>> coil_in_duration(0.25, 4.5)      # ring 16 at 16 x 0.25 = 4 m: already inside the circle
0.0
"""

from dataclasses import dataclass

from dragon_collision.contact_search import earliest_contact, min_clearance_over
from dragon_collision.frame_check import check_frame
from dragon_kinematics import contest, spiral
from dragon_kinematics.arguments import positive
from dragon_kinematics.bench import BenchGeometry
from dragon_kinematics.scenarios import coil_in
import numpy as np

__all__ = ['coil_in_duration', 'final_clearance', 'pitch_feasibility', 'pitch_margin']

THETA0 = contest.COIL_IN_THETA0_RAD
#: Seconds before the circle checked first by the searches (contacts near the threshold).
TAIL_WINDOW = 30.0
#: Branch-and-bound tolerance (m) of ``pitch_margin``: a looser bound is cheaper, and only
#: margins closer to zero than this need the yes/no contact check to certify their sign.
MARGIN_TOL = 1e-3


def coil_in_duration(pitch: float,
                     turnaround_radius: float = contest.TURNAROUND_RADIUS_M,
                     theta0: float = THETA0) -> float:
    """
    Time (s at 1 m/s) for the head front handle to go from ``theta0`` (32 pi) to r = R.

    Parameters
    ----------
    pitch : float
        Spiral pitch (m).
    turnaround_radius : float
        R (m).
    theta0 : float
        The head front handle's polar angle (rad) at t = 0.

    Returns
    -------
    float
        The spiral's arc length (m) from theta0 in to r = R, so the seconds at 1 m/s; zero
        when the head already starts inside the circle (theta0 / 2 pi * pitch <= R).

    """
    pitch = positive('pitch', pitch)
    radius = positive('turnaround_radius', turnaround_radius)
    b = spiral.spiral_b(pitch)
    theta_end = radius / b
    if theta_end >= theta0:
        return 0.0
    return float(spiral.arc_length(theta0, b) - spiral.arc_length(theta_end, b))


@dataclass(frozen=True)
class PitchFeasibility:
    """
    Whether a pitch (m) coils in to the circle contact-free.

    duration: s (head speed 1 m/s) from t = 0 to the circle; contact_time: s of the first
    contact (None when feasible), between benches bench_a < bench_b (-1 when feasible).
    """

    pitch: float
    feasible: bool
    duration: float
    contact_time: object
    bench_a: int
    bench_b: int


def pitch_feasibility(pitch: float, turnaround_radius: float = contest.TURNAROUND_RADIUS_M,
                      geometry: BenchGeometry = BenchGeometry(),
                      earliest: bool = True, theta0: float = THETA0) -> PitchFeasibility:
    """
    Decide feasibility over the whole coil-in to the circle (see the module docstring).

    The contest's 0.55 m coils in to the 4.5 m circle without contact (the least pitch that
    does is 0.4503 m, test_pitch_search.py), the head travelling the spiral's arc length
    L(32 pi) - L(4.5 / b) to get there; at 0.40 m the benches touch from t = 0 on:

    >>> import math
    >>> free = pitch_feasibility(0.55)
    >>> free.feasible, free.contact_time
    (True, None)
    >>> def arc_length(theta, b=0.55 / (2.0 * math.pi)):
    ...     return b / 2.0 * (theta * math.hypot(1.0, theta) + math.asinh(theta))
    >>> abs(free.duration - (arc_length(32.0 * math.pi) - arc_length(9.0 * math.pi / 0.55))) < 1e-9
    True
    >>> tight = pitch_feasibility(0.40)
    >>> tight.feasible, tight.contact_time
    (False, 0.0)

    Parameters
    ----------
    pitch : float
        Spiral pitch (m).
    turnaround_radius : float
        Radius (m) of the circle the head coils in to.
    geometry : BenchGeometry
        The benches.
    earliest : bool
        Scan from t = 0 and report the earliest contact. False (what the searches use) checks
        the last ``TAIL_WINDOW`` seconds first, where the contacts of pitches near the
        threshold are, and the rest only if that part is clear: the same verdict, sooner for
        infeasible pitches, but the contact reported is the earliest of the part it was in.
    theta0 : float
        The head front handle's polar angle (rad) at t = 0.

    Returns
    -------
    PitchFeasibility
        feasible; duration (s at 1 m/s) to the circle; contact_time (s, None when feasible)
        between benches bench_a < bench_b (-1 when feasible).

    """
    duration = coil_in_duration(pitch, turnaround_radius, theta0)
    scenario = coil_in(pitch=pitch, head_speed=1.0, geometry=geometry, theta0=theta0)
    if duration > 0.0:
        split = 0.0 if earliest else max(0.0, duration - TAIL_WINDOW)
        windows = [(split, duration)] + ([(0.0, split)] if split > 0.0 else [])
        for start, end in windows:
            event = earliest_contact(scenario, start, end)
            if event is not None:
                return PitchFeasibility(float(pitch), False, duration, float(event.time),
                                        int(event.bench_a), int(event.bench_b))
        return PitchFeasibility(float(pitch), True, duration, None, -1, -1)
    check = check_frame(scenario.state(np.array([0.0])).positions[:, 0], geometry)
    if check.in_contact:
        a, b = check.min_pair
        return PitchFeasibility(float(pitch), False, 0.0, 0.0, int(a), int(b))
    return PitchFeasibility(float(pitch), True, 0.0, None, -1, -1)


def final_clearance(pitch: float, turnaround_radius: float = contest.TURNAROUND_RADIUS_M,
                    geometry: BenchGeometry = BenchGeometry(), theta0: float = THETA0) -> float:
    """
    Least clearance (m) of non-adjacent benches at the moment the head reaches the circle.

    Parameters
    ----------
    pitch, turnaround_radius, geometry, theta0
        As in ``pitch_feasibility``.

    Returns
    -------
    float
        The clearance (m): <= 0 a contact.

    """
    duration = coil_in_duration(pitch, turnaround_radius, theta0)
    scenario = coil_in(pitch=pitch, head_speed=1.0, geometry=geometry, theta0=theta0)
    positions = scenario.state(np.array([duration])).positions[:, 0]
    return float(check_frame(positions, geometry).min_clearance)


@dataclass(frozen=True)
class PitchMargin:
    """
    Signed margin of a pitch (m): the least clearance (m) over the coil-in to the circle.

    value: the least clearance found at a sample (m; <= 0 is a real contact) and lower_bound
    (m) <= the true least clearance <= value; time (s) and bench_a < bench_b: where the least
    clearance was found; duration: s to the circle; sign_proven: the branch and bound proved
    the sign of the true least clearance (see ``certain``).
    """

    pitch: float
    value: float
    lower_bound: float
    time: float
    bench_a: int
    bench_b: int
    duration: float
    sign_proven: bool = False

    @property
    def certain(self) -> bool:
        """Whether the sign of ``value`` is the verdict (else ask ``pitch_feasibility``)."""
        return self.sign_proven or self.value <= 0.0 or self.lower_bound > 0.0


def pitch_margin(pitch: float, turnaround_radius: float = contest.TURNAROUND_RADIUS_M,
                 geometry: BenchGeometry = BenchGeometry(),
                 tol: float = MARGIN_TOL, theta0: float = THETA0) -> PitchMargin:
    """
    Least clearance (m) over the whole coil-in to the circle, bounded to ``tol`` (m).

    ``min_clearance_over`` (branch and bound with the certified step bound) gives a sample
    value v and a lower bound v - tol of the true least clearance, and goes on where the bound
    is <= 0 until the sign of a clearance closer to zero than ``tol`` is proven as well
    (``certain``: one pass instead of a margin and a yes/no check).  A continuous function of
    the pitch whose sign change is the minimal pitch (``search_pitch(method='illinois')``).

    Parameters
    ----------
    pitch, turnaround_radius, geometry, theta0
        As in ``pitch_feasibility``.
    tol : float
        Accuracy (m, > 0) of the least clearance.

    Returns
    -------
    PitchMargin
        value (m, <= 0 a contact), lower_bound <= the true least clearance <= value, where
        (time s, bench_a < bench_b), duration (s) and whether the sign is ``certain``.

    """
    pitch = positive('pitch', pitch)
    duration = coil_in_duration(pitch, turnaround_radius, theta0)
    scenario = coil_in(pitch=pitch, head_speed=1.0, geometry=geometry, theta0=theta0)
    if duration == 0.0:
        check = check_frame(scenario.state(np.array([0.0])).positions[:, 0], geometry)
        a, b = check.min_pair
        value = float(check.min_clearance)
        return PitchMargin(pitch, value, value, 0.0, int(a), int(b), 0.0)
    least = min_clearance_over(scenario, 0.0, duration, tol=tol, certify_sign=True)
    return PitchMargin(pitch, float(least.value), float(least.lower_bound), float(least.time),
                       int(least.bench_a), int(least.bench_b), duration, least.sign_proven)
