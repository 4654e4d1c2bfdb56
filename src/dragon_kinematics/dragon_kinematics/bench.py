"""
Bench geometry of the dragon: lengths, width and handle hole positions.

All lengths are in metres. Handle k (k = 0 ... n_benches) is the front handle of bench k; the
last handle (k = n_benches) is the rear handle of the tail bench.
"""

from dataclasses import dataclass

import numpy as np

from . import contest
from .arguments import positive


@dataclass(frozen=True)
class BenchGeometry:
    """
    Geometry of the benches (m).

    Bench 0 is the head bench (``head_length``), benches 1 ... n_benches-1 are body and tail
    benches (``body_length``). The two handle holes of every bench are centred ``hole_offset``
    from its ends, so consecutive handles are ``length - 2 * hole_offset`` apart.

    The contest's benches: handles 3.41 - 2 x 0.275 = 2.86 m apart on the head bench,
    2.20 - 2 x 0.275 = 1.65 m on the others.

    >>> geometry = BenchGeometry()
    >>> geometry.n_benches, geometry.n_handles, geometry.link_lengths()[:3].round(12)
    (223, 224, array([2.86, 1.65, 1.65]))
    >>> BenchGeometry(hole_offset=1.2).validate()  # doctest: +ELLIPSIS
    Traceback (most recent call last):
        ...
    ValueError: hole_offset 1.2 leaves no handle spacing on a bench of body_length 2.2 ...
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
        """
        Check the geometry and return it.

        Raises ValueError when a length is not finite or not positive, when the holes do not fit
        on a bench (2 * hole_offset >= length) or when there is not at least one bench.
        """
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
