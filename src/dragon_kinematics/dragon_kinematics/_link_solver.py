"""
The certified link-by-link solver: the nearest point behind a handle at a given chord.

Slow but sure, and the fallback of the global Newton (``_chain_newton``) wherever its answer
fails a check. Sphere tracing from sigma = d proves the chord c(sigma) < d on [0, sigma_lo]
(c is 1-Lipschitz and c(sigma) <= sigma, so the step sigma <- sigma + (d - c(sigma)) never
jumps over a root); Newton on the squared chord then finds the root, and a Taylor bound on c
near it closes the gap between the two. Lengths m, arc offsets sigma m behind the handle.
"""

import math

import numpy as np

from .errors import ChainError

__all__ = ['link_behind', 'place_sequential']


def link_behind(path, s_k, d, k=0):
    """
    Arc offsets sigma (m) of the nearest point behind s_k (T,) at chord d, vectorised.

    Sphere tracing from sigma = d proves c < d on [0, sigma_lo]; Newton on
    |P(s_k - sigma) - P(s_k)|^2 = d^2 from sigma_lo finds a root sigma_n, and the Taylor bound
    of ``_nearest_root.nearest_by_tracing`` proves c < d on [sigma_n - delta, sigma_n). When the
    two cover [0, sigma_n) the root is the nearest; otherwise tracing goes on, closer to the
    root. ``k`` numbers the front handle in the errors. Raises ChainError when there is no
    room behind, when the chord never reaches d or when the root is degenerate.
    """
    a = path.position(s_k)
    kappa_max = path.max_abs_curvature
    switch = 1e-2 * d
    sigma = np.full_like(s_k, d)
    for _ in range(8):
        sigma = _trace(path, s_k, a, d, sigma, switch, k)
        sigma_n, slope = _chord_newton(path, s_k, a, d, sigma.copy())
        with np.errstate(invalid='ignore'):
            if math.isfinite(kappa_max):
                margin = np.minimum(slope / (2.0 * d) / (2.0 / d + kappa_max), 0.5 * d)
            else:
                margin = np.full(sigma.shape, 1e-6 * d)
            good = (np.isfinite(sigma_n) & (slope > 0.0) & (sigma_n >= sigma - 1e-12 * d)
                    & (sigma_n - sigma <= margin))
        if good.all():
            return sigma_n
        switch *= 1e-2
    raise ChainError(f'handle {k + 1}: the chord to handle {k} is not increasing at the root '
                     '(degenerate configuration)')


def _trace(path, s_k, a, d, sigma, switch, k):
    """Sphere-trace sigma towards the first root until every gap d - c is below ``switch``."""
    for _ in range(2000):
        s_try = s_k - sigma
        if (s_try < path.s_min).any():
            raise ChainError(f'handle {k + 1}: no room behind handle {k} on the path '
                             f'(s_min = {path.s_min:.6g} m)')
        gap = d - np.linalg.norm(path.position(s_try) - a, axis=-1)
        sigma = sigma + gap
        if float(gap.max()) < switch:
            return sigma
    raise ChainError(f'handle {k + 1}: the chord to handle {k} never reaches {d} m '
                     '(path folds back on itself)')


def _chord_newton(path, s_k, a, d, sigma):
    """Newton on |P(s_k - sigma) - a|^2 = d^2; returns (sigma, g' = d/dsigma of it at sigma)."""
    slope = np.full(sigma.shape, np.nan)
    for _ in range(30):
        s_try = np.maximum(s_k - sigma, path.s_min)
        rel = path.position(s_try) - a
        g = np.einsum('...i,...i->...', rel, rel) - d * d
        slope = -2.0 * np.einsum('...i,...i->...', rel, path.tangent(s_try))
        if not (slope > 0.0).all():
            return np.full(sigma.shape, np.nan), slope
        step = g / slope
        sigma = sigma - step
        if float(np.abs(step).max()) < 1e-15 * (d + float(np.abs(s_k).max())):
            break
    return sigma, slope


def place_sequential(path, s0, d, k_offset=0):
    """
    Place handles link by link (certified nearest roots), vectorised over T.

    s0 (T,) m: the front handle; d (L,) m: the link lengths; returns s (L + 1, T) m.
    ``k_offset``: the number of the front handle (for the errors).
    """
    out = np.empty((d.size + 1, s0.size))
    out[0] = s0
    for k in range(d.size):
        out[k + 1] = out[k] - link_behind(path, out[k], float(d[k]), k_offset + k)
    return out
