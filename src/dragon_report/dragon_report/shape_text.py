"""
How the report names a turnaround shape's arcs: R1 .. Rn and how their radii relate.

A ``dragon_kinematics.turnaround_shape.TurnaroundShape`` gives the radii of its n arcs
relative to the last one (``radius_ratios``) and their signed sweeps; these functions write
that for summary.md from the shape itself, so a shape of any number of arcs is named without
counting them anywhere else.

>>> from dragon_kinematics.turnaround_shape import TurnaroundShape
>>> two, three = TurnaroundShape(4.5, (2.0,)), TurnaroundShape(4.5, (2.0, 3.0))
>>> ratios_text(two), relation_text(two), radius_names(two)
('R1 / R2 = 2', 'R1 = 2 R2', ['R1', 'R2'])
>>> ratios_text(three)
'R1 / R3 = 2, R2 / R3 = 3'
>>> ratios_text(TurnaroundShape(4.5, (2.0,), (-2.0, 2.0)))
'R1 / R2 = 2, sweeps -2 : 2'
"""

from dragon_kinematics.turnaround_shape import default_sweeps

__all__ = ['radius_names', 'ratios_text', 'relation_text']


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
    names = radius_names(shape)
    text = ', '.join('%s / %s = %g' % (name, names[-1], k)
                     for name, k in zip(names, shape.radius_ratios))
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
    names = radius_names(shape)
    return ', '.join('%s = %g %s' % (name, k, names[-1])
                     for name, k in zip(names, shape.radius_ratios))
