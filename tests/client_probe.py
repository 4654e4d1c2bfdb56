"""
Another robot stack using dragon_client: a script the client tests run as a process of its own.

``python client_probe.py SCENARIO NAMESPACE`` prints one JSON object per line, ``{"check":
NAME, ...}``, with the values it got (arrays as lists) or the error it caught (``error``: the
exception's class name, ``message``, ``seconds`` the call took). Scenarios:

- ``values``: every service and the action of a graph of kinematics and planner nodes;
- ``lossy``: a server that drops answers (tests/lossy_server.py): the first-call resend;
- ``caller_node``: the client on this script's own node, spun by its own executors;
- ``killed``: one long call while the test kills the planner (``ready`` is printed first).
"""

import json
import math
import sys
import threading
import time

from dragon_client import DragonClient, DragonError
import numpy as np

LOOP = np.column_stack((10.0 * np.sin(np.linspace(0.0, 2.6 * math.pi, 800)),
                        10.0 - 10.0 * np.cos(np.linspace(0.0, 2.6 * math.pi, 800))))


def say(check, **values):
    """Print one check's values as a JSON line (numpy arrays and numbers made plain)."""
    def plain(value):
        if isinstance(value, np.ndarray):
            return value.tolist()
        if isinstance(value, (np.integer, np.floating)):
            return value.item()
        if isinstance(value, (list, tuple)):
            return [plain(v) for v in value]
        return value
    print(json.dumps({'check': check, **{k: plain(v) for k, v in values.items()}}), flush=True)


def attempt(check, call, **shown):
    """Run ``call()``; say its result's fields (``shown``: name -> getter) or its error."""
    started = time.monotonic()
    try:
        result = call()
    except DragonError as error:
        say(check, error=type(error).__name__, message=error.message, service=error.service,
            seconds=time.monotonic() - started)
        return None
    say(check, seconds=time.monotonic() - started,
        **{name: get(result) for name, get in shown.items()})
    return result


def values(namespace):
    """Call every service and the action; say the values the test checks independently."""
    started = time.monotonic()
    with DragonClient(namespace) as client:
        say('graph', seconds=client.wait_for_graph(timeout_s=120.0))
        attempt('coil_in_limit', client.coil_in_limit, time=lambda r: r.time,
                bench_a=lambda r: r.bench_a, bench_b=lambda r: r.bench_b,
                positions=lambda r: r.state.positions, since_start=lambda r: (
                    time.monotonic() - started))
        attempt('refused', lambda: client.coil_in_limit(pitch=-1.0))
        attempt('no_contact', lambda: client.coil_in_limit(pitch=10.0, head_speed=100.0),
                contact=lambda r: r.contact, message=lambda r: r.message)
        attempt('too_many_times', lambda: client.get_state(times=np.zeros(21)))
        attempt('search_pitch', client.search_pitch, pitch=lambda r: r.pitch,
                upper=lambda r: r.history_upper, lower=lambda r: r.history_lower)
        attempt('max_head_speed', client.max_head_speed, head_speed=lambda r: r.head_speed,
                handle_index=lambda r: r.handle_index)
        attempt('get_state_table', lambda: client.get_state_table(times=[0.0, 1.0, 2.5]),
                times=lambda r: r.times, x=lambda r: r.x, y=lambda r: r.y,
                shape=lambda r: r.positions.shape)
        attempt('get_state', lambda: client.get_state(times=[2.5]),
                positions=lambda r: r.states[0].positions, yaw=lambda r: r.states[0].yaw,
                time=lambda r: r.states[0].scenario_time)
        attempt('first_contact', lambda: client.first_contact(path=LOOP),
                contact=lambda r: r.contact, time=lambda r: r.time,
                bench_a=lambda r: r.bench_a, bench_b=lambda r: r.bench_b)
        line = [(0.0, 0.0), (200.0, 0.0)]
        attempt('path_head_speed', lambda: client.path_head_speed(path=line, speed_limit=2.0),
                head_speed=lambda r: r.head_speed)
        attempt('set_path', lambda: client.set_path(path=line, head_speed=5.0),
                length=lambda r: r.length, duration=lambda r: r.duration)
        say('on_line', positions=on_path(client, lambda xy: np.abs(xy[:, 1]).max() < 1e-9))
        client.publish_path([(0.0, 0.0), (0.0, 200.0)])   # the same line, up the y axis
        say('published', positions=on_path(client, lambda xy: np.abs(xy[:, 0]).max() < 1e-9))
        action(client)
        say('stats', stats=client.stats())


