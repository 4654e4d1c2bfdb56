"""
How the cores refuse: scalar argument checks, a value quoted in a refusal, the chain's error.

A ValueError naming the argument, quoting its value. Design notes: docs/kinematics.md#arguments
"""

import math
import numbers

__all__ = ['positive', 'real', 'shown']


def _number(name, value):
    """Return ``value`` as a float; ValueError unless it is a number (not a bool)."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise ValueError(f'{name} must be a number, got {value!r}')
    return float(value)


def real(name, value):
    """
    Return ``value`` as a finite float.

    Parameters
    ----------
    name : str
        The argument's name, for the refusal.
    value : numbers.Real
        Any real number but a bool (Python and numpy ints and floats).

    Returns
    -------
    float

    Raises
    ------
    ValueError
        Naming ``name``: a non-number (a bool included), NaN or +-inf.

    """
    value = _number(name, value)
    if not math.isfinite(value):
        raise ValueError(f'{name} must be finite, got {value!r}')
    return value


def positive(name, value):
    """
    Return ``value`` as a finite float > 0.

    Parameters
    ----------
    name, value
        As ``real``'s.

    Returns
    -------
    float

    Raises
    ------
    ValueError
        Naming ``name``: a non-number (a bool included), NaN, +-inf or a value <= 0.

    """
    value = _number(name, value)
    if not math.isfinite(value) or value <= 0.0:
        raise ValueError(f'{name} must be finite and positive, got {value!r}')
    return value


def shown(text, limit=60):
    """
    Quote ``text`` (``str(text)``) for an error message, cut: a huge input is never echoed back.

    >>> shown('ab'), shown('x' * 100, limit=4)
    ("'ab'", "'xxxx...' (100 characters)")

    Parameters
    ----------
    text : object
        The value quoted.
    limit : int
        Most characters quoted; a longer text is cut and its length given.

    Returns
    -------
    str

    """
    text = str(text)
    return repr(text if len(text) <= limit else text[:limit] + '...') + (
        '' if len(text) <= limit else ' (%d characters)' % len(text))


class ChainError(ValueError):
    """The chain cannot be placed (head beyond the path, no point behind at the chord...)."""
