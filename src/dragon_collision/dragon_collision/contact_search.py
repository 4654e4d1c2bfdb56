"""
Contact search in time: the earliest contact and the least clearance of a moving dragon.

The quantity searched is the signed clearance c_ab(t) of every non-adjacent bench pair (see
``sat``): continuous in t, positive apart, zero touching, minus the depth overlapping.  The
earliest contact is the first t with min_ab c_ab(t) <= 0.

Why no earlier, shorter contact can be skipped.  At closest points p* of A and q* of B, with
unit normal n = (q* - p*) / c, the clearance changes at the relative speed of those points
along n: dc/dt = n . (v_B(q*) - v_A(p*)).  Writing v_B(q*) = v_B(p*) + omega_B J (q* - p*)
(B's rigid field carried to p*) and noting n . J n = 0,

    dc/dt = -n . w(p*),  w(x) = v_A(x) - v_B(x) (both rigid velocity fields),

and symmetrically dc/dt = -n . w(q*).  w is affine in x, so |w| is largest at a corner:
|dc/dt| <= min(delta_A, delta_B) with delta_A = max over A's corners of |w|; it is also below
the sum of the two benches' largest point speeds, |v_c| + |omega| R.  The depth of an overlap
obeys the same bound (its closest boundary points obey the same identity).  Velocities are
exact (handle velocities from the kinematics, omega = cross(link, dlink) / |link|^2).  With
alpha the bound over a step of length h and c0, c1 the sampled clearances at its ends,

    min c >= (c0 + c1 - alpha h) / 2,

and a step where that is positive holds no contact, however short.  Lower bounds of c0 and c1
serve as well (the bound grows with them): the searches sample the SAT gap, which is cheap,
has the sign of c and equals it when overlapping.  Steps that cannot be cleared this way are
halved (vectorised over all of them at once) until they clear, or until the clearance is
<= 0 at a sample, which brackets the sign change; a bracketed root finder
(``dragon_kinematics.roots``, not scipy.optimize: its import costs more than the search) then
refines the earliest bracket to ``time_tol``.  A near miss of a fraction of a millimetre only
makes the halving go deeper around it; it cannot hide a contact and cannot be taken for one.

Bounds over a step.  The rates are exact at the samples; between them we take the sup of a
rate r as KAPPA * max(r0, r1) + 2 |r1 - r0| + 1 mm/s (KAPPA = 2).  That is the one
modelling assumption: the motion is smooth on the step scale.  Coarse steps are 2 m of head
travel; on the contest motions sampled 100 times finer the clearance rates stay below 0.49
(coil-in) and 0.56 (turnaround, whose arc joints are the worst case) of their step bounds,
while the instantaneous bound min(delta_A, delta_B) is reached to 0.999 (the tests check
both).  Pairs are restricted with the same kind of bound: over a step a bench stays
within a circle about the midpoint of its centre's chord (``_step_pairs``), so pairs whose
circles are apart cannot meet in that step and are cleared without being looked at (one k-d
tree for a whole batch of steps).

Later configurations repeat earlier ones (``dragon_kinematics.repeats``): past
``repeat_time`` (about one link of travel into the window) every configuration of a pair
behind bench 1 already occurred, no later, either before that moment or in a pair of bench 0
or bench 1.  The searches therefore check all pairs up to ``repeat_time`` and only the pairs
of benches 0 and 1 after it: the same earliest contact and the same least clearance, at a
small fraction of the pairs.
"""

import dataclasses
from dataclasses import dataclass, field
import functools
import math

from dragon_kinematics import contest
from dragon_kinematics.bench import BenchGeometry
from dragon_kinematics.chain import ChainError, place_chain
from dragon_kinematics.repeats import repeat_time
from dragon_kinematics.roots import bracketed_root
from dragon_kinematics.scenarios import coil_in
from dragon_kinematics.velocities import speeds_from_placement
import numpy as np
from scipy.spatial import cKDTree

from .broad_phase import candidate_pairs
from .frame_check import check_rectangles
from .rectangles import bench_kinematics, bench_rectangles, Rectangles
from .sat import signed_clearance

