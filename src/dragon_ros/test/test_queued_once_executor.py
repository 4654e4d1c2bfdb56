"""
QueuedOnceExecutor: a callback waiting for a pool thread is handed to the pool once.

rclpy 7.1.6's MultiThreadedExecutor yields a task that has not started again on every spin, and
queues it again each time (rclpy #1452); the node's timers then stalled for up to seconds
whenever a subscription got a message. Here the only pool thread is held busy, so the handler
of a message stays queued while the executor spins: it must be submitted once, and run once
when the thread is free. A coroutine callback that suspends on a future is resumed (handed out
again) once the future is done.
"""

import threading

from liveness import liveness_s


def _spin_until(executor, done, seconds):
    import time
    deadline = time.monotonic() + seconds
    while not done() and time.monotonic() < deadline:
        executor.spin_once(timeout_sec=0.05)
    return done()


def _counting_submits(executor):
    """Count what the executor hands its pool, by the callable's argument (the handler)."""
    counts = {}
    submit = executor._executor.submit

    def counted(fn, *args):
        key = args[0] if args else fn
        counts[key] = counts.get(key, 0) + 1
        return submit(fn, *args)
    executor._executor.submit = counted
    return counts


def test_a_message_waiting_for_the_busy_pool_is_queued_once_and_taken_once(context):
    import rclpy
    from std_msgs.msg import String
    from dragon_ros.rclpy_private import QueuedOnceExecutor
    node = rclpy.create_node('queued_once_test', context=context)
    executor = QueuedOnceExecutor(num_threads=2, context=context)
    executor._executor._max_workers = 1     # one thread, held busy below
    release = threading.Event()
    executor._executor.submit(release.wait)
    counts = _counting_submits(executor)
    heard = []
    node.create_subscription(String, 'queued_once', heard.append, 10)
    publisher = node.create_publisher(String, 'queued_once', 10)
    executor.add_node(node)
    try:
        publisher.publish(String(data='one'))
        for _ in range(20):                  # the handler is yielded again and again meanwhile
            executor.spin_once(timeout_sec=0.02)
        assert heard == []                  # the pool thread is still held
        assert counts and max(counts.values()) == 1, counts
        release.set()
        assert _spin_until(executor, lambda: heard, liveness_s(5.0))
        for _ in range(10):
            executor.spin_once(timeout_sec=0.02)
        assert [m.data for m in heard] == ['one']
    finally:
        release.set()
        executor.shutdown()
        node.destroy_node()


def test_a_coroutine_callback_suspended_on_a_future_is_resumed(context):
    import rclpy
    from rclpy.task import Future
    from dragon_ros.rclpy_private import QueuedOnceExecutor
    node = rclpy.create_node('queued_once_coroutine_test', context=context)
    executor = QueuedOnceExecutor(num_threads=2, context=context)
    answer, results = Future(executor=executor), []

    async def waits():
        timer.cancel()
        results.append(await answer)
    timer = node.create_timer(0.01, waits)
    executor.add_node(node)
    try:
        assert _spin_until(executor, lambda: timer.is_canceled(), liveness_s(5.0))
        threading.Timer(0.1, answer.set_result, args=(42,)).start()
        assert _spin_until(executor, lambda: results, liveness_s(5.0))
        assert results == [42]
    finally:
        executor.shutdown()
        node.destroy_node()
