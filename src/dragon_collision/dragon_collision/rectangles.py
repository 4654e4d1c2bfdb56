"""
Bench rectangles from handle positions.

Bench k is the rigid board between handle k (front) and handle k + 1 (rear).  Its holes sit
``hole_offset`` from each end, so the rectangle is centred on the midpoint of the two handles,
its long axis points from handle k to handle k + 1, and it reaches ``hole_offset`` beyond each
handle: the full length is the bench length (3.41 m head, 2.20 m others), the width 0.30 m.
All lengths are metres in the world frame of the handle positions.
"""

from dataclasses import dataclass

import numpy as np

__all__ = ['bench_rectangles']

# Corner order, counter-clockwise in the bench frame (long axis u, normal v = u rotated +90 deg).
_CORNER_SIGNS = np.array([[1.0, 1.0], [-1.0, 1.0], [-1.0, -1.0], [1.0, -1.0]])


@dataclass(frozen=True)
class Rectangles:
    """
    Oriented rectangles, vectorised over any leading shape ``S``.

    center: (*S, 2) m; axis: (*S, 2) unit long axis; half_length, half_width: (*S,) m.

    A 4 m x 2 m rectangle about the origin along x: corners (+-2, +-1), counter-clockwise
    from (2, 1), and a bounding circle of radius sqrt(2^2 + 1^2) = sqrt 5.

    >>> rect = Rectangles(center=np.zeros((1, 2)), axis=np.array([[1.0, 0.0]]),
    ...                   half_length=np.array([2.0]), half_width=np.array([1.0]))
    >>> rect.corners()[0]
    array([[ 2.,  1.],
           [-2.,  1.],
           [-2., -1.],
           [ 2., -1.]])
    >>> bool(rect.radius[0] == np.sqrt(5.0))
    True
    """

    center: np.ndarray
    axis: np.ndarray
    half_length: np.ndarray
    half_width: np.ndarray

    @property
    def normal(self):
        """Return the unit short axis (long axis turned +90 degrees), (*S, 2)."""
        return np.stack([-self.axis[..., 1], self.axis[..., 0]], axis=-1)

    @property
    def radius(self):
        """Return the bounding-circle radius about the centre (half diagonal), (*S,) m."""
        return np.hypot(self.half_length, self.half_width)

    def corners(self):
        """Return the corners counter-clockwise, (*S, 4, 2) m."""
        ext_u = (self.half_length[..., None] * _CORNER_SIGNS[:, 0])[..., None]
        ext_v = (self.half_width[..., None] * _CORNER_SIGNS[:, 1])[..., None]
        return (self.center[..., None, :] + ext_u * self.axis[..., None, :]
                + ext_v * self.normal[..., None, :])

    def take(self, index):
        """Return the rectangles selected by a numpy index on the leading axes."""
        return Rectangles(self.center[index], self.axis[index], self.half_length[index],
                          self.half_width[index])


def _check_positions(positions, n_handles):
    positions = np.asarray(positions, dtype=float)
    if positions.ndim < 2 or positions.shape[-1] != 2:
        raise ValueError('positions must have shape (..., H, 2), got {}'.format(positions.shape))
    if positions.shape[-2] != n_handles:
        raise ValueError('positions hold {} handles, the geometry has {}'.format(
            positions.shape[-2], n_handles))
    if not np.all(np.isfinite(positions)):
        raise ValueError('positions contain NaN or inf')
    return positions


def bench_rectangles(positions, geometry):
    """
    Build the rectangle of every bench from handle positions.

    The head bench alone, handles 2.86 m apart along -x: centred half way, (-1.43, 0), half its
    3.41 m length and half its 0.30 m width, its long axis from front to rear handle.

    >>> from dragon_kinematics.bench import BenchGeometry
    >>> rects = bench_rectangles(np.array([[0.0, 0.0], [-2.86, 0.0]]), BenchGeometry(n_benches=1))
    >>> rects.center, rects.axis, rects.half_length, rects.half_width
    (array([[-1.43,  0.  ]]), array([[-1.,  0.]]), array([1.705]), array([0.15]))

    Parameters
    ----------
    positions : array_like, shape (..., H, 2)
        Handle positions (m), the handle axis second to last, H = ``geometry.n_handles``; for a
        ``ChainState`` with positions (H, T, 2) pass ``np.moveaxis(state.positions, 0, -2)``.
    geometry : dragon_kinematics.bench.BenchGeometry
        The benches' lengths and width.

    Returns
    -------
    Rectangles
        Leading shape (..., B), B = H - 1 benches: centres, unit long axes (front to rear
        handle), half lengths and half widths (m).

    Raises
    ------
    ValueError
        A wrong shape, NaN or inf, or two handles of one bench at the same point.

    """
    positions = _check_positions(positions, geometry.n_handles)
    front = positions[..., :-1, :]
    rear = positions[..., 1:, :]
    link = rear - front
    span = np.hypot(link[..., 0], link[..., 1])
    if np.any(span <= 0.0):
        raise ValueError('two handles of one bench coincide; the bench has no direction')
    axis = link / span[..., None]
    shape = span.shape
    half_length = np.broadcast_to(0.5 * np.asarray(geometry.bench_lengths(), dtype=float), shape)
    half_width = np.full(shape, 0.5 * geometry.width)
    return Rectangles(0.5 * (front + rear), axis, half_length, half_width)


def bench_kinematics(positions, velocities):
    """
    Rigid-body velocity of every bench from its two handles.

    positions, velocities: (..., H, 2) m and m/s.  Returns (center_velocity (..., B, 2) m/s,
    angular_rate (..., B) rad/s, counter-clockwise positive).  The bench centre is the handle
    midpoint, so its velocity is the mean of the handle velocities; the angular rate is
    cross(link, d link/dt) / |link|^2, exact for a rigid link.
    """
    positions = np.asarray(positions, dtype=float)
    velocities = np.asarray(velocities, dtype=float)
    if positions.shape != velocities.shape:
        raise ValueError('positions {} and velocities {} differ in shape'.format(
            positions.shape, velocities.shape))
    link = positions[..., 1:, :] - positions[..., :-1, :]
    dlink = velocities[..., 1:, :] - velocities[..., :-1, :]
    span2 = np.einsum('...i,...i->...', link, link)
    if np.any(span2 <= 0.0):
        raise ValueError('two handles of one bench coincide; the bench has no direction')
    omega = (link[..., 0] * dlink[..., 1] - link[..., 1] * dlink[..., 0]) / span2
    return 0.5 * (velocities[..., 1:, :] + velocities[..., :-1, :]), omega
