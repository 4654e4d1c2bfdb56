"""
The largest speed ratio of any handle over a window of head travel: a grid, then refinement.

With the head at travel tau (m) from t = 0 moving at unit speed, handle k moves at rho_k(tau)
(exact, from the rigid links). ``window_max`` finds max |rho_k| over the handles and a window
[lo, hi] of tau, which is what the maximum head speed needs (``head_speed``): a grid in head
travel gives candidate local maxima; every grid maximum within a Lipschitz band (twice the
largest grid slope times the step) of the best is refined, by decreasing bound, by bounded
Brent maximisation over its two neighbouring grid cells, which converges on smooth maxima and
on kinks alike (rho only kinks where a handle crosses a tangent joint); the window ends are
evaluated exactly. On a route with corners rho also jumps where a handle crosses one, and the
supremum is often a one-sided limit at such a jump, which Brent's method does not find: there
each candidate's cells are sampled 16 times more finely, the best sample refined by Brent
over its neighbours and by bisection towards a jump on either side (keeping the half whose
end is not lower), to 1e-11 m of head travel.

Memory: the grid is placed ``GRID_CHUNK`` times at a time and only its envelope (one float per
grid time) is kept; the refinement's placements are remembered for the next window of a fixed
point, which refines the same peaks. Every chunk and refinement step is a checkpoint
(``dragon_kinematics.interrupt``). Lengths m, speeds m/s.

On a circle every chord makes equal angles with the tangents at its ends, so once the whole
chain is on it (after 6.2 m of head travel here) every handle moves at the head's speed:

>>> from dragon_kinematics.bench import BenchGeometry
>>> from dragon_kinematics.route import ArcSpec, Route
>>> from dragon_kinematics.scenarios import route_scenario
>>> circle = Route.from_pieces([ArcSpec((0.0, 0.0), 5.0, 0.0, 2.0 * math.pi)])
>>> field = RatioField(route_scenario(circle, 1.0, BenchGeometry(n_benches=3)))
>>> taus = np.linspace(0.0, 12.0, 25)
>>> value, tau, ratios = window_max(field, taus, field.envelope(taus), 8.0, 10.0, 0.5)
>>> round(value, 12), ratios.round(12).tolist()
(1.0, [1.0, 1.0, 1.0, 1.0])
"""

import math

from dragon_kinematics.interrupt import checkpoint
from dragon_kinematics.roots import bounded_minimum
import numpy as np

__all__ = []

#: Grid times placed at once (all handles): bounds the working memory (module docstring).
GRID_CHUNK = 512


def chunked_envelope(grid, taus):
    """Return max_k of ``grid(taus)`` (H, T) over the handles, GRID_CHUNK of taus at a time."""
    m = np.empty(taus.size)
    for i in range(0, taus.size, GRID_CHUNK):
        checkpoint()
        m[i:i + GRID_CHUNK] = grid(taus[i:i + GRID_CHUNK]).max(axis=0)
    return m


class RatioField:
    """|rho_k(tau)| at unit head speed, tau = head travel (m) from t = 0 of ``scenario``."""

    def __init__(self, scenario):
        self.scenario = scenario
        self.n_all = scenario.geometry.n_benches + 1
        # The fixed point searches overlapping windows: a peak refined for one window is
        # refined the same way for the next, so its placements are remembered.
        self._frames, self._cells = {}, {}

    def grid(self, taus):
        """Return |rho| (H, T) on the unit-speed times taus (T,)."""
        return np.abs(self.scenario.placement(taus)[1])

    def envelope(self, taus):
        """Return max_k |rho_k| (T,) on taus (T,), placed GRID_CHUNK times at a time."""
        return chunked_envelope(self.grid, taus)

    def frame(self, tau, n_handles):
        """Return |rho| (n_handles,) of the first n_handles handles at one tau (remembered)."""
        key = (float(tau), int(n_handles))
        if key not in self._frames:
            speeds = self.scenario.placement(np.array([key[0]]), n_handles - 1)[1]
            self._frames[key] = np.abs(speeds[:, 0])
        return self._frames[key]

    def cell_max(self, taus, start, stop):
        """Return max over taus[start:stop] of each rho_k (H,), remembered per (start, stop)."""
        if (start, stop) not in self._cells:
            self._cells[start, stop] = self.grid(taus[start:stop]).max(axis=1)
        return self._cells[start, stop]


