"""
A dragon in the report's words: its turnaround's arcs (R1 .. Rn) and its keys not the contest's.

A ``dragon_kinematics.turnaround_shape.TurnaroundShape`` gives the radii of its n arcs
relative to the last one (``radius_ratios``) and their signed sweeps; ``radius_names``,
``ratios_text`` and ``relation_text`` write that from the shape itself, so a shape of any
number of arcs is named without counting them anywhere else.  ``differences_text`` lists a
``Dragon``'s keys that differ from the contest's, a key of several numbers as well as one.

>>> from dragon_kinematics.turnaround_shape import TurnaroundShape
>>> two, three = TurnaroundShape(4.5, (2.0,)), TurnaroundShape(4.5, (2.0, 3.0))
>>> ratios_text(two), relation_text(two), radius_names(two)
('R1 / R2 = 2', 'R1 = 2 R2', ['R1', 'R2'])
>>> ratios_text(three)
'R1 / R3 = 2, R2 / R3 = 3'
>>> ratios_text(TurnaroundShape(4.5, (2.0,), (-2.0, 2.0)))
'R1 / R2 = 2, sweeps -2 : 2'
>>> from dragon_kinematics.dragon import Dragon
>>> differences_text(Dragon(radius_ratio=1.5, head_speed=2.0))
'head_speed 2 (contest 1), radius_ratio 1.5 (contest 2)'
"""

from dragon_kinematics.turnaround_shape import default_sweeps

__all__ = ['differences_text', 'radius_names', 'ratios_text', 'relation_text']


def radius_names(shape):
    """
    Return the arcs' radii's names, in the order the head meets the arcs.

    Parameters
    ----------
    shape : TurnaroundShape
        The turnaround's arcs.

    Returns
    -------
    list of str
        'R1', 'R2', ... one per arc.

    """
    return ['R%d' % (i + 1) for i in range(shape.n_arcs)]


def ratios_text(shape):
    """
    Return the shape as ratios to the last radius, and its sweeps where not the default.

    Parameters
    ----------
    shape : TurnaroundShape
        The turnaround's arcs.

    Returns
    -------
    str
        'R1 / R2 = 2' for the contest's S-curve; ', sweeps w1 : ... : wn' follows when the
        sweeps are not ``default_sweeps``.

    """
    text = _against_last(shape, '%(name)s / %(last)s = %(k)g')
    if shape.sweep_weights != default_sweeps(shape.n_arcs):
        text += ', sweeps ' + ' : '.join('%g' % w for w in shape.sweep_weights)
    return text


def relation_text(shape):
    """
    Return each radius but the last as a multiple of the last.

    Parameters
    ----------
    shape : TurnaroundShape
        The turnaround's arcs.

    Returns
    -------
    str
        'R1 = 2 R2' for the contest's S-curve.

    """
    return _against_last(shape, '%(name)s = %(k)g %(last)s')


def _against_last(shape, form):
    """Join ``form`` % {name, last, k} over the radii but the last (k: ratio to the last)."""
    names = radius_names(shape)
    return ', '.join(form % {'name': name, 'last': names[-1], 'k': k}
                     for name, k in zip(names, shape.radius_ratios))


def differences_text(dragon):
    """
    Return the dragon's keys that are not the contest's, with both values.

    Parameters
    ----------
    dragon : dragon_kinematics.dragon.Dragon
        The dragon computed for.

    Returns
    -------
    str
        'key value (contest value)' for each differing key, comma-separated ('' for the
        contest's dragon); a key of several numbers is written '[a, b]'.

    """
    return ', '.join('%s %s (contest %s)' % (name, _numbers(value), _numbers(default))
                     for name, value, default in dragon.differences())


def _numbers(value):
    """Write a number as '%g', a sequence of numbers as '[a, b]'."""
    if isinstance(value, (tuple, list)):
        return '[%s]' % ', '.join('%g' % v for v in value)
    return '%g' % value
