"""
Archimedean spiral r = b theta, b = pitch / (2 pi), theta >= 0 (m, rad), for theta increasing.

Arc length L(theta) = (b / 2) (theta sqrt(1 + theta^2) + asinh(theta)). docs/kinematics.md#spiral
"""

import math

import numpy as np

from .arguments import positive

__all__ = ['arc_length', 'spiral_b']


def spiral_b(pitch: float) -> float:
    """
    Return b = pitch / (2 pi) (m/rad) for a spiral whose rings are ``pitch`` metres apart.

    Parameters
    ----------
    pitch : float
        m, finite and > 0.

    Returns
    -------
    float

    Raises
    ------
    ValueError
        For a pitch that is not finite and positive.

    """
    return positive('pitch', pitch) / (2.0 * math.pi)


def arc_length(theta, b: float) -> np.ndarray:
    """
    Return the arc length L (m) from theta = 0 to theta of r = b theta.

    dL/dtheta is the speed |dX/dtheta| = b sqrt(1 + theta^2), sqrt 2 at theta = 1 for b = 1:

    >>> h = 1e-5
    >>> round(float(arc_length(1.0 + h, 1.0) - arc_length(1.0 - h, 1.0)) / (2.0 * h), 8)
    1.41421356

    Parameters
    ----------
    theta : array_like
        rad, >= 0.
    b : float
        m/rad, > 0.

    Returns
    -------
    numpy.ndarray
        Of theta's shape.

    Raises
    ------
    ValueError
        For b not finite and positive, a theta < 0 or NaN.

    """
    positive('spiral constant b', b)
    theta = np.asarray(theta, dtype=float)
    if np.any(~(theta >= 0.0)):
        raise ValueError('theta must be >= 0 and not NaN')
    return unchecked_arc_length(theta, b)


def unchecked_arc_length(theta, b):
    """Return ``arc_length`` without the argument checks (theta >= 0 and b > 0 known)."""
    return 0.5 * b * (theta * np.sqrt(1.0 + theta * theta) + np.arcsinh(theta))


def _theta_guess(s, b):
    """Overestimate of theta(s): L(theta) >= b * max(theta, theta^2 / 2) for theta >= 0."""
    x = s / b
    return np.minimum(x, np.sqrt(2.0 * x))


def _theta_newton(s, b, theta):
    """Newton for L(theta) = s from an overestimate: monotone (docs/kinematics.md#spiral)."""
    for _ in range(60):
        root = np.sqrt(1.0 + theta * theta)
        step = (0.5 * b * (theta * root + np.arcsinh(theta)) - s) / (b * root)
        theta = theta - step
        if not np.any(np.abs(step) > 1e-9 * (1.0 + theta)):
            break
    # One more step brings a 1e-9 error to ~1e-18 (quadratic), i.e. machine precision.
    root = np.sqrt(1.0 + theta * theta)
    return theta - (0.5 * b * (theta * root + np.arcsinh(theta)) - s) / (b * root)


_X_ASYMPTOTIC = 20.0      # 2 L / b above which theta >~ 4 and the expansion below is used


def _theta_asymptotic(x, iterations=3):
    """Solve 2 L(theta) / b = x by its large-theta expansion, fixed point (docs/kinematics.md)."""
    # in place: fresh temporaries of table size cost more than this arithmetic
    theta = np.sqrt(x)
    r = np.empty_like(theta)
    w = np.empty_like(theta)
    for _ in range(iterations):
        np.multiply(theta, theta, out=r)
        np.divide(1.0, r, out=r)
        np.multiply(r, -1.0 / 32.0, out=w)
        w += 0.125
        w *= r                                   # 1/(8 t^2) - 1/(32 t^4)
        theta *= 2.0
        np.log(theta, out=theta)
        theta += w
        np.subtract(x, theta, out=theta)
        theta -= 0.5
        np.sqrt(theta, out=theta)
    return theta


def _theta_scalar(s, b):
    """Invert L for one arc length with the math module (numpy's per-call cost dominates)."""
    x = 2.0 * s / b
    if x > _X_ASYMPTOTIC:
        theta = math.sqrt(x)
        for _ in range(3):
            r = 1.0 / (theta * theta)
            theta = math.sqrt(x - 0.5 - math.log(2.0 * theta) - r * (0.125 - r / 32.0))
    else:
        theta = min(s / b, math.sqrt(x))
    for _ in range(60):
        root = math.sqrt(1.0 + theta * theta)
        step = (0.5 * b * (theta * root + math.asinh(theta)) - s) / (b * root)
        theta -= step
        if abs(step) <= 1e-9 * (1.0 + theta):
            break
    root = math.sqrt(1.0 + theta * theta)
    return theta - (0.5 * b * (theta * root + math.asinh(theta)) - s) / (b * root)


def unchecked_theta_from_arc_length(s, b, rough=False):
    """
    Inverse of ``arc_length``: theta (rad) of arc lengths s (array, m), to machine precision.

    Unchecked: s >= 0 and b > 0 (m/rad, a scalar or of s's shape) as ``route.Route`` passes them;
    ``rough``: two fixed-point steps only (relative error < 2e-4, for starting guesses).
    """
    if not rough and s.size <= 4:
        b_each = np.broadcast_to(b, s.shape).ravel()
        return np.array([_theta_scalar(float(v), float(w))
                         for v, w in zip(s.ravel(), b_each)]).reshape(s.shape)
    x = (2.0 / b) * s
    if x.size and float(x.min()) > _X_ASYMPTOTIC:
        if rough:
            return _theta_asymptotic(x, 2)
        theta = _theta_asymptotic(x)
    else:
        theta = _theta_guess(s, b)
        big = x > _X_ASYMPTOTIC
        if big.any():
            theta = np.where(big, _theta_asymptotic(np.maximum(x, _X_ASYMPTOTIC)), theta)
    return _theta_newton(s, b, theta)


def point(theta, b: float) -> np.ndarray:
    """Return the spiral point in m at theta, shape theta.shape + (2,)."""
    theta = np.asarray(theta, dtype=float)
    r = b * theta
    return np.stack((r * np.cos(theta), r * np.sin(theta)), axis=-1)


def tangent(theta) -> np.ndarray:
    """Return the unit tangent for increasing theta, shape theta.shape + (2,)."""
    theta = np.asarray(theta, dtype=float)
    c = np.cos(theta)
    s = np.sin(theta)
    inv = 1.0 / np.sqrt(1.0 + theta * theta)
    return np.stack(((c - theta * s) * inv, (s + theta * c) * inv), axis=-1)


def tangent_angle(theta) -> np.ndarray:
    """Return the tangent polar angle (rad) for increasing theta: theta + atan(theta)."""
    theta = np.asarray(theta, dtype=float)
    return theta + np.arctan(theta)


def curvature(theta, b: float) -> np.ndarray:
    """Return the curvature in 1/m, > 0 (left) for increasing theta: (2+t^2) / (b (1+t^2)^1.5)."""
    theta = np.asarray(theta, dtype=float)
    q = 1.0 + theta * theta
    return (1.0 + q) / (b * q * np.sqrt(q))
