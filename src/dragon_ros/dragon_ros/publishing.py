"""Publishing from work that may still be running while the context shuts down, and at the end."""

import time

import rclpy
from rclpy.duration import Duration

from .rclpy_private import RCLError


def publish(node, publisher, msg):
    """
    Publish ``msg`` (a message or serialized bytes); return whether it was sent.

    The nodes destroy themselves before rclpy shuts down (``dragon_ros.signals``), but a worker
    thread (the planner's, for a request still running at SIGINT) can publish after that;
    publishing then fails with RCLError. That is the normal end of the process, not an error: the
    message is dropped. Any other failure is raised.
    """
    try:
        publisher.publish(msg)
        return True
    except RCLError:
        if rclpy.ok(context=node.context):
            raise
        return False


#: How long a stopping node waits for its readers to acknowledge what it published (s).
ACK_WAIT_S = 2.0


def wait_acked(publishers, hurry, limit_s=ACK_WAIT_S):
    """
    Wait until every reliable reader acknowledged what ``publishers`` sent; return whether all did.

    Called when a node stops: a frame published just before SIGINT may still be on its way to a
    slow reader (a recorder on a loaded machine), and once the writer is gone DDS resends nothing.
    At most ``limit_s`` seconds in all; ``hurry`` (a threading.Event-like, a second signal) cuts
    it short.
    """
    deadline = time.monotonic() + limit_s
    for publisher in publishers:
        while not hurry.is_set():
            left = deadline - time.monotonic()
            if left <= 0.0:
                return False
            if publisher.wait_for_all_acked(Duration(seconds=min(left, 0.1))):
                break
        else:
            return False
    return True
