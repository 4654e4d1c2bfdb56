"""
The graph's dragon read from parameters files and ``-p`` overrides, as every node reads it.

The nodes read the dragon description (``dragon_kinematics.inputs.DRAGON``) from their
parameters: the shared dragon.yaml's ``/**`` section, then the user's ``--params`` files, then
``-p`` overrides. ``dragon_answer``, the main job and the start script read it here the same
way, without ROS: every section of a file that applies to a node of the graph is merged
(``dragon_ros.params_layers``), the keys of the dragon are taken, and each node must see the
same value of each (a dragon key set for one node only would give that node another dragon:
refused). An override is ``name:=value`` (the value read as YAML, as ``-p`` does).
``add_dragon_options`` and ``dragon_of_args`` are the ``--params FILE`` / ``-p NAME:=VALUE``
options of the executables that read the dragon this way (``dragon_answer``,
``dragon_main_job``).

>>> dragon_from_params([], ['width:=0.36']).geometry.width
0.36
>>> dragon_from_params([], ['widht:=0.36'])
Traceback (most recent call last):
    ...
ValueError: -p widht:=0.36: unknown dragon key widht (the keys: head_length, body_length, \
width, hole_offset, n_benches, coil_in_pitch, turnaround_pitch, head_speed, start_angle, \
turnaround_radius, radius_ratio, speed_limit)
"""

from dragon_kinematics.dragon import Dragon
from dragon_kinematics.inputs import DRAGON, DRAGON_BY_NAME

from dragon_ros.graph_names import NAMESPACE, NODE_NAMES
from dragon_ros.params_layers import layered_params, load_params_file, parse_assignment

__all__ = ['add_dragon_options', 'dragon_from_params', 'dragon_keys_of', 'dragon_of_args',
           'GRAPH_NODES']

#: The fully qualified names the graph's nodes run under.
GRAPH_NODES = tuple('%s/%s' % (NAMESPACE, name) for name in NODE_NAMES)


def dragon_keys_of(values):
    """Return the dragon keys among ``values`` ({name: value}), in the table's order."""
    return {q.name: values[q.name] for q in DRAGON if q.name in values}


def dragon_from_params(paths, assignments, base_files=()):
    """
    Return the ``Dragon`` the files at ``paths`` and the ``-p`` ``assignments`` describe.

    ``base_files`` are read first (e.g. the installed dragon.yaml). Raises ValueError naming
    the file, the override or the key: an unreadable file, an override that is not a dragon
    key, a value out of its range, or a dragon key that differs between nodes.
    """
    files = [load_params_file(path) for path in list(base_files) + list(paths)]
    for assignment in assignments:
        name, _ = parse_assignment(assignment)
        if name not in DRAGON_BY_NAME:
            try:
                Dragon.from_values({name: None})
            except ValueError as error:
                raise ValueError('-p %s: %s' % (assignment, error)) from None
    per_node = {fqn: dragon_keys_of(layered_params(fqn, files, assignments))
                for fqn in GRAPH_NODES}
    first = per_node[GRAPH_NODES[0]]
    for fqn, values in per_node.items():
        for key in sorted(set(values) | set(first)):
            if values.get(key) != first.get(key):
                raise ValueError(
                    "dragon key '%s' is %r for %s but %r for %s: the dragon is the graph's, "
                    "set it in the '/**' section (or -p %s:=VALUE) for every node"
                    % (key, first.get(key), GRAPH_NODES[0], values.get(key), fqn, key))
    try:
        return Dragon.from_values(first)
    except ValueError as error:
        raise ValueError('the dragon description is refused: %s' % error) from None


def add_dragon_options(parser, params_help):
    """Add ``--params FILE`` (repeatable, ``params_help``) and ``-p NAME:=VALUE`` to ``parser``."""
    parser.add_argument('--params', metavar='FILE', action='append', default=[],
                        help=params_help)
    parser.add_argument('-p', dest='overrides', metavar='NAME:=VALUE', action='append',
                        default=[], help='one key of the dragon, e.g. -p width:=0.36')


def dragon_of_args(parser, args):
    """Return the Dragon of parsed ``args``; a refusal exits by ``parser.error`` (code 2)."""
    try:
        return dragon_from_params(args.params, args.overrides)
    except ValueError as error:
        parser.error(str(error))   # the usage and exit code 2, before anything is computed