KAPPA = 2.0
# Added to every rate bound over a step (m/s): benches turning rigidly together on one arc
# have relative speeds of round-off size at both ends of a step, and a factor alone would
# trust those down to zero.
_RATE_FLOOR = 1e-3
# Coarse step, and the span of one batch of the coarse pass, in metres of head travel (short
# batches stop soon after a contact, before the harder placements near the spiral centre).
_COARSE_TRAVEL = 2.0
_CHUNK_TRAVEL = 16.0
# Brackets are narrowed by halving to this width (s) before the root finder takes over.
_BRACKET_WIDTH = 1e-3
# A step that still cannot be cleared at this width (s) is a grazing contact (c reaches 0).
_MIN_WIDTH = 1e-9


@dataclass(frozen=True)
class _Frames:
    """Benches at T times: rectangles (T, B), centre velocity (T, B, 2), omega (T, B)."""

    times: np.ndarray
    rects: Rectangles
    v_center: np.ndarray
    omega: np.ndarray

    @property
    def point_speed(self):
        """Bound on the speed of any point of each bench, |v_c| + |omega| R, (T, B) m/s."""
        return np.hypot(self.v_center[..., 0], self.v_center[..., 1]) + np.abs(
            self.omega) * self.rects.radius


def _chain(scenario, times, n_links):
    """
    Positions and velocities (T, n_links + 1, 2) of the first handles at ``times``.

    The same computation as ``Scenario.state`` (placement on the path, exact handle speeds
    along the tangents), restricted to a prefix of the chain.
    """
    links = scenario.geometry.link_lengths()[:n_links]
    placed = place_chain(scenario.path, scenario.head_s(times), links)
    speeds = speeds_from_placement(placed, scenario.head_speed)
    return (np.moveaxis(placed.positions, 0, -2),
            np.moveaxis(speeds[..., None] * placed.tangents, 0, -2))


def _frames(scenario, times, n_benches=None):
    """
    Evaluate the first ``n_benches`` benches (all by default) at ``times`` (T,).

    Handle k depends only on the handles in front of it, so a prefix of the chain is exact.
    """
    n_all = scenario.geometry.n_benches
    n = n_all if n_benches is None else int(min(max(n_benches, 1), n_all))
    times = np.asarray(times, dtype=float)
    positions, velocities = _chain(scenario, times, n)
    geometry = BenchGeometry(scenario.geometry.head_length, scenario.geometry.body_length,
                             scenario.geometry.width, scenario.geometry.hole_offset, n)
    v_center, omega = bench_kinematics(positions, velocities)
    return _Frames(times, bench_rectangles(positions, geometry), v_center, omega)


@dataclass(frozen=True)
class _PairValues:
    """Clearance and rate terms of pairs at one time each, all (N,)."""

    clearance: np.ndarray
    delta_a: np.ndarray
    delta_b: np.ndarray
    omega_a: np.ndarray
    omega_b: np.ndarray
    speed: np.ndarray

    def take(self, index):
        return _PairValues(*(getattr(self, f)[index] for f in self.__dataclass_fields__))


def _flat(frames):
    """Per (frame, bench) components as 1-D arrays, indexed by frame * B + bench."""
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
        object.__setattr__(frames, '_flat_cache', cached)
    return cached


