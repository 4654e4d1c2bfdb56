"""
The contact searches stop when asked: coil-in limit, earliest contact, least clearance.

Judged by the exception (``Interrupted`` with the reason), never by the clock: the stop check
counts its polls; a search polls many times, and a stop requested from another thread while it
is inside ends it at that poll (``dragon_kinematics.interrupt``; the checks:
tests/stop_checks.py).
"""

from dragon_collision.contact_search import coil_in_limit, earliest_contact, min_clearance_over
from dragon_kinematics.scenarios import coil_in, turnaround
from stop_checks import assert_stoppable


def test_the_coil_in_limit_stops():
    assert_stoppable(coil_in_limit, 20)


def test_the_earliest_contact_search_stops_in_its_coarse_pass_and_its_halving():
    assert_stoppable(lambda: earliest_contact(coil_in(), 0.0, 420.0), 20)


def test_the_least_clearance_search_stops():
    assert_stoppable(lambda: min_clearance_over(turnaround(), -10.0, 60.0), 20)
