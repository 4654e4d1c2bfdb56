"""
A path a client sends (SetPath, FirstContact, PathHeadSpeed, nav_msgs/Path), as a checked route.

A request carries a ``nav_msgs/Path`` (its poses' x, y are a polyline in the dragon's frame; the
orientations are not used) and ``dragon_msgs/PathPiece[]`` (lines, arcs, spirals), the pieces
being used when the path has no poses. ``route_from_request`` turns those fields into a
``Route`` or raises ValueError with the reason; ``followed_route`` also proves that the graph's
chain can follow it at a head speed (``followability.check_followable``) within a budget:
estimated up front from what drives the work (length, and where the path turns more than a
right angle within a link, the leap scan), and stopped at the budget's seconds if it runs
longer, so a refusal names the time and handle where the chain fails, or the budget.
Duck-typed over the message fields: no rclpy here.

>>> from types import SimpleNamespace as Msg
>>> def pose(x, y):
...     return Msg(pose=Msg(position=Msg(x=x, y=y, z=0.0)))
>>> path = Msg(poses=[pose(0.0, 0.0), pose(3.0, 0.0), pose(3.0, 4.0)])
>>> route_from_request(path, []).length
7.0
>>> route_from_request(Msg(poses=[pose(1.0, 1.0)]), [])
Traceback (most recent call last):
    ...
ValueError: path: a path needs at least two distinct points
"""

import numpy as np

from .chain import TURN_LIMIT
from .followability import check_followable
from .inputs import HEAD_SPEED, PATH_POSES
from .interrupt import deadline_after, Interrupted, stop_when
from .request_budget import check, Estimate, OverBudget, PLACEMENT_BYTES
from .route import Route

__all__ = ['followed_route', 'followability_estimate', 'route_from_request']

#: Placements of the leap scan and its bisections per head step and handle, on a path that turns
#: more than a right angle within a link: the scan samples four times finer than the
#: certificate, and zigzags of 50-200 legs of 1.4 m took 1.7-2.0 times 2 + 4 here.
LEAP_SCAN_PLACEMENTS = 10.0


def route_points(path):
    """
    Return the (N, 2) positions (m) of a ``nav_msgs/Path``-like object's poses.

    ``path`` may also be those positions already, an (N, 2) array (read from the message's
    bytes: ``dragon_ros.cdr.decode_path_points``). Raises ValueError for more than
    ``PATH_POSES.high`` poses or a pose without a position.
    """
    poses = _poses(path)
    if len(poses) > PATH_POSES.high:
        raise ValueError('at most %d poses, got %d' % (PATH_POSES.high, len(poses)))
    if isinstance(poses, np.ndarray):
        return poses.reshape(-1, 2).astype(float)
    try:
        return np.array([(p.pose.position.x, p.pose.position.y) for p in poses], dtype=float)
    except (AttributeError, TypeError, ValueError):
        raise ValueError('every pose needs a position (x, y)') from None


def _poses(path):
    """Return the poses of a ``nav_msgs/Path``-like object, or ``path`` if it is an array."""
    return path if isinstance(path, np.ndarray) else path.poses


def route_from_request(path, pieces):
    """
    Return the Route of a request's ``path`` (nav_msgs/Path) or, when it has no poses, ``pieces``.

    Parameters
    ----------
    path : nav_msgs/Path or alike, or ndarray
        ``path.poses[i].pose.position.x, .y`` in m, or those positions as an (N, 2) array.
    pieces : sequence of dragon_msgs/PathPiece or alike
        Used when ``path`` has no poses.

    Returns
    -------
    dragon_kinematics.route.Route

    Raises
    ------
    ValueError
        'path: ...' or 'pieces: ...' with the reason (too few distinct points, NaN or
        infinite coordinates, a bad piece, too long), or neither given.

    Examples
    --------
    >>> from types import SimpleNamespace as Msg
    >>> line = Msg(kind=0, start=Msg(x=0.0, y=0.0), end=Msg(x=0.0, y=5.0))
    >>> route_from_request(Msg(poses=[]), [line]).end.tolist()
    [0.0, 5.0]

    """
    if len(_poses(path)):
        try:
            return Route.from_points(route_points(path))
        except ValueError as error:
            raise ValueError('path: %s' % error) from None
    if not len(pieces):
        raise ValueError('give the path as poses (path) or as pieces (pieces): both are empty')
    try:
        return Route.from_pieces(pieces)
    except ValueError as error:
        raise ValueError('pieces: %s' % error) from None


