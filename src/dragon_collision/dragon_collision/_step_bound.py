"""
How fast a pair's clearance can change, and the lower bound it gives over a step.

At the closest points of benches A and B the clearance changes at dc/dt = -n . w(p*), with
w = v_A - v_B the relative rigid velocity field (``contact_search``): |dc/dt| is at most
min(delta_A, delta_B), delta = the largest |w| over a bench's corners, and at most the sum of
both benches' largest point speeds. Over a step of length h with rate bound alpha and end
clearances c0, c1, min c >= (c0 + c1 - alpha h) / 2. Rates are exact at the samples; between
them a rate r is bounded by KAPPA * max(r0, r1) + 2 |r1 - r0| + RATE_FLOOR (the one modelling
assumption: the motion is smooth on the step scale). Lengths m, times s, rates m/s.

Short steps get a second, finer bound (``axis_lower_bound``). Each of the four SAT axes (the
edge normals of A and of B) gives a gap g_k <= c, a smooth function of t whose rate g_k' is
known in closed form at the samples (centre velocities and omegas; ``pair_values``). Near a
clearance minimum that rate passes through zero, while the corner speed that bounds |dc/dt|
does not: the sliding of one bench past another costs the first bound steps proportional to
the clearance itself, the axis bound only steps of the scale of sqrt(clearance). The same
modelling assumption is made on g_k' (its sup over a step from its values at both ends, with
the signed difference), and only on steps along which no point of the pair travels more than
AXIS_TRAVEL: there the rates are smooth on the step scale (the tests measure it on the contest
motions, 100 times finer).

On a route of your own that assumption fails: a bench whose handles cross a corner between two
samples turns by the corner's angle while its rates at both samples are those of straight
motion. There the bound makes no assumption on rates (``route_lower_bound``): every handle moves
forward, continuously (``dragon_kinematics.followability.check_followable`` proves it, once for
the route), so over a sub-interval it travels the difference of its arc lengths, and no point
of a bench moves further than its travel gain g times its handles' travel
(``_moving_benches``). With G the bound over the whole step for both benches, G(t0, t) and
G(t, t1) sum to G, so c(t) >= max(c0 - G(t0, t), c1 - G(t, t1)) >= (c0 + c1 - G) / 2.
"""

from dataclasses import dataclass
from typing import Optional

import numpy as np

from ._moving_benches import flat

__all__ = ['AXIS_TRAVEL', 'axis_lower_bound', 'KAPPA', 'pair_values', 'PairValues',
           'RATE_FLOOR', 'route_lower_bound', 'step_lower_bound', 'Steps', 'sup_over_step']

KAPPA = 2.0
# Added to every rate bound over a step (m/s): benches turning rigidly together on one arc
# have relative speeds of round-off size at both ends of a step, and a factor alone would
# trust those down to zero.
RATE_FLOOR = 1e-3
# Longest travel (m) of any point of a pair over a step for which the axis bound is used.
AXIS_TRAVEL = 0.01


@dataclass(frozen=True)
class PairValues:
    """
    Clearance and rate terms of pairs at one time each, (N,); axis gaps and rates (N, 4).

    travel (N, 4), on a route only: g s of the handles of both benches (front, rear of A,
    then of B; g the bench's travel gain), whose differences between two times bound how far
    the benches' points moved.
    """

    clearance: np.ndarray
    delta_a: np.ndarray
    delta_b: np.ndarray
    omega_a: np.ndarray
    omega_b: np.ndarray
    speed: np.ndarray
    axis_gap: np.ndarray
    axis_rate: np.ndarray
    travel: Optional[np.ndarray] = None

    def take(self, index):
        return PairValues(*(None if getattr(self, f) is None else getattr(self, f)[index]
                            for f in self.__dataclass_fields__))


