"""
How the cores refuse: scalar argument checks, a value quoted in a refusal, the chain's error.

Every core function that takes a length, a time, a tolerance or a ratio outside the table of
sound ranges (``inputs``: the numbers a user gives the graph) checks it here, so the refusals
read alike everywhere: ValueError naming the argument and quoting its value (``shown``: cut,
never echoing a huge input back). A number is any ``numbers.Real`` (Python and numpy ints and
floats) except a bool. ``ChainError``, a ValueError too, is the kinematics' one error: a chain
that cannot be placed on its path.

>>> positive('pitch', 0.55)
0.55
>>> positive('pitch', 0)
Traceback (most recent call last):
    ...
ValueError: pitch must be finite and positive, got 0.0
>>> real('t_start', float('nan'))
Traceback (most recent call last):
    ...
ValueError: t_start must be finite, got nan
"""

import math
import numbers

__all__ = ['ChainError', 'positive', 'real', 'shown']


def _number(name, value):
    """Return ``value`` as a float; ValueError unless it is a number (not a bool)."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise ValueError(f'{name} must be a number, got {value!r}')
    return float(value)


def real(name, value):
    """
    Return ``value`` as a finite float.

    Raises ValueError naming ``name`` for a non-number (a bool included), NaN and +-inf.

    >>> real('t_end', -3)
    -3.0
    >>> real('t_end', '3')
    Traceback (most recent call last):
        ...
    ValueError: t_end must be a number, got '3'
    """
    value = _number(name, value)
    if not math.isfinite(value):
        raise ValueError(f'{name} must be finite, got {value!r}')
    return value


def positive(name, value):
    """
    Return ``value`` as a finite float > 0.

    Raises ValueError naming ``name`` for a non-number (a bool included), NaN, +-inf and
    values <= 0.

    >>> positive('tolerance', 1e-6)
    1e-06
    >>> positive('tolerance', float('inf'))
    Traceback (most recent call last):
        ...
    ValueError: tolerance must be finite and positive, got inf
    """
    value = _number(name, value)
    if not math.isfinite(value) or value <= 0.0:
        raise ValueError(f'{name} must be finite and positive, got {value!r}')
    return value


def shown(text, limit=60):
    """Quote ``text`` for an error message, cut to ``limit`` characters (no echo of huge input)."""
    text = str(text)
    return repr(text if len(text) <= limit else text[:limit] + '...') + (
        '' if len(text) <= limit else ' (%d characters)' % len(text))


class ChainError(ValueError):
    """
    The chain cannot be placed (head beyond the path, no point behind at the chord...).

    The coil-in route ends at the spiral centre, s = 0: no head 10 m beyond it.

    >>> from dragon_kinematics.chain import place_chain
    >>> from dragon_kinematics.scenarios import coil_in_route
    >>> try:
    ...     place_chain(coil_in_route(0.55), 10.0, [1.0])
    ... except ChainError as error:
    ...     print(error)
    head s = 10 m is beyond the end of the path (s_max = 0 m)
    """