def followability_estimate(route, geometry):
    """
    Estimate the work of ``check_followable`` on ``route`` (``request_budget.Estimate``).

    The certificate places every handle once per head step of a quarter of the shortest link,
    twice (the certificate and its spare), in chunks of 256 head positions; where the path
    turns by more than a right angle within the longest link, the leap scan adds
    ``LEAP_SCAN_PLACEMENTS`` per step and handle.

    Parameters
    ----------
    route : dragon_kinematics.route.Route
        The route to be checked.
    geometry : dragon_kinematics.bench.BenchGeometry
        The chain's benches.

    Returns
    -------
    dragon_kinematics.request_budget.Estimate

    """
    links = geometry.link_lengths()
    step = float(links.min()) / 4.0
    steps = route.length / step + 1.0
    handles = links.size + 1.0
    per_step = 2.0
    if _turns_within(route, float(links.max()), step) > TURN_LIMIT:
        per_step += LEAP_SCAN_PLACEMENTS
    # Memory: one chunk of 257 head positions of every handle, with four arrays' worth of
    # working copies.
    return Estimate(per_step * steps * handles, 257.0 * handles * PLACEMENT_BYTES * 4.0,
                    'a %.6g m path, %d head positions x %d handles%s'
                    % (route.length, steps, handles,
                       ', with the leap scan' if per_step > 2.0 else ''),
                    'send a shorter or smoother path, or a shorter chain (n_benches)')


def _turns_within(route, window, step):
    """Return the most the tangent turns (rad) over ``window`` m of ``route`` (a ``step`` grid)."""
    s = np.linspace(0.0, route.length, int(np.ceil(route.length / step)) + 1)
    tv = route.turning(s)
    w = min(int(np.ceil(window / step)) + 1, s.size - 1)
    return float(np.max(tv[w:] - tv[:-w])) if w > 0 else 0.0


def followed_route(path, pieces, head_speed, dragon, budget, name):
    """
    Return (route, head speed m/s) of a request, proved followable by ``dragon``'s chain.

    >>> from types import SimpleNamespace as Msg
    >>> from dragon_kinematics.dragon import Dragon
    >>> from dragon_kinematics.request_budget import Budget
    >>> def pose(x, y):
    ...     return Msg(pose=Msg(position=Msg(x=x, y=y, z=0.0)))
    >>> line = Msg(poses=[pose(0.0, 0.0), pose(50.0, 0.0)])
    >>> route, v = followed_route(line, [], 0.0, Dragon(), Budget(10.0, 2 ** 30, 1e6), 'demo')
    >>> route.length, v
    (50.0, 1.0)

    Parameters
    ----------
    path, pieces
        The request's path and pieces, as ``route_from_request``.
    head_speed : float
        Head speed (m/s); 0 means the dragon's.
    dragon : dragon_kinematics.dragon.Dragon
        The graph's dragon: its chain and default head speed.
    budget : dragon_kinematics.request_budget.Budget
        What the proof may use.
    name : str
        The request, named in a refusal.

    Returns
    -------
    route : dragon_kinematics.route.Route
    head_speed : float
        m/s.

    Raises
    ------
    ValueError
        A refusal: a bad path or head speed, more work than ``budget`` or a check stopped at
        its time (``request_budget.OverBudget``), or a turn the chain cannot follow
        ('at t = X s handle k: ...', a ChainError).

    """
    head_speed = HEAD_SPEED.or_default(head_speed, dragon.head_speed, label='head_speed')
    route = route_from_request(path, pieces)
    estimate = followability_estimate(route, dragon.geometry)
    check(name, estimate, budget)
    with stop_when(deadline_after(budget.seconds), budget.seconds_source) as scope:
        try:
            check_followable(route, dragon.geometry.link_lengths(), head_speed)
        except Interrupted as stop:
            if stop.scope is not scope:
                raise
            raise OverBudget(
                '%s: the followability check (%s) was stopped at the budget, %.3g s (%s), '
                'before it could tell whether the chain follows the path: %s'
                % (name, estimate.what, budget.seconds, budget.seconds_source,
                   estimate.hint)) from None
    return route, head_speed
