"""
How fast a pair's clearance can change, and the lower bound it gives over a step.

At the closest points of benches A and B the clearance changes at dc/dt = -n . w(p*), with
w = v_A - v_B the relative rigid velocity field (``contact_search``): |dc/dt| is at most
min(delta_A, delta_B), delta = the largest |w| over a bench's corners, and at most the sum of
both benches' largest point speeds. Over a step of length h with rate bound alpha and end
clearances c0, c1, min c >= (c0 + c1 - alpha h) / 2. Rates are exact at the samples; between
them a rate r is bounded by KAPPA * max(r0, r1) + 2 |r1 - r0| + RATE_FLOOR (the one modelling
assumption: the motion is smooth on the step scale). Lengths m, times s, rates m/s.
"""

from dataclasses import dataclass

import numpy as np

from ._moving_benches import flat

__all__ = ['KAPPA', 'pair_values', 'PairValues', 'RATE_FLOOR', 'step_lower_bound', 'Steps',
           'sup_over_step']

KAPPA = 2.0
# Added to every rate bound over a step (m/s): benches turning rigidly together on one arc
# have relative speeds of round-off size at both ends of a step, and a factor alone would
# trust those down to zero.
RATE_FLOOR = 1e-3


@dataclass(frozen=True)
class PairValues:
    """Clearance and rate terms of pairs at one time each, all (N,)."""

    clearance: np.ndarray
    delta_a: np.ndarray
    delta_b: np.ndarray
    omega_a: np.ndarray
    omega_b: np.ndarray
    speed: np.ndarray

    def take(self, index):
        return PairValues(*(getattr(self, f)[index] for f in self.__dataclass_fields__))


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
    return PairValues(clearance=gap, delta_a=delta_a, delta_b=delta_b, omega_a=np.abs(oma),
                      omega_b=np.abs(omb), speed=f['sp'][ia] + f['sp'][ib])


def sup_over_step(r0, r1):
    """Bound on a rate over a step from its values at the two ends (module docstring)."""
    return KAPPA * np.maximum(r0, r1) + 2.0 * np.abs(r1 - r0) + RATE_FLOOR


def step_lower_bound(v0: PairValues, v1: PairValues, h):
    """
    Lower bound (N,) m of each pair's clearance over its step of length h (N,) s.

    |dc/dt| <= alpha = min(sup delta_A, sup delta_B, sup point speeds) on the step (module
    docstring), so c >= max(c0 - alpha (t - t0), c1 - alpha (t1 - t)) >= (c0 + c1 - alpha h) / 2.
    Lower bounds of c0 and c1 give a lower bound as well.
    """
    alpha = np.minimum(np.minimum(sup_over_step(v0.delta_a, v1.delta_a),
                                  sup_over_step(v0.delta_b, v1.delta_b)),
                       sup_over_step(v0.speed, v1.speed))
    c0, c1 = v0.clearance, v1.clearance
    # Never above a sampled value, whatever the rates say.
    return np.minimum(0.5 * (c0 + c1 - alpha * h), np.minimum(c0, c1))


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
            return PairValues(*(np.concatenate([getattr(getattr(p, which), f) for p in parts])
                                for f in fields))
        return Steps(cat('t0'), cat('t1'), cat('a'), cat('b'), cat_values('v0'),
                     cat_values('v1'))
