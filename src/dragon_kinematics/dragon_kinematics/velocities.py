"""
Exact speeds of the handles of a placed chain, from the rigidity of the links.

d/dt |P_k - P_{k+1}|^2 = 0 gives v_k (T_k . u) = v_{k+1} (T_{k+1} . u) with u = P_k - P_{k+1}
and T the unit path tangents, so v_{k+1} = v_k (T_k . u) / (T_{k+1} . u) from v_0 = the head
speed: a cumulative product, no finite differences. Speeds are signed along the tangent
(m/s); positions m.
"""

import numpy as np

from .errors import ChainError

__all__ = ['handle_speeds', 'speeds_and_links', 'speeds_from_placement']


def speeds_and_links(positions, tangents, head_speed):
    """
    Return (signed speeds (H, ...) m/s, link vectors u = P_k - P_{k+1} (H-1, ..., 2) m).

    positions, tangents (H, ..., 2): handles and their unit tangents; head_speed (m/s) scalar
    or of the shape ``...``. Raises ValueError for a non-finite head speed and ChainError when
    a link does not point forward at its rear handle (the speed is undefined there).
    """
    v0 = np.asarray(head_speed, dtype=float)
    if not np.isfinite(v0).all():
        raise ValueError('head_speed must be finite')
    u = positions[:-1] - positions[1:]
    ux, uy = u[..., 0], u[..., 1]
    front = tangents[:-1, ..., 0] * ux
    front += tangents[:-1, ..., 1] * uy
    back = tangents[1:, ..., 0] * ux
    back += tangents[1:, ..., 1] * uy
    if not (back > 0.0).all():
        raise ChainError('a link does not point forward along the path at its rear handle '
                         '(u . T <= 0): speed undefined')
    v = np.empty(positions.shape[:-1])
    v[0] = 1.0
    np.divide(front, back, out=front)
    np.cumprod(front, axis=0, out=v[1:])
    v *= v0
    return v, u


def speeds_from_placement(placement, head_speed) -> np.ndarray:
    """
    Signed handle speeds (m/s), (H, T), of a ``chain.ChainPlacement``.

    A chord of a circle makes equal angles with the tangents at its ends, so on a circle
    every handle moves at the head speed:

    >>> import math
    >>> from dragon_kinematics.chain import place_chain
    >>> from dragon_kinematics.paths import ArcPiece, PiecewisePath
    >>> arc = PiecewisePath([ArcPiece((0.0, 0.0), 4.0, 0.0, math.pi)])
    >>> speeds_from_placement(place_chain(arc, [10.0, 12.0], [2.0, 3.0]), 1.5).round(12)
    array([[1.5, 1.5],
           [1.5, 1.5],
           [1.5, 1.5]])
    """
    return speeds_and_links(placement.positions, placement.tangents, head_speed)[0]


def handle_speeds(path, s, head_speed) -> np.ndarray:
    """
    Signed speeds (m/s) of the handles along the path tangent, same shape as s ((H,) or (H, T)).

    s: arc lengths (m) of the handles on ``path`` (e.g. from ``chain.solve_chain``);
    head_speed: m/s, scalar or (T,).

    On a circle every handle moves at the head speed (a chord makes equal angles with the
    tangents at its ends):

    >>> import math
    >>> from dragon_kinematics.chain import solve_chain
    >>> from dragon_kinematics.paths import ArcPiece, PiecewisePath
    >>> circle = PiecewisePath([ArcPiece((0.0, 0.0), 5.0, 0.0, 2.0 * math.pi)])
    >>> handle_speeds(circle, solve_chain(circle, 20.0, [3.0, 3.0]), 2.0).round(12)
    array([2., 2., 2.])
    """
    s = np.asarray(s, dtype=float)
    if s.ndim not in (1, 2) or s.shape[0] < 2:
        raise ValueError('s must have shape (H,) or (H, T) with H >= 2')
    return speeds_and_links(path.position(s), path.tangent(s), head_speed)[0]
