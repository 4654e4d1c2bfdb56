"""
The one home of the cores' scalar argument checks: a finite number, a finite positive number.

Every core function that takes a length, a time, a tolerance or a ratio outside the table of
sound ranges (``inputs``: the numbers a user gives the graph) checks it here, so the refusals
read alike everywhere: ValueError naming the argument and quoting its value.  A number is any
``numbers.Real`` (Python and numpy ints and floats) except a bool.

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

__all__ = ['positive', 'real']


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
