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
from rclpy.parameter import Parameter

from .rclpy_private import parameter_overrides

_TYPES = {
    bool: ParameterType.PARAMETER_BOOL,
    int: ParameterType.PARAMETER_INTEGER,
    float: ParameterType.PARAMETER_DOUBLE,
    str: ParameterType.PARAMETER_STRING,
    list: ParameterType.PARAMETER_STRING_ARRAY,  # the nodes' list parameters are all of names
}


class ParameterRefused(ValueError):
    """A start-time override was refused by ``declare(..., strict=True)`` (out of range, type)."""


def descriptor(description, value_type, low=None, high=None, read_only=False):
    """Build a ParameterDescriptor with an optional inclusive [low, high] range."""
    desc = ParameterDescriptor(description=description, read_only=read_only,
                               type=_TYPES.get(value_type, ParameterType.PARAMETER_NOT_SET))
    if value_type is float and (low is not None or high is not None):
        desc.floating_point_range = [FloatingPointRange(
            from_value=float(-math.inf if low is None else low),
            to_value=float(math.inf if high is None else high), step=0.0)]
    elif value_type is int and (low is not None or high is not None):
        desc.integer_range = [IntegerRange(
            from_value=int(-2**63 if low is None else low),
            to_value=int(2**63 - 1 if high is None else high), step=1)]
    return desc


def declare(node, name, default, description, low=None, high=None, read_only=False,
            strict=False):
    """
    Declare one parameter; return its value.

    An override from the command line or a params file that is out of range or of the wrong type
    is logged with the reason and the default is used instead; with ``strict`` it raises
    ParameterRefused instead (for a node that must not start on a bad setting, the recorder).
    """
    desc = descriptor(description, type(default), low, high, read_only)
    # rclpy types a parameter by its default, and [] would make it a byte array: an empty list
    # is declared by its type instead (unset until given).
    value = Parameter.Type.STRING_ARRAY if default == [] else default
    try:
        declared = node.declare_parameter(name, value, desc).value
    except (InvalidParameterValueException, InvalidParameterTypeException) as error:
        if strict:
            raise ParameterRefused("parameter '%s': %s" % (name, error)) from None
        node.get_logger().error(
            "refused parameter '%s' at start: %s; using the default %r" % (name, error, default))
        declared = node.declare_parameter(name, value, desc, ignore_override=True).value
    return default if declared is None else declared


# name, description, range; the defaults are those of the geometry type (the contest's benches).
BENCH_PARAMETERS = (
    ('head_length', 'Length of the head bench (m)', 1e-3, 100.0),
    ('body_length', 'Length of each body and the tail bench (m)', 1e-3, 100.0),
    ('width', 'Width of every bench (m)', 1e-3, 100.0),
    ('hole_offset', 'Distance from a bench end to the centre of its handle hole (m)', 1e-3, 100.0),
    ('n_benches', 'Number of benches (head + body + tail)', 1, 10000),
)


def declare_bench_geometry(node, geometry_type):
    """
    Declare the bench-geometry parameters (shared YAML keys); return the geometry they describe.

    ``geometry_type`` is ``dragon_kinematics.bench.BenchGeometry``, passed in so that this glue
    package does not depend on a core package (the kinematics package depends on it). A geometry
    that fails ``validate()`` is refused with the reason and the defaults are used.
    """
    defaults = geometry_type()
    values = {name: declare(node, name, getattr(defaults, name), text, low=low, high=high)
              for name, text, low, high in BENCH_PARAMETERS}
    geometry = geometry_type(**values)
    try:
        geometry.validate()
    except ValueError as error:
        node.get_logger().error('refused bench geometry at start: %s; using the defaults' % error)
        geometry = defaults
        for name, value in geometry_parameters(geometry).items():
            node.set_parameters([_parameter(name, value)])
    return geometry


def geometry_parameters(geometry):
    """Return the parameter values describing ``geometry``, by name."""
    return {name: getattr(geometry, name) for name, _, _, _ in BENCH_PARAMETERS}


def geometry_with(geometry, parameters):
    """Return a geometry like ``geometry`` with the bench parameters in ``parameters`` applied."""
    values = geometry_parameters(geometry)
    for parameter in parameters:
        if parameter.name in values:
            values[parameter.name] = parameter.value
    return type(geometry)(**values)


def _parameter(name, value):
    from rclpy.parameter import Parameter
    return Parameter(name, value=value)


# Keys of the shared YAML's ``/**`` section: every node receives them, not every node uses them.
SHARED_KEYS = frozenset(name for name, _, _, _ in BENCH_PARAMETERS) | {'frame_id'}


def warn_unknown_overrides(node):
    """Warn about overrides (params file, -p) that no declared parameter uses: usually a typo."""
    for name in sorted(parameter_overrides(node) - SHARED_KEYS):
        if node.has_parameter(name) or name.startswith('qos_overrides.'):
            continue
        node.get_logger().warning(
            "parameter override '%s' is not a parameter of node '%s' and is ignored"
            % (name, node.get_name()))
