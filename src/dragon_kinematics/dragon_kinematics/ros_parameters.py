"""
ROS parameter helpers shared by the dragon's nodes (an adapter module: it imports rclpy).

Every node declares its parameters with descriptors and ranges. A bad value given at start (out
of range, wrong type) is refused with a reason and the default is kept, exactly as a bad runtime
set is refused and leaves the node as it was. The bench geometry is declared the same way by
every node that needs it, so one shared YAML configures them all.
"""

import math

from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor
from rcl_interfaces.msg import ParameterType
from rclpy.exceptions import InvalidParameterTypeException, InvalidParameterValueException

from . import contest
from .bench import BenchGeometry

_TYPES = {
    bool: ParameterType.PARAMETER_BOOL,
    int: ParameterType.PARAMETER_INTEGER,
    float: ParameterType.PARAMETER_DOUBLE,
    str: ParameterType.PARAMETER_STRING,
}


def descriptor(description, value_type, low=None, high=None, read_only=False):
    """Build a ParameterDescriptor with an optional inclusive [low, high] range."""
    desc = ParameterDescriptor(description=description, type=_TYPES[value_type],
                               read_only=read_only)
    if value_type is float and (low is not None or high is not None):
        desc.floating_point_range = [FloatingPointRange(
            from_value=float(-math.inf if low is None else low),
            to_value=float(math.inf if high is None else high), step=0.0)]
    elif value_type is int and (low is not None or high is not None):
        desc.integer_range = [IntegerRange(
            from_value=int(-2**63 if low is None else low),
            to_value=int(2**63 - 1 if high is None else high), step=1)]
    return desc


def declare(node, name, default, description, low=None, high=None, read_only=False):
    """
    Declare one parameter; return its value.

    An override from the command line or a params file that is out of range or of the wrong type
    is logged with the reason and the default is used instead.
    """
    desc = descriptor(description, type(default), low, high, read_only)
    try:
        return node.declare_parameter(name, default, desc).value
    except (InvalidParameterValueException, InvalidParameterTypeException) as error:
        node.get_logger().error(
            "refused parameter '%s' at start: %s; using the default %r" % (name, error, default))
        return node.declare_parameter(name, default, desc, ignore_override=True).value


BENCH_PARAMETERS = (
    ('head_length', contest.HEAD_BENCH_LENGTH_M, 'Length of the head bench (m)'),
    ('body_length', contest.BODY_BENCH_LENGTH_M, 'Length of each body and the tail bench (m)'),
    ('width', contest.BENCH_WIDTH_M, 'Width of every bench (m)'),
    ('hole_offset', contest.HANDLE_OFFSET_M,
     'Distance from a bench end to the centre of its handle hole (m)'),
)


def declare_bench_geometry(node):
    """Declare the bench-geometry parameters (shared YAML keys) and return the BenchGeometry."""
    values = {}
    for name, default, text in BENCH_PARAMETERS:
        values[name] = declare(node, name, default, text, low=1e-3, high=100.0)
    values['n_benches'] = declare(node, 'n_benches', contest.N_BENCHES,
                                  'Number of benches (head + body + tail)',
                                  low=1, high=10000)
    geometry = BenchGeometry(**values)
    try:
        geometry.validate()
    except ValueError as error:
        node.get_logger().error('refused bench geometry at start: %s; using the defaults' % error)
        geometry = BenchGeometry()
        for name, value in geometry_parameters(geometry).items():
            node.set_parameters([_parameter(name, value)])
    return geometry


def geometry_parameters(geometry):
    """Return the parameter values describing ``geometry``, by name."""
    return {'head_length': geometry.head_length, 'body_length': geometry.body_length,
            'width': geometry.width, 'hole_offset': geometry.hole_offset,
            'n_benches': geometry.n_benches}


def geometry_with(geometry, parameters):
    """Return ``geometry`` with the bench parameters among ``parameters`` (rclpy) applied."""
    values = geometry_parameters(geometry)
    for parameter in parameters:
        if parameter.name in values:
            values[parameter.name] = parameter.value
    return BenchGeometry(**values)


def _parameter(name, value):
    from rclpy.parameter import Parameter
    return Parameter(name, value=value)


# Keys of the shared YAML's ``/**`` section: every node receives them, not every node uses them.
SHARED_KEYS = frozenset(name for name, _, _ in BENCH_PARAMETERS) | {'n_benches', 'frame_id'}


def warn_unknown_overrides(node):
    """Warn about overrides (params file, -p) that no declared parameter uses: usually a typo."""
    declared = set(node._parameters)
    for name in sorted(set(node._parameter_overrides) - declared - SHARED_KEYS):
        if name.startswith('qos_overrides.'):
            continue
        node.get_logger().warning(
            "parameter override '%s' is not a parameter of node '%s' and is ignored"
            % (name, node.get_name()))
