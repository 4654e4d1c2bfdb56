"""
Bench geometry of the dragon: lengths, width and handle holes (m); handle k fronts bench k.

Design notes: docs/kinematics.md#bench
"""

from dataclasses import dataclass

import numpy as np

from . import contest
from .arguments import positive

__all__ = ['BenchGeometry']


@dataclass(frozen=True)
class BenchGeometry:
    """
    Geometry of the benches (m); defaults are the contest's, ``validate`` checks them.

    >>> BenchGeometry().n_handles, BenchGeometry().link_lengths()[:3].round(12)  # 3.41, 2.2 - 0.55
    (224, array([2.86, 1.65, 1.65]))

    Parameters
    ----------
    head_length, body_length : float
        Length (m) of bench 0, the head bench, and of each of benches 1 ... n_benches - 1.
    width : float
        Width (m) of every bench.
    hole_offset : float
        Distance (m) from a bench end to the centre of its handle hole: consecutive handles
        are ``length - 2 * hole_offset`` apart.
    n_benches : int
        Number of benches; ``n_handles`` = n_benches + 1.

    """

    head_length: float = contest.HEAD_BENCH_LENGTH_M
    body_length: float = contest.BODY_BENCH_LENGTH_M
    width: float = contest.BENCH_WIDTH_M
    hole_offset: float = contest.HANDLE_OFFSET_M
    n_benches: int = contest.N_BENCHES

    @property
    def n_handles(self) -> int:
        """Return the number of handles (n_benches + 1)."""
        return self.n_benches + 1

    def validate(self) -> 'BenchGeometry':
        """Check the geometry (ValueError: docs/kinematics.md#bench) and return it."""
        for name in ('head_length', 'body_length', 'width', 'hole_offset'):
            positive(name, getattr(self, name))
        if isinstance(self.n_benches, bool) or not isinstance(self.n_benches, (int, np.integer)):
            raise ValueError(f'n_benches must be an integer, got {self.n_benches!r}')
        if self.n_benches < 1:
            raise ValueError(f'n_benches must be at least 1, got {self.n_benches}')
        for name in ('head_length', 'body_length'):
            if 2.0 * self.hole_offset >= getattr(self, name):
                raise ValueError(
                    f'hole_offset {self.hole_offset} leaves no handle spacing on a bench of '
                    f'{name} {getattr(self, name)} (need 2 * hole_offset < length)')
        return self

    def bench_lengths(self) -> np.ndarray:
        """Return the bench lengths (m), shape (n_benches,), head bench first."""
        self.validate()
        lengths = np.full(self.n_benches, float(self.body_length))
        lengths[0] = float(self.head_length)
        return lengths

    def link_lengths(self) -> np.ndarray:
        """Return the handle-to-handle distances (m), shape (n_benches,): [2.86, 1.65, ...]."""
        return self.bench_lengths() - 2.0 * float(self.hole_offset)
