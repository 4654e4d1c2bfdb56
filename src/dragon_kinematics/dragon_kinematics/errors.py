"""The one error of the kinematics core: a chain that cannot be placed on its path."""

__all__ = ['ChainError']


class ChainError(ValueError):
    """
    The chain cannot be placed (head beyond the path, no point behind at the chord...).

    A coil-in path that starts at theta = 2 rad ends 0.2589 m further on, at the spiral
    centre (L(2) = (b / 2)(2 sqrt(5) + asinh 2), b = 0.55 / 2 pi): no head 10 m along it.

    >>> from dragon_kinematics.chain import place_chain
    >>> from dragon_kinematics.paths import coil_in_path
    >>> try:
    ...     place_chain(coil_in_path(0.55, 2.0), 10.0, [1.0])
    ... except ChainError as error:
    ...     print(error)
    head s = 10 m is beyond the end of the path (s_max = 0.258919 m, e.g. past the spiral centre)
    """