def _pair_values(frames, frame, first, second, exact=False):
    """
    SAT gap (a lower bound of the clearance, same sign) and rate bounds of pairs at frames.

    frame, first, second: (N,) indices.  Everything is in closed form on components: the gap
    of the four axes, and delta_A = max over A's corners of |w|, with w the relative velocity
    field (module docstring): w(x) = w0 + (omega_A - omega_B) J (x - c_A), w0 = w(c_A), whose
    largest norm over the corners is sqrt(|w0|^2 + dw^2 R^2 + 2 |dw| (l |w0.v| + h |w0.u|)).
    With ``exact`` the clearance field is the exact signed clearance instead of the gap.
    """
    f = _flat(frames)
    ia = frame * f['n'] + first
    ib = frame * f['n'] + second
    cxa, cya, uxa, uya = f['cx'][ia], f['cy'][ia], f['ux'][ia], f['uy'][ia]
    cxb, cyb, uxb, uyb = f['cx'][ib], f['cy'][ib], f['ux'][ib], f['uy'][ib]
    la, wa, lb, wb = f['hl'][ia], f['hw'][ia], f['hl'][ib], f['hw'][ib]
    dx, dy = cxb - cxa, cyb - cya
    cos_ab = np.abs(uxa * uxb + uya * uyb)
    sin_ab = np.abs(uxa * uyb - uya * uxb)
    gap = np.abs(dx * uxa + dy * uya) - la - lb * cos_ab - wb * sin_ab
    gap = np.maximum(gap, np.abs(dy * uxa - dx * uya) - wa - lb * sin_ab - wb * cos_ab)
    gap = np.maximum(gap, np.abs(dx * uxb + dy * uyb) - lb - la * cos_ab - wa * sin_ab)
    gap = np.maximum(gap, np.abs(dy * uxb - dx * uyb) - wb - la * sin_ab - wa * cos_ab)
    oma, omb = f['om'][ia], f['om'][ib]
    dvx, dvy = f['vx'][ia] - f['vx'][ib], f['vy'][ia] - f['vy'][ib]
    dw = np.abs(oma - omb)

    def corner_max(w0x, w0y, ux, uy, half_l, half_w):
        along = np.abs(w0x * ux + w0y * uy)
        across = np.abs(w0y * ux - w0x * uy)
        sq = (w0x * w0x + w0y * w0y + dw * dw * (half_l * half_l + half_w * half_w)
              + 2.0 * dw * (half_l * across + half_w * along))
        return np.sqrt(sq)
    # w(c_A) = dv + omega_B J (c_B - c_A) and w(c_B) = dv + omega_A J (c_B - c_A).
    delta_a = corner_max(dvx - omb * dy, dvy + omb * dx, uxa, uya, la, wa)
    delta_b = corner_max(dvx - oma * dy, dvy + oma * dx, uxb, uyb, lb, wb)
    if exact:
        gap = signed_clearance(frames.rects.take((frame, first)),
                               frames.rects.take((frame, second)))
    return _PairValues(clearance=gap, delta_a=delta_a, delta_b=delta_b, omega_a=np.abs(oma),
                       omega_b=np.abs(omb), speed=f['sp'][ia] + f['sp'][ib])


def _sup(r0, r1):
    """Bound on a rate over a step from its values at the two ends (module docstring)."""
    return KAPPA * np.maximum(r0, r1) + 2.0 * np.abs(r1 - r0) + _RATE_FLOOR


def _step_lower_bound(v0: _PairValues, v1: _PairValues, h):
    """
    Lower bound (N,) m of each pair's clearance over its step of length h (N,) s.

    |dc/dt| <= alpha = min(sup delta_A, sup delta_B, sup point speeds) on the step (module
    docstring), so c >= max(c0 - alpha (t - t0), c1 - alpha (t1 - t)) >= (c0 + c1 - alpha h) / 2.
    Lower bounds of c0 and c1 give a lower bound as well.
    """
    alpha = np.minimum(np.minimum(_sup(v0.delta_a, v1.delta_a), _sup(v0.delta_b, v1.delta_b)),
                       _sup(v0.speed, v1.speed))
    c0, c1 = v0.clearance, v1.clearance
    # Never above a sampled value, whatever the rates say.
    return np.minimum(0.5 * (c0 + c1 - alpha * h), np.minimum(c0, c1))


@dataclass(frozen=True)
class _Steps:
    """Unresolved (pair, step) items: times t0 < t1 (N,), benches a < b, values at both ends."""

    t0: np.ndarray
    t1: np.ndarray
    a: np.ndarray
    b: np.ndarray
    v0: _PairValues
    v1: _PairValues

    def take(self, index):
        return _Steps(self.t0[index], self.t1[index], self.a[index], self.b[index],
                      self.v0.take(index), self.v1.take(index))

    @staticmethod
    def concat(parts):
        parts = [p for p in parts if len(p.t0)]
        if not parts:
            return None
        fields = _PairValues.__dataclass_fields__

        def cat(name):
            return np.concatenate([getattr(p, name) for p in parts])

        def cat_values(which):
            return _PairValues(*(np.concatenate([getattr(getattr(p, which), f) for p in parts])
                                 for f in fields))
        return _Steps(cat('t0'), cat('t1'), cat('a'), cat('b'), cat_values('v0'),
                      cat_values('v1'))


