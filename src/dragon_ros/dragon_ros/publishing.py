"""Publishing from work that may still be running while the context shuts down."""

import rclpy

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