def pair_values(frames, frame, first, second):
    """
    SAT gap (a lower bound of the clearance, same sign) and rate bounds of pairs at frames.

    frame, first, second: (N,) indices.  Everything is in closed form on components: the gap
    of the four axes, and delta_A = max over A's corners of |w|, with w the relative velocity
    field (module docstring): w(x) = w0 + (omega_A - omega_B) J (x - c_A), w0 = w(c_A), whose
    largest norm over the corners is sqrt(|w0|^2 + dw^2 R^2 + 2 |dw| (l |w0.v| + h |w0.u|)).
    """
    f = flat(frames)
    ia = frame * f['n'] + first
    ib = frame * f['n'] + second
    cxa, cya, uxa, uya = f['cx'][ia], f['cy'][ia], f['ux'][ia], f['uy'][ia]
    cxb, cyb, uxb, uyb = f['cx'][ib], f['cy'][ib], f['ux'][ib], f['uy'][ib]
    la, wa, lb, wb = f['hl'][ia], f['hw'][ia], f['hl'][ib], f['hw'][ib]
    dx, dy = cxb - cxa, cyb - cya
    cos_ab, sin_ab = uxa * uxb + uya * uyb, uxa * uyb - uya * uxb      # signed
    abs_cos, abs_sin = np.abs(cos_ab), np.abs(sin_ab)
    # Projections of d = c_B - c_A on u_A, J u_A, u_B, J u_B (J: +90 degrees).
    s = np.stack([dx * uxa + dy * uya, dy * uxa - dx * uya,
                  dx * uxb + dy * uyb, dy * uxb - dx * uyb], axis=-1)
    axis_gap = np.abs(s) - np.stack([
        la + lb * abs_cos + wb * abs_sin, wa + lb * abs_sin + wb * abs_cos,
        lb + la * abs_cos + wa * abs_sin, wb + la * abs_sin + wa * abs_cos], axis=-1)
    gap = axis_gap.max(axis=-1)
    oma, omb = f['om'][ia], f['om'][ib]
    dvx, dvy = f['vx'][ia] - f['vx'][ib], f['vy'][ia] - f['vy'][ib]
    dw = np.abs(oma - omb)
    axis_rate = _axis_rates(s, (-dvx, -dvy), (uxa, uya), (uxb, uyb), oma, omb,
                            (cos_ab, sin_ab), (la, wa, lb, wb))

    def corner_max(w0x, w0y, ux, uy, half_l, half_w):
        along = np.abs(w0x * ux + w0y * uy)
        across = np.abs(w0y * ux - w0x * uy)
        sq = (w0x * w0x + w0y * w0y + dw * dw * (half_l * half_l + half_w * half_w)
              + 2.0 * dw * (half_l * across + half_w * along))
        return np.sqrt(sq)
    # w(c_A) = dv + omega_B J (c_B - c_A) and w(c_B) = dv + omega_A J (c_B - c_A).
    delta_a = corner_max(dvx - omb * dy, dvy + omb * dx, uxa, uya, la, wa)
    delta_b = corner_max(dvx - oma * dy, dvy + oma * dx, uxb, uyb, lb, wb)
    travel = None
    if 'sf' in f:
        travel = np.stack([f['g'][ia] * f['sf'][ia], f['g'][ia] * f['sr'][ia],
                           f['g'][ib] * f['sf'][ib], f['g'][ib] * f['sr'][ib]], axis=-1)
    return PairValues(clearance=gap, delta_a=delta_a, delta_b=delta_b, omega_a=np.abs(oma),
                      omega_b=np.abs(omb), speed=f['sp'][ia] + f['sp'][ib],
                      axis_gap=axis_gap, axis_rate=axis_rate, travel=travel)


def _axis_rates(s, dv, u_a, u_b, om_a, om_b, cos_sin, halves):
    """
    Rates d g_k / d t (N, 4) m/s of the four axis gaps of ``pair_values``, in closed form.

    An axis n turns with its bench (n' = omega J n) and the projection s = d . n changes at
    dv . n + omega d . J n (dv = v_B - v_A). The other bench's half extent along n,
    l |a| + w |b| with a = u . n, b = (J u) . n, changes at phi' (l sgn(a) b - w sgn(b) a),
    phi' its omega less the axis bench's.
    """
    (uxa, uya), (uxb, uyb), (cos_ab, sin_ab) = u_a, u_b, cos_sin
    la, wa, lb, wb = halves
    dvx, dvy = dv
    rel = om_b - om_a
    ds = np.stack([dvx * uxa + dvy * uya + om_a * s[..., 1],
                   dvy * uxa - dvx * uya - om_a * s[..., 0],
                   dvx * uxb + dvy * uyb + om_b * s[..., 3],
                   dvy * uxb - dvx * uyb - om_b * s[..., 2]], axis=-1)
    sc, ss = np.sign(cos_ab), np.sign(sin_ab)
    extent = np.stack([rel * (wb * ss * cos_ab - lb * sc * sin_ab),
                       rel * (lb * ss * cos_ab - wb * sc * sin_ab),
                       -rel * (la * sc * sin_ab - wa * ss * cos_ab),
                       rel * (la * ss * cos_ab - wa * sc * sin_ab)], axis=-1)
    return np.sign(s) * ds - extent


