"""
Liveness bounds for tests: how long to wait before an answer that has not come is a hang.

No test verdict may depend on the machine's speed, so a time bound in a test is never a speed
target (those live in ``benchmarks/``, as ratios). A bound here is at least ``MARGIN`` (20) times
the expected duration on a machine ``SLOW_MACHINE`` (5) times slower than the one the README's
figures come from; when the calibration measured in this process says this machine is slower
still, the bound grows with it. Waiting long costs nothing when things work: every wait returns
as soon as its answer is there.

The calibration is the coil-in table of 224 handles x 301 times, a pure numpy core call the README
times at ``REFERENCE_S`` (15 ms); it is timed once per process, best of three.
"""

import functools
import time

__all__ = ['liveness_s', 'slowdown', 'MARGIN', 'REFERENCE_S', 'SLOW_MACHINE']

MARGIN = 20.0
SLOW_MACHINE = 5.0
REFERENCE_S = 0.015


@functools.lru_cache(maxsize=None)
def slowdown():
    """Return this machine's slowness against the README's, measured now; >= SLOW_MACHINE."""
    import numpy as np
    try:
        from dragon_kinematics.scenarios import coil_in
    except ImportError:  # the workspace is not built: assume the slow machine
        return SLOW_MACHINE
    scenario = coil_in()
    times = np.linspace(0.0, 300.0, 301)
    best = float('inf')
    for _ in range(3):
        started = time.perf_counter()
        scenario.state(times)
        best = min(best, time.perf_counter() - started)
    return max(SLOW_MACHINE, best / REFERENCE_S)


def liveness_s(expected_s):
    """
    Liveness bound (s) for work expected to take ``expected_s`` on the README's machine.

    Examples
    --------
    >>> liveness_s(1.0) >= MARGIN * SLOW_MACHINE
    True
    """
    return MARGIN * expected_s * slowdown()
