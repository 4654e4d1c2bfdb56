"""DiscoveryHold on a fake graph and a fake clock: which readers release the first message."""

from types import SimpleNamespace

from dragon_ros import discovery_hold
from dragon_ros.discovery_hold import DiscoveryHold, HOLD_MAX_S, SETTLE_S, WAIT_MAX_S
import pytest


class FakeGraph:
    """A node and a publisher: ``shown`` the graph's readers, ``matched`` the publisher's."""

    def __init__(self):
        self.shown, self.matched = [], 0
        self.topic_name = '/dragon/handle_poses'

    def get_namespace(self):
        return '/dragon'

    def get_subscriptions_info_by_topic(self, topic):
        assert topic == self.topic_name
        return [SimpleNamespace(node_name=n.rsplit('/', 1)[1], node_namespace=n.rsplit('/', 1)[0])
                for n in self.shown]

    def count_subscribers(self, topic):
        return len(self.shown)

    def get_subscription_count(self):
        return self.matched


@pytest.fixture
def clock(monkeypatch):
    now = [100.0]
    monkeypatch.setattr(discovery_hold.time, 'monotonic', lambda: now[0])
    return now


def _show(graph, *names, matched=None):
    graph.shown = list(names)
    graph.matched = len(names) if matched is None else matched


def test_another_subscriber_does_not_stand_in_for_a_named_reader(clock):
    graph = FakeGraph()
    hold = DiscoveryHold(graph, graph, hold_s=0.1, min_readers=2,
                         readers=('collision', 'recorder'))
    _show(graph, '/dragon/collision', '/test/observer')   # two matched, but not the recorder
    for _ in range(10):
        clock[0] += SETTLE_S
        assert hold.holding()
    assert hold.missing() == ['/dragon/recorder']
    _show(graph, '/dragon/collision', '/test/observer', '/dragon/recorder', matched=2)
    clock[0] += SETTLE_S
    assert hold.holding()                                  # shown, not matched yet
    graph.matched = 3
    assert hold.holding()                                  # matched just now: settling
    clock[0] += SETTLE_S
    assert not hold.holding() and hold.warning is None
    assert not hold.holding()                              # released for good


def test_without_requirements_it_releases_once_discovery_settles(clock):
    graph = FakeGraph()
    hold = DiscoveryHold(graph, graph, hold_s=2.0)
    assert hold.holding()
    clock[0] += 2.0
    assert not hold.holding()


def test_a_reader_that_never_comes_is_waited_for_at_most_the_limit(clock):
    graph = FakeGraph()
    hold = DiscoveryHold(graph, graph, hold_s=0.1, readers=('/elsewhere/recorder',))
    clock[0] += HOLD_MAX_S + 1.0
    assert hold.holding()                  # a named reader is waited for beyond HOLD_MAX_S
    clock[0] += WAIT_MAX_S
    assert not hold.holding()
    assert '/elsewhere/recorder' in hold.warning