def sup_over_step(r0, r1):
    """Bound on a rate over a step from its values at the two ends (module docstring)."""
    return KAPPA * np.maximum(r0, r1) + 2.0 * np.abs(r1 - r0) + RATE_FLOOR


def step_lower_bound(v0: PairValues, v1: PairValues, h):
    """
    Lower bound (N,) m of each pair's clearance over its step of length h (N,) s.

    |dc/dt| <= alpha = min(sup delta_A, sup delta_B, sup point speeds) on the step (module
    docstring), so c >= max(c0 - alpha (t - t0), c1 - alpha (t1 - t)) >= (c0 + c1 - alpha h) / 2.
    Lower bounds of c0 and c1 give a lower bound as well. On a route: ``route_lower_bound``.
    """
    if v0.travel is not None:
        return route_lower_bound(v0, v1)
    alpha = np.minimum(np.minimum(sup_over_step(v0.delta_a, v1.delta_a),
                                  sup_over_step(v0.delta_b, v1.delta_b)),
                       sup_over_step(v0.speed, v1.speed))
    c0, c1 = v0.clearance, v1.clearance
    # Never above a sampled value, whatever the rates say.
    low = np.minimum(0.5 * (c0 + c1 - alpha * h), np.minimum(c0, c1))
    h = np.broadcast_to(h, low.shape)
    short = h * np.maximum(v0.speed, v1.speed) <= AXIS_TRAVEL
    if short.any():
        low = low.copy()
        low[short] = np.maximum(low[short], axis_lower_bound(v0.take(short), v1.take(short),
                                                             h[short]))
    return low


def route_lower_bound(v0: PairValues, v1: PairValues):
    """
    Lower bound (N,) m of each pair's clearance over a step of a route, from the handles' travel.

    (c0 + c1 - G) / 2, at most min(c0, c1), with G = sum |travel1 - travel0| (module
    docstring): no assumption on rates, only forward handles.
    """
    reach = np.abs(v1.travel - v0.travel).sum(axis=-1)
    c0, c1 = v0.clearance, v1.clearance
    return np.minimum(0.5 * (c0 + c1 - reach), np.minimum(c0, c1))


def axis_lower_bound(v0: PairValues, v1: PairValues, h):
    """
    Lower bound (N,) m of each pair's clearance over a short step from its axis gaps.

    max over the four axes of (g0 + g1 - beta h) / 2 (at most min(g0, g1)), beta the sup of
    |g'| over the step: KAPPA max(|g0'|, |g1'|) + 2 |g1' - g0'| + RATE_FLOOR (module docstring).
    """
    r0, r1 = v0.axis_rate, v1.axis_rate
    beta = KAPPA * np.maximum(np.abs(r0), np.abs(r1)) + 2.0 * np.abs(r1 - r0) + RATE_FLOOR
    g0, g1 = v0.axis_gap, v1.axis_gap
    low = np.minimum(0.5 * (g0 + g1 - beta * np.asarray(h)[..., None]), np.minimum(g0, g1))
    return low.max(axis=-1)


@dataclass(frozen=True)
class Steps:
    """Unresolved (pair, step) items: times t0 < t1 (N,), benches a < b, values at both ends."""

    t0: np.ndarray
    t1: np.ndarray
    a: np.ndarray
    b: np.ndarray
    v0: PairValues
    v1: PairValues

    def take(self, index):
        return Steps(self.t0[index], self.t1[index], self.a[index], self.b[index],
                     self.v0.take(index), self.v1.take(index))

    @staticmethod
    def concat(parts):
        parts = [p for p in parts if len(p.t0)]
        if not parts:
            return None
        fields = PairValues.__dataclass_fields__

        def cat(name):
            return np.concatenate([getattr(p, name) for p in parts])

        def cat_values(which):
            values = [getattr(p, which) for p in parts]
            return PairValues(*(None if getattr(values[0], f) is None
                                else np.concatenate([getattr(v, f) for v in values])
                                for f in fields))
        return Steps(cat('t0'), cat('t1'), cat('a'), cat('b'), cat_values('v0'),
                     cat_values('v1'))
