"""
Holding a new publisher's first message until the readers that must see it have matched.

A reader can only receive from a writer it has matched, and on a loaded machine discovery between
two processes can take seconds (a lost announcement waits for the next periodic one). A count of
matched readers is not enough to know that the *right* readers are there: any other subscriber
(a test's, a user's ``ros2 topic echo``) makes up the number while the recorder is still
unmatched, and the bag then misses the start. So the hold can name the readers it waits for.

An adapter module (it reads the ROS graph of a node); ``DiscoveryHold.holding`` is called from the
publishing timer, so it only reads the graph cache and the matched count, both cheap.
"""

import time

__all__ = ['DiscoveryHold', 'qualified_name', 'SETTLE_S', 'HOLD_MAX_S', 'WAIT_MAX_S']

SETTLE_S = 0.5    # the matched count has not changed for this long: discovery has settled
HOLD_MAX_S = 6.0  # longest hold when no reader is required
WAIT_MAX_S = 30.0  # longest hold for required readers (then start anyway, with a warning)


def qualified_name(name, namespace):
    """
    Return the fully qualified node name of ``name`` ('recorder' or '/dragon/recorder').

    >>> qualified_name('recorder', '/dragon'), qualified_name('/x/recorder', '/dragon')
    ('/dragon/recorder', '/x/recorder')
    >>> qualified_name('recorder', '/')
    '/recorder'
    """
    if name.startswith('/'):
        return name
    return namespace.rstrip('/') + '/' + name


class DiscoveryHold:
    """
    Whether a publisher's first message must still wait for discovery.

    Parameters
    ----------
    node : rclpy.node.Node
        The publisher's node (its graph cache is read).
    publisher : rclpy.publisher.Publisher
        The publisher whose matched subscriptions are counted.
    hold_s : float
        Hold for at least this long (s) after the start.
    min_readers : int
        Hold until at least this many subscriptions have matched.
    readers : sequence of str
        Node names (relative to the node's namespace, or absolute) that must each have a matched
        subscription on the topic.

    """

    def __init__(self, node, publisher, hold_s, min_readers=0, readers=()):
        self._node, self._publisher = node, publisher
        self._hold_s, self._min_readers = hold_s, min_readers
        self.readers = frozenset(qualified_name(r, node.get_namespace()) for r in readers)
        now = time.monotonic()
        self._start = self._changed = now
        self._count = -1
        self.done = False
        self.warning = None

    def missing(self):
        """Return the required readers the graph does not show on the topic yet (sorted)."""
        if not self.readers:
            return []
        seen = {qualified_name(info.node_name, info.node_namespace) for info in
                self._node.get_subscriptions_info_by_topic(self._publisher.topic_name)}
        return sorted(self.readers - seen)

    def holding(self):
        """
        Return True while the first message must wait; False from the first False on.

        Waits at least ``hold_s``, then until the matched count has not changed for SETTLE_S,
        every reader the graph shows has matched, at least ``min_readers`` have and every
        required reader is among them; at most HOLD_MAX_S, or WAIT_MAX_S with required readers
        (``warning`` then says what was missing).
        """
        if self.done:
            return False
        now = time.monotonic()
        count = self._publisher.get_subscription_count()
        if count != self._count:
            self._count, self._changed = count, now
        since_start = now - self._start
        # Readers the graph already shows but the publisher has not matched yet: keep holding.
        pending = self._node.count_subscribers(self._publisher.topic_name) > count
        missing = self.missing()
        ready = (since_start >= self._hold_s and now - self._changed >= SETTLE_S
                 and not pending and count >= self._min_readers and not missing)
        required = self._min_readers > 0 or bool(self.readers)
        limit = WAIT_MAX_S if required else HOLD_MAX_S
        if not ready and since_start < limit:
            return True
        if not ready and required:
            self.warning = ('started after waiting %.0f s with %d matched subscribers (%d '
                            'requested)%s' % (limit, count, self._min_readers, ', without %s'
                                              % ', '.join(missing) if missing else ''))
        self.done = True
        return False
