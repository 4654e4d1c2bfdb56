"""wait_handed_out: a MultiThreadedExecutor's queued callbacks are done before its shutdown."""

from concurrent.futures import ThreadPoolExecutor
import threading
import time


def test_the_work_handed_to_the_threads_is_done_when_it_returns(context):
    """Slow timer callbacks in one exclusive group: every handed-out task is done after it."""
    import rclpy
    from rclpy.executors import MultiThreadedExecutor
    from dragon_ros.rclpy_private import wait_handed_out
    node = rclpy.create_node('wait_handed_out_test', context=context)
    executor = MultiThreadedExecutor(num_threads=2, context=context)
    running = threading.Event()

    def slow():
        running.set()
        time.sleep(0.05)
    timers = [node.create_timer(0.001, slow) for _ in range(3)]
    executor.add_node(node)
    try:
        while not running.is_set():
            executor.spin_once(timeout_sec=0.1)
        executor.spin_once(timeout_sec=0.0)       # more tasks queued behind the running one
        with executor._tasks_lock:
            handed = [task for task, *_ in executor._tasks]
        assert handed and not all(task.done() for task in handed)
        assert wait_handed_out(executor, 5.0)
        assert all(task.done() for task in handed)
    finally:
        for timer in timers:
            node.destroy_timer(timer)
        executor.shutdown()
        node.destroy_node()


def test_a_thread_that_never_ends_is_waited_for_only_until_the_bound():
    from dragon_ros.rclpy_private import wait_handed_out

    class Pooled:
        _executor = ThreadPoolExecutor(max_workers=2)
    release = threading.Event()
    Pooled._executor.submit(release.wait)
    try:
        started = time.monotonic()
        assert not wait_handed_out(Pooled(), 0.1)
        assert 0.1 <= time.monotonic() - started < 5.0
    finally:
        release.set()
        Pooled._executor.shutdown(wait=True)
    assert wait_handed_out(Pooled(), 0.1)        # a pool shut down runs nothing
    assert wait_handed_out(object(), 0.1)        # no pool: nothing to wait for
