"""
Budgets of a request: its work and peak memory estimated from its arguments, checked up front.

A request must end within a time bound and must not hold more memory than a budget; one that
cannot fit is refused before it starts, with what it would need, what the budget is and what to
lower (``OverBudget``, a ValueError, so every node already answers it as a refusal).

Unit of work: the placement, one handle placed at one time (``chain.place_chain`` and the exact
speeds, ``Scenario.state``).  Whatever else a computation does is counted in placements too,
through cost ratios measured on this code (a ratio holds across machines; the tests and
``docs/budgets.md`` name them).  What a placement costs in seconds depends on the machine: a
node measures its throughput once (``measure_throughput``: chains of the turnaround motion,
the slowest path of the cores, best of three), so the time verdict scales with the machine it
runs on.  A time budget of T seconds admits T x throughput placements.

The throughput errs on the fast side on purpose: the best of three runs, and never below
``THROUGHPUT_FLOOR`` (a machine five times slower than the one the figures come from, the
slowest the project supports, ``tests/liveness.py``).  A measurement taken while other
processes load the machine must not refuse for the node's lifetime what a quiet moment serves;
an estimate that is too optimistic only leaves the request to its time bound, which now stops
it within a checkpoint.

Peak memory is counted in bytes: ``PLACEMENT_BYTES`` per placement of a chunk being built, plus
what a computation keeps.  The estimates are those of the work the request's own numbers imply
(a grid, a window, a count of evaluations); the work a search adapts as it goes (halving around
a near contact, a root finder's steps) is not foreseeable, and is bounded by the time bound and
the cooperative stop (``interrupt``) instead.  No rclpy here.
"""

from dataclasses import dataclass
import functools
import time

import numpy as np

__all__ = ['Budget', 'check', 'Estimate', 'measure_throughput', 'OverBudget',
           'PLACEMENT_BYTES', 'state_budget', 'state_estimate']

#: Handle placements per second taken at least (1/s): ~1.5e6 measured here, five times slower.
THROUGHPUT_FLOOR = 3e5
#: Peak bytes per handle and time while a ChainState is built (positions, tangents, speeds and
#: the Newton's work arrays of one chunk of <= 1024 times; measured 232-236 B).
PLACEMENT_BYTES = 240.0
#: Cost of a DragonState message per handle and time, in placements: one Pose and one Vector3
#: object each (measured 12-13 us against 0.4-0.55 us a placement on the coil-in) and its bytes.
STATE_MESSAGE_PLACEMENTS = 30.0
STATE_MESSAGE_BYTES = 540.0
#: The same for the flat table (array blocks, ~1 us and 170 B per handle and time).
TABLE_PLACEMENTS = 3.0
TABLE_BYTES = 170.0
#: The kinematics node's budget of one state request: it answers on its executor (no worker,
#: no time bound), so a request must stay short: 1 s of this machine's placements, 256 MiB.
STATE_SECONDS = 1.0
STATE_BYTES = 256 * 2 ** 20


class OverBudget(ValueError):
    """A request whose estimated work or memory exceeds its budget (refused up front)."""


@dataclass(frozen=True)
class Budget:
    """
    What one request may use: ``seconds`` (s) at ``placements_per_s``, and ``memory`` (bytes).

    Parameters
    ----------
    seconds : float
        The time bound (s).
    memory : float
        The peak memory allowed (bytes).
    placements_per_s : float
        The machine's measured throughput (1/s, ``measure_throughput``).
    seconds_source, memory_source : str
        Where the limits come from, named in a refusal (e.g. 'request_timeout_s').

    """

    seconds: float
    memory: float
    placements_per_s: float
    seconds_source: str = 'the time bound'
    memory_source: str = 'the memory budget'

    def seconds_for(self, placements):
        """Seconds (s) ``placements`` take at the measured throughput."""
        return float(placements) / self.placements_per_s