class _Best:
    """The largest ratio seen so far: (value, tau, ratios of all handles there)."""

    def __init__(self, field):
        self.field, self.value, self.tau, self.ratios = field, -math.inf, None, None

    def consider(self, tau, n_handles=None):
        """Evaluate the first n_handles (all) at tau; keep it if best; return its max."""
        r = self.field.frame(tau, n_handles or self.field.n_all)
        if r.max() > self.value:
            r_all = r if r.size == self.field.n_all else self.field.frame(tau, self.field.n_all)
            self.value, self.tau, self.ratios = float(r.max()), float(tau), r_all
        return float(r.max())


def _towards_jump(best, lo, hi, keep_lo, n_handles, iterations=48):
    """Bisect [lo, hi] towards a jump, keeping the end ``keep_lo`` (True: lo) not lower."""
    v_keep = best.consider(lo if keep_lo else hi, n_handles)
    for _ in range(iterations):
        if hi - lo <= 1e-11:
            break
        mid = 0.5 * (lo + hi)
        v = best.consider(mid, n_handles)
        if v >= v_keep:
            v_keep = v
            lo, hi = (mid, hi) if keep_lo else (lo, mid)
        else:
            lo, hi = (lo, mid) if keep_lo else (mid, hi)


def _refine(best, tau, a, b, n_handles, jumps):
    """Refine the largest ratio near the grid peak tau on [a, b] (module docstring)."""
    best.consider(tau)
    if jumps:
        xs = np.linspace(a, b, 17)
        j = int(np.argmax(best.field.grid(xs)[:n_handles].max(axis=0)))
        tau, a, b = xs[j], xs[max(j - 1, 0)], xs[min(j + 1, xs.size - 1)]
        best.consider(tau)
    if b > a:
        x, _ = bounded_minimum(lambda x: -best.field.frame(x, n_handles).max(), a, b,
                               xatol=1e-11, max_iter=200)
        best.consider(x, n_handles)
    if jumps:
        if b > tau:
            _towards_jump(best, tau, b, True, n_handles)
        if tau > a:
            _towards_jump(best, a, tau, False, n_handles)


def window_max(field, taus, envelope, lo, hi, step):
    """
    Max of |rho| over handles and tau in [lo, hi] (m): (value, tau, ratios at tau).

    ``field``: a ``RatioField``; taus (N,) the candidate grid (m, spacing ``step``) and
    ``envelope`` (N,) max_k |rho_k| on it (NaN where not needed). The grid's peaks are refined
    by branch and bound (module docstring), with the jump search where the route has corners.
    """
    jumps = field.scenario.route.has_corners
    inside = np.flatnonzero((taus >= lo) & (taus <= hi))
    best = _Best(field)
    best.consider(lo)
    best.consider(hi)
    if inside.size == 0:
        return best.value, best.tau, best.ratios
    m = envelope[inside]
    # Local slope of the envelope around each grid point (cells i-2 .. i+2), doubled for
    # safety: the envelope inside the two cells next to grid point i stays below m_i + bound_i.
    cell = np.abs(np.diff(m, prepend=m[0], append=m[-1])) / step
    local = np.max(np.stack([np.roll(cell, j) for j in (-2, -1, 0, 1, 2)]), axis=0)
    bound = 2.0 * local * step
    left = np.concatenate(([-math.inf], m[:-1]))
    right = np.concatenate((m[1:], [-math.inf]))
    peaks = np.flatnonzero((m >= left) & (m >= right))
    # Branch and bound: refine peaks by decreasing upper bound until none can beat the best.
    for p in peaks[np.argsort(-(m[peaks] + bound[peaks]), kind='stable')]:
        if m[p] + bound[p] <= best.value * (1.0 + 1e-12):
            break
        checkpoint()
        i = inside[p]
        near = np.flatnonzero(field.cell_max(taus, max(i - 1, 0), min(i + 2, taus.size))
                              >= m[p] - bound[p])
        n_handles = max(int(near.max()) + 1, 2)
        _refine(best, taus[i], max(taus[i] - step, lo), min(taus[i] + step, hi), n_handles,
                jumps)
    return best.value, best.tau, best.ratios
