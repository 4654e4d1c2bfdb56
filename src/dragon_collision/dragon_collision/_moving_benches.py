"""
The benches of a scenario at sample times: rectangles and exact rigid velocities.

Handle k depends only on the handles in front of it, so a prefix of the chain (the first n
benches) is exact and costs only its own placement. Velocities come from the kinematics (handle
speeds along the tangents; bench omega = cross(link, dlink) / |link|^2). Times s, lengths m,
speeds m/s, omega rad/s.

On a motion that is not ``rate_bounded`` (a route of your own: its rates are no guide between
samples) the frames also carry the handles' arc lengths (``handle_s``) and each bench's travel
gain g = 1 + (hole_offset + width / 2) / link: over any interval, no point of a
bench moves further than g times the arc length its two handles travel (a point of the bench
is (1 - l) F + l R + b n with |l|, |1 - l| <= 1 + hole_offset / link and n = J (F - R) / link),
which is what the searches bound clearances with there (``_step_bound``).
"""

from dataclasses import dataclass
from typing import Optional

from dragon_kinematics.bench import BenchGeometry
import numpy as np

from .rectangles import bench_kinematics, bench_rectangles, Rectangles

__all__ = ['Frames', 'flat', 'sample_frames']


@dataclass(frozen=True)
class Frames:
    """Benches at T times: rectangles (T, B), centre velocity (T, B, 2), omega (T, B)."""

    times: np.ndarray
    rects: Rectangles
    v_center: np.ndarray
    omega: np.ndarray
    #: on a route: arc lengths of the handles (T, B + 1) m and the benches' travel gains (B,)
    handle_s: Optional[np.ndarray] = None
    travel_gain: Optional[np.ndarray] = None

    @property
    def point_speed(self):
        """Bound on the speed of any point of each bench, |v_c| + |omega| R, (T, B) m/s."""
        return np.hypot(self.v_center[..., 0], self.v_center[..., 1]) + np.abs(
            self.omega) * self.rects.radius


def _chain(scenario, times, n_links):
    """
    Positions and velocities (T, n_links + 1, 2) of the first handles at ``times``, and s.

    The same computation as ``Scenario.state`` (placement on the route, exact handle speeds
    along the tangents), restricted to a prefix of the chain; the handles' arc lengths
    (T, n_links + 1) only where the searches bound by travel (not ``rate_bounded``).
    """
    placed, speeds = scenario.placement(times, n_links)
    handle_s = None if scenario.rate_bounded else placed.s.T
    return (np.moveaxis(placed.positions, 0, -2),
            np.moveaxis(speeds[..., None] * placed.tangents, 0, -2), handle_s)


def sample_frames(scenario, times, n_benches=None):
    """
    Evaluate the first ``n_benches`` benches (all by default) at ``times`` (T,) s.

    Raises ChainError where the chain cannot be placed.
    """
    n_all = scenario.geometry.n_benches
    n = n_all if n_benches is None else int(min(max(n_benches, 1), n_all))
    times = np.asarray(times, dtype=float)
    positions, velocities, handle_s = _chain(scenario, times, n)
    geometry = BenchGeometry(scenario.geometry.head_length, scenario.geometry.body_length,
                             scenario.geometry.width, scenario.geometry.hole_offset, n)
    v_center, omega = bench_kinematics(positions, velocities)
    gain = None
    if handle_s is not None:
        gain = 1.0 + (geometry.hole_offset + 0.5 * geometry.width) / geometry.link_lengths()
    return Frames(times, bench_rectangles(positions, geometry), v_center, omega, handle_s, gain)


def flat(frames):
    """
    Per (frame, bench) components as 1-D arrays, indexed by frame * B + bench (cached).

    Keys: cx, cy centre; ux, uy axis; hl, hw half length and width; vx, vy centre velocity;
    om omega; sp point-speed bound; n = B; on a route also sf, sr the arc lengths of the front
    and rear handle and g the travel gain.
    """
    r = frames.rects
    cached = getattr(frames, '_flat_cache', None)
    if cached is None:
        cached = {
            'cx': r.center[..., 0].ravel(), 'cy': r.center[..., 1].ravel(),
            'ux': r.axis[..., 0].ravel(), 'uy': r.axis[..., 1].ravel(),
            'hl': r.half_length.ravel(), 'hw': r.half_width.ravel(),
            'vx': frames.v_center[..., 0].ravel(), 'vy': frames.v_center[..., 1].ravel(),
            'om': frames.omega.ravel(), 'sp': frames.point_speed.ravel(),
            'n': r.center.shape[-2]}
        if frames.handle_s is not None:
            cached['sf'] = frames.handle_s[:, :-1].ravel()
            cached['sr'] = frames.handle_s[:, 1:].ravel()
            cached['g'] = np.tile(frames.travel_gain, frames.handle_s.shape[0])
        object.__setattr__(frames, '_flat_cache', cached)
    return cached
