"""
What each node of the start script's graph is started with: its command line and parameters.

``node_specs(args, ...)`` turns the parsed options into one ``ChildSpec`` per node (installed
executable, namespace, parameter files). Layers, later winning: the shared dragon.yaml, each
``--params FILE`` in order, then a generated file that repeats the user's values for the node
followed by the options' (``--scenario``, ``-p NODE.PARAM:=VALUE`` ...): rcl's own precedence
would let the shared file's per-node sections beat a ``-p`` (see ``params_layers``).
"""

import json
import os

from dragon_ros.params_layers import dump_sections, layered_params, load_params_file

from .bringup_args import chosen_nodes, RECORDER
from .processes import child_env, ExecutableNotFound, NAMESPACE, node_argv, NODES
from .processes import shared_params_file
from .supervisor import ChildSpec, GraphError

__all__ = ['node_specs']


def node_specs(args, overrides_path, params_file=None, env=None):
    """
    Return the ChildSpec of every node ``args`` asks for (GraphError if one is missing).

    Writes the generated overrides file (see the module docstring) to ``overrides_path``.
    """
    try:
        user_files = [load_params_file(path) for path in args.params]
    except ValueError as error:
        raise GraphError(str(error)) from None
    params_file = params_file or shared_params_file()
    extra = {n.name: [] for n in NODES}
    if args.scenario:
        extra['kinematics'].append('scenario:=%s' % args.scenario)
    if args.time_scale is not None:
        extra['kinematics'].append('time_scale:=%r' % args.time_scale)
    if args.sim_time:
        # Kinematics is the clock; it cannot follow its own /clock (dragon_ros.sim_clock).
        extra['kinematics'].append('publish_clock:=true')
        for name in extra:
            if name != 'kinematics':
                extra[name].append('use_sim_time:=true')
    if args.record:
        # JSON quoting is YAML quoting: the path stays a string whatever it looks like.
        extra['recorder'].append('bag_path:=%s' % json.dumps(os.path.abspath(args.record)))
        if args.storage:
            extra['recorder'].append('storage:=%s' % args.storage)
        if args.overwrite:
            extra['recorder'].append('overwrite:=true')
    names = chosen_nodes(args)
    chosen = sorted((n for n in NODES if n.name in names), key=lambda n: names.index(n.name))
    # The graph's own readers of the poses (collision, recorder) match before the first frame,
    # so the bag and the contacts start at t_start, named: any other subscriber (a test's, an
    # echo) must not make up their number. A user -p below still wins.
    readers = [n.name for n in chosen if n.name in ('collision', RECORDER)]
    if readers:
        extra['kinematics'].append('wait_for_readers:=%s' % json.dumps(readers))
    for node, assignment in args.routed:
        extra[node].append(assignment)
    if not chosen:
        raise GraphError('every node is switched off: nothing to start')
    env = child_env(env)
    try:
        layers = {NAMESPACE + '/' + n.name: layered_params(NAMESPACE + '/' + n.name, user_files,
                                                           extra[n.name])
                  for n in chosen}
    except ValueError as error:
        raise GraphError(str(error)) from None
    with open(overrides_path, 'w') as stream:
        stream.write(dump_sections(layers))
    specs = []
    for n in chosen:
        files = [params_file] + [os.path.abspath(path) for path in args.params]
        if layers[NAMESPACE + '/' + n.name]:
            files.append(overrides_path)
        try:
            argv = node_argv(n.package, n.executable, params_files=files)
        except ExecutableNotFound as error:
            raise GraphError(str(error)) from None
        specs.append(ChildSpec(n.name, tuple(argv), env, stop_group=int(n.name == RECORDER)))
    return specs
