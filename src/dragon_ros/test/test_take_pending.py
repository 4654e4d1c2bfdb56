"""take_pending empties a reader without the executor, calling each callback as rclpy would."""

import threading

import pytest


@pytest.mark.parametrize('with_info', [False, True])
def test_every_acknowledged_message_reaches_the_callback(context, with_info):
    import rclpy
    from rclpy.duration import Duration
    from rclpy.qos import QoSProfile
    from std_msgs.msg import UInt32
    from dragon_ros.rclpy_private import take_pending
    node = rclpy.create_node('take_pending_test', context=context)
    got = []
    if with_info:
        def callback(msg, info):
            got.append((msg.data, info['publication_sequence_number']))
    else:
        def callback(msg):
            got.append((msg.data, None))
    try:
        qos = QoSProfile(depth=100)
        subscription = node.create_subscription(UInt32, 'counter', callback, qos)
        publisher = node.create_publisher(UInt32, 'counter', qos)
        for i in range(50):
            publisher.publish(UInt32(data=i))
        assert publisher.wait_for_all_acked(Duration(seconds=30))
        # Nothing spins: the messages sit in the reader until taken here.
        assert take_pending(subscription, threading.Event()) == 50
        assert [d for d, _ in got] == list(range(50))
        if with_info:
            assert [s for _, s in got] == list(range(1, 51))
        assert take_pending(subscription, threading.Event()) == 0
        hurry = threading.Event()
        hurry.set()
        publisher.publish(UInt32(data=99))
        assert publisher.wait_for_all_acked(Duration(seconds=30))
        assert take_pending(subscription, hurry) == 0   # a second signal: nothing more taken
    finally:
        node.destroy_node()