@dataclass(frozen=True)
class Estimate:
    """
    Work (placements) and peak ``memory`` (bytes) of a request, what is counted and a hint.

    Parameters
    ----------
    placements : float
        The work, in handle placements.
    memory : float
        The peak memory (bytes).
    what : str
        The work in words ('a grid of 400001 head positions x 224 handles').
    hint : str
        Which of the request's fields make it smaller ('lower speed_limit ...').

    """

    placements: float
    memory: float
    what: str
    hint: str


def _size(n_bytes):
    if n_bytes >= 2 ** 30:
        return '%.3g GB' % (n_bytes / 2 ** 30)
    return '%.3g MB' % (n_bytes / 2 ** 20)


def check(name, estimate, budget):
    """
    Return the estimated seconds of ``estimate``; raise OverBudget if it does not fit.

    Parameters
    ----------
    name : str
        The request (e.g. 'max_head_speed'), named in the refusal.
    estimate : Estimate
        What the request needs.
    budget : Budget
        What it may use.

    Returns
    -------
    float
        The estimated seconds (s) at the budget's throughput.

    Raises
    ------
    OverBudget
        The work takes longer than ``budget.seconds`` or the memory exceeds ``budget.memory``.

    Examples
    --------
    >>> budget = Budget(10.0, 2 ** 30, 1e6, 'request_timeout_s', 'request_memory_mb')
    >>> check('demo', Estimate(2e6, 2 ** 20, '2e6 placements', 'ask less'), budget)
    2.0
    >>> try:
    ...     check('demo', Estimate(5e7, 2 ** 20, '5e7 placements', 'ask less'), budget)
    ... except OverBudget as refusal:
    ...     print(str(refusal)[:58])
    demo would need about 50 s and 1 MB (5e7 placements); the

    """
    seconds = budget.seconds_for(estimate.placements)
    if seconds > budget.seconds or estimate.memory > budget.memory:
        raise OverBudget(
            '%s would need about %.3g s and %s (%s); the budget is %.3g s (%s, at %.3g handle '
            'placements/s measured on this machine) and %s (%s): %s' % (
                name, seconds, _size(estimate.memory), estimate.what, budget.seconds,
                budget.seconds_source, budget.placements_per_s, _size(budget.memory),
                budget.memory_source, estimate.hint))
    return seconds


def measure_throughput(repeats=3, frames=128):
    """
    Measure the handle placements per second on this machine: the turnaround chain, best of runs.

    Parameters
    ----------
    repeats : int
        Runs (about 20 ms each here); the fastest counts.
    frames : int
        Times spread over the contest window, all 224 handles placed at each.

    Returns
    -------
    float
        Placements per second (1/s), never below ``THROUGHPUT_FLOOR`` (module docstring).

    """
    from .scenarios import turnaround
    scenario = turnaround(head_speed=1.0)
    times = np.linspace(-100.0, 100.0, frames)
    runs = []
    for _ in range(repeats):
        started = time.perf_counter()
        state = scenario.state(times)
        runs.append(time.perf_counter() - started)
    return max(state.positions.shape[0] * frames / max(min(runs), 1e-9), THROUGHPUT_FLOOR)


@functools.lru_cache(maxsize=None)
def state_budget():
    """Return the budget of one kinematics state request (STATE_SECONDS, STATE_BYTES)."""
    return Budget(STATE_SECONDS, STATE_BYTES, measure_throughput(),
                  "the state services' %g s" % STATE_SECONDS,
                  "the state services' %s" % _size(STATE_BYTES))


def state_estimate(n_times, n_handles, table):
    """
    Estimate a state request: ``n_times`` x ``n_handles`` placements and their messages.

    Parameters
    ----------
    n_times, n_handles : int
        Times asked for and handles of the chain.
    table : bool
        The flat GetStateTable response (else GetState: one message per time).

    Returns
    -------
    Estimate

    """
    cost, size = ((TABLE_PLACEMENTS, TABLE_BYTES) if table
                  else (STATE_MESSAGE_PLACEMENTS, STATE_MESSAGE_BYTES))
    n = float(n_times) * float(n_handles)
    return Estimate(n * cost, n * (PLACEMENT_BYTES + size),
                    '%d times x %d handles' % (n_times, n_handles),
                    'ask for fewer times per request or a shorter chain (n_benches)')
