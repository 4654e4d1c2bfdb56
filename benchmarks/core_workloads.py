"""
The core workloads ``bench_baseline.py`` times in each tree, and the worker that runs them.

Run as a script in a tree's environment (its install first on PYTHONPATH), this is the worker:
it reads one JSON request a line on stdin and answers one JSON line on stdout, so that the
benchmark can time the same workload in two trees alternately, each in its own process:

  {"op": "modules"}                    -> {"modules": {package: file it was imported from}}
  {"op": "setup", "name": N}           -> {"api": the call resolved} (imports, inputs built)
  {"op": "time", "name": N, "repeat": K, "save": PATH or null}
                                       -> {"cpu": [K CPU times], "wall": [K wall times]} (s);
                                          the first call's results saved to PATH
                                          (``numpy.savez``) when given

Each workload calls an API present in both trees: where the refactor moves one, ``_resolve``
tries the new location first, then the old one, and says which it used.
"""

import json
import math
import os
import sys
import time

import numpy as np

#: Head speed limit (m/s) of the path head-speed workload (the planner's default).
SPEED_LIMIT_M_S = 2.0


def meander(n_vertices, length=500.0):
    """Return a smooth 500 m winding polyline, curvature up to ~0.2 / m, of n_vertices points."""
    t = np.linspace(0.0, 1.0, n_vertices)
    x = length * t
    y = 8.0 * np.sin(2.0 * math.pi * 12.0 * t) + 3.0 * np.sin(2.0 * math.pi * 31.0 * t)
    return np.stack([x, y], axis=-1)


def readme_circle(n=801):
    """Return the README's path: 1.3 turns of a 10 m circle from the origin, heading +x."""
    theta = 2.6 * math.pi * np.arange(n) / (n - 1)
    return np.stack([10.0 * np.sin(theta), 10.0 - 10.0 * np.cos(theta)], axis=-1)


def place_function(route, heads, links):
    """
    Return (name, call) placing the chain on a Route: the new API if it takes one, else the old.

    New: ``dragon_kinematics.chain.place_chain(route, heads, links)``; old:
    ``dragon_kinematics.route_chain.place_on_route``.  The new one is detected by calling it.
    """
    try:
        from dragon_kinematics.chain import place_chain
        place_chain(route, heads, links)
        return 'chain.place_chain', lambda: place_chain(route, heads, links)
    except (ImportError, AttributeError, TypeError, ValueError):
        from dragon_kinematics.route_chain import place_on_route
        return 'route_chain.place_on_route', lambda: place_on_route(route, heads, links)


def route_speed_function():
    """Return (name, max_head_speed_on_route): dragon_planner.head_speed's, else path_speed's."""
    try:
        from dragon_planner.head_speed import max_head_speed_on_route
        return 'head_speed.max_head_speed_on_route', max_head_speed_on_route
    except ImportError:
        from dragon_planner.path_speed import max_head_speed_on_route
        return 'path_speed.max_head_speed_on_route', max_head_speed_on_route


def _state(value):
    return {'positions': value.positions, 'speeds': value.speeds}


def _contest_table():
    from dragon_kinematics.scenarios import coil_in
    times = np.arange(0.0, 301.0)
    return 'scenarios.coil_in().state', lambda: coil_in().state(times), _state


def _turnaround_table():
    from dragon_kinematics.scenarios import turnaround
    times = np.arange(-100.0, 101.0)
    return 'scenarios.turnaround().state', lambda: turnaround().state(times), _state


def _coil_in_limit():
    from dragon_collision.contact_search import coil_in_limit
    return 'contact_search.coil_in_limit', coil_in_limit, lambda r: {
        'time': r.time, 'benches': np.array([r.bench_a, r.bench_b])}


def _pitch_search():
    from dragon_planner.pitch_search import search_pitch
    return 'pitch_search.search_pitch', search_pitch, lambda r: {'pitch': r.pitch}


def _head_speed():
    from dragon_planner.head_speed import max_head_speed
    return 'head_speed.max_head_speed', max_head_speed, lambda r: {
        'head_speed': r.head_speed, 'time': r.time, 'handle': np.array([r.handle_index])}


def _route_build():
    from dragon_kinematics.route import Route
    xy = meander(10000)
    return 'route.Route.from_points', lambda: Route.from_points(xy), lambda r: {
        'length': r.length}


def _route_frame():
    from dragon_kinematics.bench import BenchGeometry
    from dragon_kinematics.route import Route
    route = Route.from_points(meander(10000))
    name, call = place_function(route, [route.length], BenchGeometry().link_lengths())
    return name, call, lambda r: {'positions': r.positions}


def _route_head_speed():
    from dragon_kinematics.bench import BenchGeometry
    from dragon_kinematics.route import Route
    route, geometry = Route.from_points(readme_circle()), BenchGeometry()
    name, function = route_speed_function()
    return name, lambda: function(route, SPEED_LIMIT_M_S, geometry), lambda r: {
        'head_speed': r.head_speed, 'head_s': r.head_s, 'handle': np.array([r.handle_index])}


#: name -> set-up returning (API used, zero-argument call, results of a call as {key: array}).
WORKLOADS = {
    'contest table 224 x 301': _contest_table,
    'turnaround table 224 x 201': _turnaround_table,
    'coil-in limit': _coil_in_limit,
    'pitch search': _pitch_search,
    'head-speed search': _head_speed,
    'route of 10,000 vertices': _route_build,
    'one frame on it (user path)': _route_frame,
    'path head speed, README circle': _route_head_speed,
}
#: The packages whose files the benchmark checks were imported from the tree under test.
PACKAGES = ('dragon_kinematics', 'dragon_collision', 'dragon_planner')


def serve(lines, out):
    """Answer the benchmark's requests (module docstring) until stdin closes."""
    ready = {}
    for line in lines:
        request = json.loads(line)
        op = request['op']
        if op == 'modules':
            answer = {'modules': {name: __import__(name).__file__ for name in PACKAGES}}
        elif op == 'setup':
            api, call, results = WORKLOADS[request['name']]()
            ready[request['name']] = call, results
            answer = {'api': api}
        else:
            call, results = ready[request['name']]
            answer = {'cpu': [], 'wall': []}
            for k in range(request['repeat']):
                cpu, wall = time.process_time(), time.perf_counter()
                value = call()
                answer['cpu'].append(time.process_time() - cpu)
                answer['wall'].append(time.perf_counter() - wall)
                if k == 0 and request.get('save'):
                    np.savez(request['save'], **results(value))
        out.write(json.dumps(answer) + '\n')
        out.flush()


if __name__ == '__main__':
    # Answers on a private copy of stdout; anything a library prints goes to stderr instead.
    answers = os.fdopen(os.dup(sys.stdout.fileno()), 'w')
    os.dup2(sys.stderr.fileno(), sys.stdout.fileno())
    serve(sys.stdin, answers)