def _swept_circles(frames):
    """Circles (centre (T-1, B, 2), radius (T-1, B)) that hold each bench over each step."""
    h = np.diff(frames.times)[:, None]
    c0, c1 = frames.rects.center[:-1], frames.rects.center[1:]
    chord = (c1 - c0) / h[..., None]
    dev0 = np.hypot(*np.moveaxis(frames.v_center[:-1] - chord, -1, 0))
    dev1 = np.hypot(*np.moveaxis(frames.v_center[1:] - chord, -1, 0))
    grown = (frames.rects.radius[:-1] + 0.5 * np.hypot(*np.moveaxis(c1 - c0, -1, 0))
             + 0.5 * h * _sup(dev0, dev1))
    return 0.5 * (c0 + c1), grown


def _row_pairs(frames, reach, rows):
    """
    Broad phase of the pairs (first in ``rows``, second > first + 1) over every step.

    The same swept circles as ``_step_pairs``; a few rows against all benches need no tree.
    """
    centre, grown = _swept_circles(frames)
    n = grown.shape[1]
    parts = []
    for row in rows:
        if row + 2 >= n:
            continue
        d = centre[:, row + 2:] - centre[:, row:row + 1]
        gap = np.hypot(d[..., 0], d[..., 1]) - grown[:, row:row + 1] - grown[:, row + 2:]
        frame, other = np.nonzero(gap <= reach)
        parts.append((frame, np.full(frame.shape, row), other + row + 2))
    if not parts:
        empty = np.zeros(0, dtype=np.intp)
        return empty, empty, empty
    return tuple(np.concatenate(arrays).astype(np.intp) for arrays in zip(*parts))


def _step_pairs(frames, reach):
    """
    Broad phase of every step of a chunk at once: (frame, first, second) index arrays.

    Over step i a bench's centre runs from c_i to c_{i+1}; it strays from that chord by at
    most (h / 2) sup |v_c - (c_{i+1} - c_i) / h|, so the bench stays inside the circle about
    the chord midpoint of radius R + |c_{i+1} - c_i| / 2 + that deviation (its bounding circle
    turns with it).  Step i keeps the non-adjacent pairs whose such circles come within
    ``reach``.  All steps share one k-d tree: step i's midpoints are lifted to height
    i * spacing, far above any query radius, so pairs never mix steps.  The common radius
    (90th percentile) serves query_pairs; the few benches above it (the head bench) are
    queried on their own with query_ball_point.
    """
    n_steps = len(frames.times) - 1
    centre, grown = _swept_circles(frames)
    n = grown.shape[1]
    common = float(np.quantile(grown, 0.9))
    largest = float(grown.max())
    spacing = 4.0 * (largest + reach) + 1.0
    lift = np.repeat(np.arange(n_steps) * spacing, n)[:, None]
    centre = centre.reshape(-1, 2)
    points = np.hstack([centre, lift])
    tree = cKDTree(points)
    pairs = tree.query_pairs(2.0 * common + reach, output_type='ndarray')
    flat = grown.ravel()
    is_big = flat > common
    pairs = pairs[~(is_big[pairs[:, 0]] | is_big[pairs[:, 1]])]
    big = np.flatnonzero(is_big)
    if len(big):
        around = tree.query_ball_point(points[big], flat[big] + largest + reach)
        count = np.array([len(near) for near in around])
        owner = np.repeat(big, count)
        other = np.concatenate([np.asarray(near, dtype=np.intp) for near in around])
        keep = (other != owner) & (~is_big[other] | (owner < other))
        owner, other = owner[keep], other[keep]
        pairs = np.concatenate([pairs, np.stack([np.minimum(owner, other),
                                                 np.maximum(owner, other)], axis=1)])
    a, b = pairs[:, 0], pairs[:, 1]
    frame, first, second = a // n, a % n, b % n
    d = centre[b] - centre[a]
    gap = np.sqrt(d[:, 0] * d[:, 0] + d[:, 1] * d[:, 1]) - flat[a] - flat[b]
    keep = (gap <= reach) & (second - first > 1)
    return frame[keep].astype(np.intp), first[keep].astype(np.intp), second[keep].astype(np.intp)


