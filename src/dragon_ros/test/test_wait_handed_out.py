"""wait_handed_out: a MultiThreadedExecutor's queued callbacks are done before its shutdown."""

import threading
import time


def test_the_tasks_handed_to_the_threads_finish_before_it_returns(context):
    """Slow timer callbacks in one exclusive group: every task is done once it returns True."""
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
        assert wait_handed_out(executor, 5.0)
        with executor._tasks_lock:
            assert all(task.done() for task, *_ in executor._tasks)
    finally:
        for timer in timers:
            node.destroy_timer(timer)
        executor.shutdown()
        node.destroy_node()


def test_a_task_that_never_ends_is_waited_for_only_until_the_bound():
    from rclpy.task import Future
    from dragon_ros.rclpy_private import wait_handed_out

    class Stuck:
        _tasks, _tasks_lock = [(Future(), None, None)], threading.Lock()
    started = time.monotonic()
    assert not wait_handed_out(Stuck(), 0.05)
    assert 0.05 <= time.monotonic() - started < 5.0
    assert wait_handed_out(object(), 0.05)      # no task list: nothing to wait for