def on_path(client, there, limit_s=60.0):
    """Return the first frame of ``latest_poses`` for which ``there(positions)`` holds."""
    deadline = time.monotonic() + limit_s
    while time.monotonic() < deadline:
        positions = client.latest_poses(timeout_s=limit_s).positions
        if there(positions):
            return positions
        time.sleep(0.05)
    return None


def action(client):
    """Run a short goal to its end, and cancel a long one after two generations."""
    seen = []
    goal = client.plan_turnaround_action(population=4, generations=2, feedback=seen.append)
    attempt('action', goal.result, total_length=lambda r: r.total_length,
            radii=lambda r: [a.radius for a in r.arcs], feedback=lambda r: len(seen))
    seen = []
    goal = client.plan_turnaround_action(radius_ratio=20.0, population=3, generations=1000,
                                         feedback=seen.append)
    deadline = time.monotonic() + 120.0
    while len(seen) < 2 and time.monotonic() < deadline:
        time.sleep(0.05)
    accepted = goal.cancel()
    try:
        goal.result()
        say('cancel', error=None)
    except DragonError as error:
        best = getattr(error, 'result', None)
        say('cancel', error=type(error).__name__, message=error.message, accepted=accepted,
            generations=[f.generation for f in seen],
            best_arcs=len(best.arcs) if best else None,
            best_generations=len(best.best_fitness) if best else None)


def lossy(namespace):
    """Call tests/lossy_server.py, which drops the answers to requests 1 and 3."""
    with DragonClient(namespace, resend_s=0.5) as client:
        attempt('first', lambda: client.coil_in_limit(timeout_s=60.0), time=lambda r: r.time)
        attempt('second', lambda: client.coil_in_limit(timeout_s=3.0))
        attempt('third', lambda: client.coil_in_limit(timeout_s=60.0), time=lambda r: r.time)
        say('stats', stats=client.stats())


def caller_node(namespace):
    """Use the client on a node of this script's own, spun by its own executors."""
    import rclpy
    from rclpy.executors import MultiThreadedExecutor, SingleThreadedExecutor
    context = rclpy.Context()
    rclpy.init(context=context)
    node = rclpy.create_node('my_stack', context=context)
    executor = MultiThreadedExecutor(num_threads=2, context=context)
    executor.add_node(node)
    spinners = [threading.Thread(target=executor.spin, daemon=True)]
    spinners[0].start()
    client = DragonClient(namespace, node=node)
    attempt('from_main_thread', client.coil_in_limit, time=lambda r: r.time)
    say('executor', still_ours=node.executor is executor, client_node=client.node.get_name())
    # A synchronous call inside a callback of the only thread that could complete it.
    blocked = rclpy.create_node('my_blocked_stack', context=context)
    single = SingleThreadedExecutor(context=context)
    single.add_node(blocked)
    inside = DragonClient(namespace, node=blocked)
    done = threading.Event()

    def in_callback():
        timer.cancel()
        attempt('inside_callback', lambda: inside.coil_in_limit(timeout_s=60.0))
        done.set()
    timer = blocked.create_timer(0.1, in_callback)
    spinners.append(threading.Thread(target=single.spin, daemon=True))
    spinners[1].start()
    done.wait(120.0)
    for closing in (inside, client):
        closing.close()
    executor.shutdown()
    single.shutdown()
    # Out of rclpy before the interpreter ends: a daemon thread still in an executor's wait at
    # exit aborted the process ("terminate called without an active exception").
    for spinner in spinners:
        spinner.join(timeout=10.0)
    for own in (blocked, node):
        own.destroy_node()
    rclpy.try_shutdown(context=context)


def killed(namespace):
    """Make one long search while the test kills the planner: the error, not a hang."""
    with DragonClient(namespace) as client:
        client.wait_for_graph(timeout_s=120.0, servers=('planner',))
        client.coil_in_limit()   # the client's first answer: no resend of the long call
        say('ready')
        attempt('killed', lambda: client.search_pitch(method='bisection', tolerance=1e-12,
                                                      timeout_s=600.0))


if __name__ == '__main__':
    {'values': values, 'lossy': lossy, 'caller_node': caller_node,
     'killed': killed}[sys.argv[1]](sys.argv[2])