def _coarse_steps(frames, level=0.0, rows=None):
    """
    Pair-steps of consecutive frames whose clearance may drop to ``level`` (m), as _Steps.

    ``_step_pairs`` (or ``_row_pairs`` for the pairs of ``rows`` only) keeps the pairs whose
    swept circles come within ``level``; the others stay above it.  Of those, pairs whose
    bounding-circle gap (a lower bound of the clearance, moving at most at the relative centre
    speed) stays above ``level`` are cleared; the rest are tested with the tight step bound on
    their SAT gaps.
    """
    times = frames.times
    if rows is None:
        frame, first, second = _step_pairs(frames, max(level, 0.0))
    else:
        frame, first, second = _row_pairs(frames, max(level, 0.0), rows)
    f = _flat(frames)
    rad = frames.rects.radius.ravel()
    h = times[frame + 1] - times[frame]

    def circle(k):
        ia, ib = k * f['n'] + first, k * f['n'] + second
        dx, dy = f['cx'][ib] - f['cx'][ia], f['cy'][ib] - f['cy'][ia]
        dvx, dvy = f['vx'][ib] - f['vx'][ia], f['vy'][ib] - f['vy'][ia]
        return (np.sqrt(dx * dx + dy * dy) - rad[ia] - rad[ib],
                np.sqrt(dvx * dvx + dvy * dvy))
    gap0, rel0 = circle(frame)
    gap1, rel1 = circle(frame + 1)
    low = np.minimum(0.5 * (gap0 + gap1 - _sup(rel0, rel1) * h), np.minimum(gap0, gap1))
    keep = low <= level
    frame, first, second = frame[keep], first[keep], second[keep]
    h = times[frame + 1] - times[frame]
    v0 = _pair_values(frames, frame, first, second)
    v1 = _pair_values(frames, frame + 1, first, second)
    steps = _Steps(times[frame], times[frame + 1], first, second, v0, v1)
    return steps.take(_step_lower_bound(v0, v1, h) <= level)


@dataclass(frozen=True)
class ContactEvent:
    """
    First contact found by ``earliest_contact``.

    time: s, to ``time_tol``; bench_a < bench_b: the pair; clearance_rate: d c / d t there
    (m/s, < 0 for a crossing contact; 0 when it started at t_start or grazes); grazing: the
    clearance only touched 0 without a sign change resolvable at 1e-9 s.  ``state`` is the
    ChainState at ``time`` (computed on first access).
    """

    time: float
    bench_a: int
    bench_b: int
    clearance_rate: float
    grazing: bool
    scenario: object = field(repr=False, compare=False)
    frames_evaluated: int = 0

    @functools.cached_property
    def state(self):
        """Return the ChainState of the whole chain at ``time``."""
        return self.scenario.state(np.array([self.time]))


def _check_window(scenario, t_start, t_end):
    for name, value in (('t_start', t_start), ('t_end', t_end)):
        if isinstance(value, bool) or not isinstance(value, (int, float, np.floating,
                                                             np.integer)):
            raise ValueError(f'{name} must be a number, got {value!r}')
        if not math.isfinite(value):
            raise ValueError(f'{name} must be finite, got {value!r}')
    if not t_end > t_start:
        raise ValueError(f'need t_start < t_end, got [{t_start}, {t_end}]')
    if scenario.geometry.n_benches < 3:
        raise ValueError('fewer than three benches: no non-adjacent pair can touch')
    return float(t_start), float(t_end)


def _pair_clearance(scenario, a, b):
    """Return c_ab(t) as a scalar function of time (for the root finder)."""
    def clearance(t):
        fr = _frames(scenario, np.array([t]), b + 1)
        zero = np.zeros(1, dtype=np.intp)
        return float(signed_clearance(fr.rects.take((zero, zero + a)),
                                      fr.rects.take((zero, zero + b)))[0])
    return clearance


def _split(steps, scenario, upper=None):
    """
    Halve every step: return (both halves as _Steps, number of new times, best sample).

    Mid values are SAT gaps (lower bounds).  With ``upper`` (m), mids whose gap is below it
    get their exact clearance, and the least of those is returned as (value, t, a, b), else
    None: only they can improve a best sample of ``upper``.
    """
    mid = 0.5 * (steps.t0 + steps.t1)
    unique, where = np.unique(mid, return_inverse=True)
    frames = _frames(scenario, unique, int(steps.b.max()) + 1)
    vm = _pair_values(frames, where, steps.a, steps.b)
    best = None
    if upper is not None:
        low = np.flatnonzero(vm.clearance < upper)
        if len(low):
            exact = signed_clearance(frames.rects.take((where[low], steps.a[low])),
                                     frames.rects.take((where[low], steps.b[low])))
            clearance = vm.clearance.copy()
            clearance[low] = exact
            vm = dataclasses.replace(vm, clearance=clearance)
            j = low[int(np.argmin(exact))]
            best = (float(clearance[j]), float(mid[j]), int(steps.a[j]), int(steps.b[j]))
    left = _Steps(steps.t0, mid, steps.a, steps.b, steps.v0, vm)
    right = _Steps(mid, steps.t1, steps.a, steps.b, vm, steps.v1)
    return _Steps.concat([left, right]), len(unique), best


