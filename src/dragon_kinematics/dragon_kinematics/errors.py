"""The one error of the kinematics core: a chain that cannot be placed on its path."""

__all__ = ['ChainError']


class ChainError(ValueError):
    """The chain cannot be placed (head beyond the path, no point behind at the chord...)."""
