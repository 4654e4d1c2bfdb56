"""
The recorder's last work at a stop: take what DDS already delivered before the bag closes.

After the first SIGINT / SIGTERM (``dragon_ros.node_runner`` calls the node's ``finish``) the
readers may still hold messages DDS delivered: a writer that is gone resends nothing, so they are
taken now, or never.
"""

import time

from dragon_ros.rclpy_private import take_pending

from .recorder_settings import DRAIN_LIMIT_S

__all__ = ['drain']


def drain(node, executor, hurry, idle_s=0.05, limit_s=DRAIN_LIMIT_S):
    """
    Spin until no message came for ``idle_s``: take what DDS holds; return how many.

    Gives up when ``hurry`` is set (a second SIGINT / SIGTERM: the supervisor sends its SIGTERM
    before it escalates to SIGKILL, about 3.8 s after its SIGINT, and the bag must be closed
    before that), or at the first spin without a message after ``limit_s``: a backlog that
    keeps coming (a restarted recorder catching up on transient-local histories) is taken
    until the second signal.
    """
    start = count = node.messages_received
    last = time.monotonic()
    deadline = last + limit_s
    empty = 0
    # Idle is judged by the clock and by two empty spins in a row, not by either alone: a spin may
    # run the flush timer instead, and on a loaded machine that one spin can outlast idle_s.
    while executor.context.ok() and not hurry.is_set():
        executor.spin_once(timeout_sec=idle_s)
        now = time.monotonic()
        if node.messages_received != count:
            count, last, empty = node.messages_received, now, 0
            continue
        empty += 1
        if (now - last >= idle_s and empty >= 2) or now >= deadline:
            break
    # An idle-looking executor may only have run timers: take what the readers still hold.
    for subscription in list(getattr(node, 'drained_subscriptions', ())):
        if not executor.context.ok():
            break
        take_pending(subscription, hurry)
    return node.messages_received - start