def _coarse_chunks(scenario, t_start, t_end):
    """
    Yield _Frames of the coarse grid over [t_start, t_end] chronologically, a chunk at a time.

    Consecutive chunks share their boundary frame.  When the chain cannot be placed at some
    grid time the chunk is cut before it, yielded, and ChainError is raised after it.
    """
    step = _COARSE_TRAVEL / abs(scenario.head_speed)
    n_steps = max(1, int(math.ceil((t_end - t_start) / step)))
    grid = np.linspace(t_start, t_end, n_steps + 1)
    chunk = max(1, int(round(_CHUNK_TRAVEL / _COARSE_TRAVEL)))
    for lo in range(0, n_steps, chunk):
        times = grid[lo:min(lo + chunk, n_steps) + 1]
        try:
            yield _frames(scenario, times)
            continue
        except ChainError as error:
            failure = error
        good, bad = 0, len(times)          # largest placeable prefix, by bisection
        while bad - good > 1:
            mid = (good + bad) // 2
            try:
                _frames(scenario, times[:mid + 1])
                good = mid
            except ChainError:
                bad = mid
        if good >= 1:
            yield _frames(scenario, times[:good + 1])
        raise ChainError(f'the chain cannot be placed at t = {times[good + 1]:.6g} s '
                         f'(placeable up to {times[good]:.6g} s): {failure}')


def _phases(scenario, t_start, t_end, use_repeats):
    """Return [(start, end, rows)]: all pairs (rows None) to ``repeat_time``, then rows 0, 1."""
    if not use_repeats:
        return [(t_start, t_end, None)]
    t_repeat = repeat_time(scenario, t_start, t_end)
    if t_repeat >= t_end:
        return [(t_start, t_end, None)]
    return [(t_start, t_repeat, None), (t_repeat, t_end, (0, 1))]


def _phase_chunks(scenario, t_start, t_end, use_repeats):
    """Yield (_Frames, rows) of the coarse grid of every phase, chronologically."""
    for start, end, rows in _phases(scenario, t_start, t_end, use_repeats):
        for frames in _coarse_chunks(scenario, start, end):
            yield frames, rows


def earliest_contact(scenario, t_start, t_end, time_tol=1e-9, use_repeats=True):
    """
    Earliest time in [t_start, t_end] (s) at which two non-adjacent benches touch or overlap.

    Works for any ``Scenario`` (coil-in, turnaround...).  Returns a ``ContactEvent`` or None
    when the window is contact-free; a contact already present at t_start is reported at
    t_start.  The search cannot skip a contact, however brief (module docstring).  With
    ``use_repeats`` (default) only benches 0 and 1 are followed past ``repeat_time``; False
    checks every pair over the whole window (the reference the tests compare with).  Raises
    ValueError for a bad window and ChainError when the chain cannot be placed somewhere in
    the window before any contact.
    """
    t_start, t_end = _check_window(scenario, t_start, t_end)
    if not (math.isfinite(time_tol) and time_tol > 0.0):
        raise ValueError(f'time_tol must be finite and positive, got {time_tol!r}')
    evaluated = 0
    first = True
    for frames, rows in _phase_chunks(scenario, t_start, t_end, use_repeats):
        evaluated += len(frames.times)
        if first:
            first = False
            event = _initial_contact(scenario, frames, evaluated)
            if event is not None:
                return event
        found = _resolve(scenario, _coarse_steps(frames, rows=rows), time_tol)
        if found is not None:
            time, a, b, rate, grazing, extra = found
            return ContactEvent(time, a, b, rate, grazing, scenario, evaluated + extra)
    return None


