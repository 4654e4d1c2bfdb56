"""
A turnaround design's whole motion: its window, its feasibility, the verdict kept.

A plan found over the fitness window (``turnaround_design``) is checked over the whole
motion, from -100 s until 10 s after the tail has left the arcs: the chain must move
continuously (sampled, ``chain_jump``) and no two non-adjacent benches may touch (certified,
``earliest_contact``). The verdict is kept in a ``DesignCache``. Times s at 1 m/s.
"""

from typing import Optional

from dragon_collision.contact_search import earliest_contact
from dragon_kinematics import contest
from dragon_kinematics.bench import BenchGeometry
from dragon_kinematics.chain import ChainError
from dragon_kinematics.interrupt import Interrupted, stop_when
import numpy as np

from .design_cache import DesignCache
from .turnaround_design import chain_jump, design_scenario, FITNESS_WINDOW, infeasibility
from .turnaround_design import JUMP_TOL

__all__ = ['check_design', 'design_feasible']


def whole_motion_window(pitch: float, shape, geometry: BenchGeometry = BenchGeometry()):
    """
    Time window (s, head speed 1 m/s) of the whole turnaround motion of ``shape``.

    From -100 s (the contest window's start: before it every bench is on the coil-in
    spiral) until 10 s after the tail rear handle has left the arcs (then every bench is on
    the coil-out spiral). The tail's exit is found on the chain itself: the arc length behind
    the head is at least the sum of the links (arc >= chord), so we start there and step on
    until the tail's s passes the arcs' end.
    """
    scenario = design_scenario(pitch, shape, geometry)
    end = float(scenario.turnaround.total_length)
    t = float(np.sum(geometry.link_lengths())) + end
    for _ in range(100):
        tail = float(scenario.state(np.array([t])).s[-1, 0])
        if tail >= end:
            break
        t += end - tail + 0.1
    return (contest.TURNAROUND_WINDOW_S[0], t + 10.0)


def design_feasible(pitch: float, shape, window: tuple = FITNESS_WINDOW,
                    geometry: BenchGeometry = BenchGeometry(),
                    contact_free: Optional[tuple] = None) -> bool:
    """
    Decide whether the chain moves continuously over ``window`` with no non-adjacent contact.

    The contact part is certified (``earliest_contact``); continuity is sampled
    (``chain_jump``).

    Parameters
    ----------
    pitch : float
        Spiral pitch (m).
    shape : dragon_kinematics.turnaround_shape.TurnaroundShape
        The design.
    window : tuple of float
        (t_start, t_end), s at 1 m/s (t = 0: the head enters the arcs).
    geometry : BenchGeometry
        The benches.
    contact_free : tuple of float, optional
        A sub-window (s) already certified free of contacts
        (``DesignEvaluation.clearance_proven``), whose contact search is not repeated.

    Returns
    -------
    bool
        Feasible; False too where the chain cannot be placed.

    """
    try:
        scenario = design_scenario(pitch, shape, geometry)
        if chain_jump(scenario, window)[0] > JUMP_TOL:
            return False
        return all(earliest_contact(scenario, t0, t1) is None
                   for t0, t1 in _outside(window, contact_free))
    except ChainError:
        return False


def _outside(window, inner):
    """Return the parts of ``window`` (s) outside ``inner`` (None: nothing left out), in order."""
    if inner is None:
        return [tuple(window)]
    parts = [(window[0], min(window[1], inner[0])), (max(window[0], inner[1]), window[1])]
    return [(t0, t1) for t0, t1 in parts if t1 > t0]


def verified(pitch, design, window, geometry, verify, verify_stop, cache):
    """
    (collision_free, checked_window, verified) of a design over the whole motion.

    Without ``verify`` (or for a design already ruled out) the fitness window's verdict; a
    ``verify_stop`` that fires during the check leaves that verdict, ``verified`` False. The
    fitness window is searched for contacts again only when its evaluation did not prove it
    free of them. ``cache``: the DesignCache that keeps the verdict.
    """
    free = not infeasibility(design) and design.min_clearance > 0.0
    if not (verify and free):
        return free, window, True
    key = (float(pitch), design.shape, tuple(window), geometry, design.clearance_proven)
    with stop_when(verify_stop, 'verify_stop') as scope:
        try:
            return cache.motion(key, lambda: _whole_motion(pitch, design, window,
                                                           geometry)) + (True,)
        except Interrupted as error:
            if scope is None or error.scope is not scope:
                raise
            return free, window, False


def _whole_motion(pitch, design, window, geometry):
    """Return (collision_free, checked window) of ``design`` over the whole motion."""
    checked = whole_motion_window(pitch, design.shape, geometry)
    checked = (min(checked[0], window[0]), max(checked[1], window[1]))
    return design_feasible(pitch, design.shape, checked, geometry,
                           window if design.clearance_proven else None), checked


def check_design(pitch, shape, geometry, designs=None):
    """
    Evaluate a design and check its whole motion as ``plan_turnaround`` does.

    >>> from dragon_kinematics.bench import BenchGeometry
    >>> from dragon_kinematics.turnaround_shape import TurnaroundShape
    >>> design, free, checked = check_design(1.7, TurnaroundShape(4.5, (2.0,)), BenchGeometry())
    >>> design.penalty, free, checked[0]
    (0.0, True, -100.0)

    Parameters
    ----------
    pitch : float
        Spiral pitch (m).
    shape : dragon_kinematics.turnaround_shape.TurnaroundShape
        The design.
    geometry : BenchGeometry
        The benches.
    designs : DesignCache, optional
        Keeps the evaluation and the verdict, so a request for this design then answers
        from them (the planner node's start-up plan).

    Returns
    -------
    design : DesignEvaluation
        Over the fitness window.
    collision_free : bool
        Over the whole motion.
    checked : tuple of float
        The window checked (s).

    """
    designs = DesignCache() if designs is None else designs
    design = designs.evaluate(pitch, shape, geometry=geometry, circle=shape.entry_radius)
    return (design,) + verified(pitch, design, FITNESS_WINDOW, geometry, True, None,
                                designs)[:2]