def _initial_contact(scenario, frames, evaluated):
    """Return a ContactEvent at the first frame if two non-adjacent benches already meet."""
    first, second = candidate_pairs(frames.rects.center[0], frames.rects.radius[0], 0.0)
    if len(first) == 0:
        return None
    c = signed_clearance(frames.rects.take((0, first)), frames.rects.take((0, second)))
    if c.min() > 0.0:
        return None
    k = int(c.argmin())
    return ContactEvent(float(frames.times[0]), int(first[k]), int(second[k]), 0.0, False,
                        scenario, evaluated)


def _resolve(scenario, steps, time_tol):
    """
    Halve unresolved steps until each clears or a bracket is found; refine the earliest.

    Returns (time, a, b, rate, grazing, frames evaluated) or None.
    """
    evaluated = 0
    grazing = None
    upper = math.inf
    while steps is not None and len(steps.t0):
        bracket = (steps.v0.clearance > 0.0) & (steps.v1.clearance <= 0.0)
        if bracket.any():
            upper = min(upper, float(steps.t1[bracket].min()))
        width = steps.t1 - steps.t0
        stuck = ~bracket & (width <= _MIN_WIDTH) & (steps.t0 < upper)
        if stuck.any():
            k = np.flatnonzero(stuck)[np.argmin(steps.t0[stuck])]
            grazing = (float(steps.t0[k]), int(steps.a[k]), int(steps.b[k]))
            upper = min(upper, grazing[0])
        # Only steps that may still hold the earliest contact matter; brackets while wide.
        live = (steps.t0 < upper) & ~stuck
        narrow = live & bracket & (width <= _BRACKET_WIDTH)
        todo = live & ~narrow
        if not todo.any():
            steps = steps.take(narrow)
            break
        halves, n, _ = _split(steps.take(todo), scenario)
        evaluated += n
        low = _step_lower_bound(halves.v0, halves.v1, halves.t1 - halves.t0)
        steps = _Steps.concat([halves.take(low <= 0.0), steps.take(narrow)])
    best = None
    if grazing is not None:
        best = (grazing[0], grazing[1], grazing[2], 0.0, True)
    if steps is not None:
        for k in np.argsort(steps.t0):
            if best is not None and steps.t0[k] >= best[0]:
                break
            a, b = int(steps.a[k]), int(steps.b[k])
            f = _pair_clearance(scenario, a, b)
            lo, hi = float(steps.t0[k]), float(steps.t1[k])
            # The bracket's signs come from SAT gaps; the exact clearance has the same sign,
            # up to rounding right at a touch, where the end of the bracket is the answer.
            if f(hi) >= 0.0 or f(lo) <= 0.0:
                root = hi if f(lo) > 0.0 else lo
            else:
                root = bracketed_root(f, lo, hi, xtol=time_tol, rtol=4 * np.finfo(float).eps)
            if best is None or root < best[0]:
                h = 1e-6
                t_hi, t_lo = root + h, max(root - h, lo)
                rate = (f(t_hi) - f(t_lo)) / (t_hi - t_lo)
                best = (root, a, b, rate, False)
    if best is None:
        return None
    return best + (evaluated,)


@dataclass(frozen=True)
class MinClearance:
    """
    Least signed clearance over a time window (``min_clearance_over``).

    value: m, the least clearance found at a sample, within ``tol`` of the true minimum
    (lower_bound <= true minimum <= value); time: s, where it was found; bench_a < bench_b.
    """

    value: float
    lower_bound: float
    time: float
    bench_a: int
    bench_b: int
    frames_evaluated: int


def min_clearance_over(scenario, t_start, t_end, tol=1e-5, use_repeats=True):
    """
    Least signed clearance (m) of all non-adjacent pairs over [t_start, t_end] (s).

    Branch and bound with the step bound of the module docstring, on the exact clearance:
    steps whose lower bound is within ``tol`` (m) of the best sample so far are discarded, the
    others halved.  ``use_repeats`` as in ``earliest_contact``.  Returns ``MinClearance``.
    Raises ValueError for a bad window or tol and ChainError when the chain cannot be placed
    in the window.
    """
    t_start, t_end = _check_window(scenario, t_start, t_end)
    if not (math.isfinite(tol) and tol > 0.0):
        raise ValueError(f'tol must be finite and positive, got {tol!r}')
    best = (math.inf, t_start, -1, -1)
    pending = []
    evaluated = 0
    for frames, rows in _phase_chunks(scenario, t_start, t_end, use_repeats):
        evaluated += len(frames.times)
        # A first upper bound from a few whole frames; the steps' own samples improve it.
        least, where, pair = _frames_least(frames, every=8)
        if least < best[0]:
            best = (least, float(frames.times[where]), pair[0], pair[1])
        # SAT gaps (lower bounds) prune; exact clearances only where a gap beats the best.
        # (A gap below the best sample becomes exact, so no pair is split for ever on a gap
        # that stays below its true clearance.)
        chunk = _coarse_steps(frames, level=best[0] - tol, rows=rows)
        ends = []
        for times, values in ((chunk.t0, chunk.v0), (chunk.t1, chunk.v1)):
            low = np.flatnonzero(values.clearance < best[0])
            if len(low):
                k = np.searchsorted(frames.times, times[low])
                exact = signed_clearance(frames.rects.take((k, chunk.a[low])),
                                         frames.rects.take((k, chunk.b[low])))
                clearance = values.clearance.copy()
                clearance[low] = exact
                values = dataclasses.replace(values, clearance=clearance)
                j = int(np.argmin(exact))
                if exact[j] < best[0]:
                    i = low[j]
                    best = (float(exact[j]), float(times[i]), int(chunk.a[i]), int(chunk.b[i]))
            ends.append(values)
        pending.append(_Steps(chunk.t0, chunk.t1, chunk.a, chunk.b, ends[0], ends[1]))
    steps = _Steps.concat([p for p in pending if p is not None])
    while steps is not None and len(steps.t0):
        keep = _step_lower_bound(steps.v0, steps.v1, steps.t1 - steps.t0) < best[0] - tol
        keep &= (steps.t1 - steps.t0) > _MIN_WIDTH
        if not keep.any():
            break
        halves, n, found = _split(steps.take(keep), scenario, upper=best[0])
        evaluated += n
        if found is not None and found[0] < best[0]:
            best = found
        steps = halves
    lower = best[0] - tol
    if steps is not None and len(steps.t0):
        bound = _step_lower_bound(steps.v0, steps.v1, steps.t1 - steps.t0)
        lower = min(lower, float(bound.min()))
    return MinClearance(best[0], lower, best[1], best[2], best[3], evaluated)


def _frames_least(frames, every=1):
    """Exact least clearance over every n-th frame of a chunk: (value, frame index, (a, b))."""
    best = (math.inf, 0, (-1, -1))
    for k in range(0, len(frames.times), every):
        check = check_rectangles(frames.rects.take(k))
        if check.min_clearance < best[0]:
            best = (check.min_clearance, k, check.min_pair)
    return best


@dataclass(frozen=True)
class CoilInLimitResult:
    """
    Coil-in limit: the first contact of two non-adjacent benches while coiling in.

    time: s (to 1e-6 s or better); bench_a < bench_b; clearance_rate: m/s at the contact;
    state: ChainState of the whole chain at ``time`` (computed on first access).
    """

    time: float
    bench_a: int
    bench_b: int
    clearance_rate: float
    event: ContactEvent = field(repr=False)

    @property
    def state(self):
        """Return the ChainState of the whole chain at ``time``."""
        return self.event.state


def coil_in_limit(pitch=contest.COIL_IN_PITCH_M, head_speed=contest.HEAD_SPEED_M_S,
                  geometry=BenchGeometry()):
    """
    Earliest contact of two non-adjacent benches on the coil-in of the given spiral pitch.

    pitch: m; head_speed: m/s.  The window runs from t = 0 (head at theta = 32 pi) until the
    head reaches the spiral centre.  Raises ValueError for bad arguments and ChainError when
    the chain can no longer be placed before any contact (or no contact happens at all).
    """
    scenario = coil_in(pitch=pitch, head_speed=head_speed, geometry=geometry)
    t_end = scenario.path.s_max / scenario.head_speed
    try:
        event = earliest_contact(scenario, 0.0, t_end, time_tol=1e-9)
    except ChainError as error:
        raise ChainError(f'no contact while the chain can be placed: {error}') from error
    if event is None:
        raise ChainError('no contact before the head reaches the spiral centre')
    return CoilInLimitResult(event.time, event.bench_a, event.bench_b, event.clearance_rate, event)
