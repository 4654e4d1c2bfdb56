"""
ROS parameter helpers shared by the dragon's nodes (an adapter module: it imports rclpy).

A node's parameters are a table (``ParameterTable`` of ``Setting`` rows: name, default,
description, range, read-only, whether a new value applies live); one declare / validate /
assign serves every node: ``declare`` reads them at start, ``watch`` validates a runtime set in
rclpy's on-set callback (the node's own ``check`` may refuse it, nothing changes then) and
assigns it in the post-set callback, as ros2/demos do.

Every node declares its parameters with descriptors and ranges. A bad value given at start (out
of range, wrong type) is refused with a reason and the default is kept, exactly as a bad runtime
set is refused and leaves the node as it was. The dragon description is declared the same way by
every node (``declare_dragon``), so one shared YAML describes one dragon to them all; a bad dragon
stops the node (``ConfigError``) instead of letting it compute for another dragon.
"""

from dataclasses import dataclass
import math
from types import SimpleNamespace

from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor
from rcl_interfaces.msg import ParameterType, SetParametersResult
from rclpy.exceptions import InvalidParameterTypeException, InvalidParameterValueException
from rclpy.parameter import Parameter

from .errors import ConfigError
from .rclpy_private import override_value, parameter_overrides

_TYPES = {
    bool: ParameterType.PARAMETER_BOOL,
    int: ParameterType.PARAMETER_INTEGER,
    float: ParameterType.PARAMETER_DOUBLE,
    str: ParameterType.PARAMETER_STRING,
    list: ParameterType.PARAMETER_STRING_ARRAY,  # the nodes' list parameters are all of names
}


class ParameterRefused(ConfigError):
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
    given = override_value(node, name)
    if isinstance(default, float) and isinstance(given, int) and not isinstance(given, bool):
        # '-p width:=1' or 'width: 1' means 1.0 m: rclpy would refuse an integer for a double.
        return _declare_given(node, name, float(given), default, desc, strict)
    try:
        declared = node.declare_parameter(name, value, desc).value
    except (InvalidParameterValueException, InvalidParameterTypeException) as error:
        reason = _refusal(desc, given, error)
        if strict:
            raise ParameterRefused("parameter '%s': %s" % (name, reason)) from None
        node.get_logger().error(
            "refused parameter '%s' at start: %s; using the default %r" % (name, reason, default))
        declared = node.declare_parameter(name, value, desc, ignore_override=True).value
    return default if declared is None else declared


def _refusal(desc, given, error):
    """Say why rclpy refused ``given``: its range, or its type, in one short sentence."""
    for ranges in (desc.floating_point_range, desc.integer_range):
        if ranges and isinstance(error, InvalidParameterValueException):
            return '%r is not in [%g, %g]' % (given, ranges[0].from_value, ranges[0].to_value)
    if isinstance(error, InvalidParameterTypeException):
        hint = ''
        if isinstance(given, str) and desc.type == ParameterType.PARAMETER_DOUBLE:
            try:
                number = float(given)
            except ValueError:
                number = None
            if number is not None and '.' not in given:
                # YAML 1.1 (rcl's parser) reads 5e-3 as a string: a float needs a dot.
                hint = '; write it with a dot, e.g. %s' % given.lower().replace('e', '.0e', 1)
            elif number is not None:
                # rcl keeps as a string what strtod cannot hold exactly (a subnormal).
                hint = '; it is not a normal double (out of range)'
        return "%r is not of the parameter's type (%s)%s" % (given, _TYPE_NAMES.get(
            desc.type, 'see its descriptor'), hint)
    return str(error)


_TYPE_NAMES = {ParameterType.PARAMETER_BOOL: 'true or false', ParameterType.PARAMETER_INTEGER:
               'an integer', ParameterType.PARAMETER_DOUBLE: 'a number',
               ParameterType.PARAMETER_STRING: 'a string',
               ParameterType.PARAMETER_STRING_ARRAY: 'a list of strings'}


def _declare_given(node, name, value, default, desc, strict):
    """Declare ``name`` with the user's ``value`` (range checked as rclpy would check it)."""
    ranges = desc.floating_point_range
    if ranges and not ranges[0].from_value <= value <= ranges[0].to_value:
        reason = 'value %r is not in [%g, %g]' % (value, ranges[0].from_value,
                                                  ranges[0].to_value)
        if strict:
            raise ParameterRefused("parameter '%s': %s" % (name, reason))
        node.get_logger().error("refused parameter '%s' at start: %s; using the default %r"
                                % (name, reason, default))
        return node.declare_parameter(name, default, desc, ignore_override=True).value
    return node.declare_parameter(name, value, desc, ignore_override=True).value


def declare_quantity(node, quantity, read_only=False, strict=False):
    """Declare the parameter of one ``dragon_kinematics.inputs.Quantity``; return its value."""
    row = Setting.of_quantity(quantity, read_only=read_only)
    return declare(node, row.name, row.default, row.description, row.low, row.high,
                   read_only=read_only, strict=strict)


def declare_dragon(node, quantities, dragon_type):
    """
    Declare the dragon description's parameters (read-only); return the dragon they describe.

    ``quantities`` is ``dragon_kinematics.inputs.DRAGON`` and ``dragon_type`` its ``Dragon``,
    passed in so that this glue package depends on no core. Every node declares the same keys
    the same way, so the ``/**`` section of one parameters file describes one dragon to all of
    them. A value out of its range, or values that do not fit together, raise ``ConfigError``
    naming the key: a node must not compute for another dragon than the one asked for.
    """
    values = {q.name: declare_quantity(node, q, read_only=True, strict=True)
              for q in quantities}
    try:
        return dragon_type.from_values(values)
    except ValueError as error:
        raise ParameterRefused('the dragon description is refused: %s' % error) from None


def warn_unknown_overrides(node):
    """
    Warn about overrides (params file, -p) that no declared parameter uses: usually a typo.

    Call it after every endpoint exists: a ``qos_overrides.*`` key names a topic and policy,
    and one that matches none of the node's endpoints (a misspelt topic, a policy that cannot
    be overridden) is listed with the ones that exist.
    """
    qos = sorted(n for n in node.list_parameters(['qos_overrides'], 10).names)
    for name in sorted(parameter_overrides(node)):
        if node.has_parameter(name):
            continue
        hint = ''
        if name.startswith('qos_overrides.'):
            hint = '; the qos_overrides of this node: %s' % (', '.join(qos) or 'none')
        node.get_logger().warning(
            "parameter override '%s' is not a parameter of node '%s' and is ignored%s"
            % (name, node.get_name(), hint))


@dataclass(frozen=True)
class Setting:
    """
    One parameter of a node: its name, default, description and inclusive range.

    ``read_only`` parameters are read at start only; ``live`` ones apply to the running node as
    they are set, the others restart its work (the kinematics node's playback) when they change.
    ``valid(value)`` raises ValueError with the reason to refuse a value the range cannot
    express (a frame name's characters); a refused value at start leaves the default.
    """

    name: str
    default: object
    description: str
    low: object = None
    high: object = None
    read_only: bool = False
    live: bool = True
    valid: object = None

    def refusal(self, value):
        """Return why ``valid`` refuses ``value`` (str), or None when it passes or is unset."""
        if self.valid is None:
            return None
        try:
            self.valid(value)
        except ValueError as error:
            return str(error)
        return None

    @classmethod
    def of_quantity(cls, quantity, name=None, read_only=False, live=True):
        """
        Build the row of one ``dragon_kinematics.inputs.Quantity``: its default, range, meaning.

        The parameter then accepts exactly what a request field of the same meaning accepts;
        ``name`` (default: the quantity's) names it, e.g. 'ga_population' for 'population'.
        """
        unit = ' (%s)' % quantity.unit if quantity.unit else ''
        return cls(name or quantity.name, quantity.default, '%s%s, in %s' % (
            quantity.description, unit, quantity.range_text()), quantity.low, quantity.high,
            read_only, live)


class ParameterTable:
    """
    A node's parameters as data, declared, validated and assigned by one code path.

    Parameters
    ----------
    *settings : Setting
        The rows, in the order ``ros2 param list`` should show them.

    """

    def __init__(self, *settings):
        self.settings = settings
        self.names = frozenset(s.name for s in settings)
        self._rows = {s.name: s for s in settings}

    def declare(self, node, strict=False):
        """
        Declare every row on ``node``; return their values as a namespace (``values.name``).

        A bad start-time value is refused with its reason and the default kept (``declare``);
        with ``strict`` it raises ParameterRefused instead.
        """
        values = SimpleNamespace()
        for row in self.settings:
            value = declare(node, row.name, row.default, row.description, row.low, row.high,
                            row.read_only, strict)
            reason = row.refusal(value)
            if reason is not None:
                if strict:
                    raise ParameterRefused("parameter '%s': %s" % (row.name, reason))
                node.get_logger().error("refused parameter '%s' at start: %s; using the default "
                                        '%r' % (row.name, reason, row.default))
                value = row.default
                if not row.read_only:
                    node.set_parameters([Parameter(row.name, value=value)])
            setattr(values, row.name, value)
        return values

    def restarts(self, names):
        """Whether setting ``names`` restarts the node's work (any row not ``live``)."""
        return any(not s.live for s in self.settings if s.name in names)

    def watch(self, node, values, check=None, apply=None):
        """
        Validate and assign the table's runtime sets on ``node``.

        Parameters
        ----------
        node : rclpy.node.Node
            The node whose parameters ``declare`` declared.
        values : types.SimpleNamespace
            What ``declare`` returned: updated in place once a set is accepted.
        check : callable, optional
            ``check(proposed)`` gets the values a set would give (a namespace) and raises
            ValueError to refuse it (the reason reaches the caller); what it returns reaches
            ``apply``, so work done to validate is not done twice.
        apply : callable, optional
            ``apply(changed, prepared)`` after the values are assigned: ``changed`` maps the
            set's names of this table to their values.

        """
        pending = {}

        def on_set(parameters):
            changed = self._changed(parameters)
            for name, value in changed.items():
                reason = self._rows[name].refusal(value)
                if reason is not None:
                    return SetParametersResult(successful=False, reason="parameter '%s': %s"
                                               % (name, reason))
            try:
                prepared = check(self._proposed(values, changed)) if check else None
            except ValueError as error:
                return SetParametersResult(successful=False, reason=str(error))
            pending['set'] = (tuple(changed.items()), prepared)
            return SetParametersResult(successful=True)

        def post_set(parameters):
            changed = self._changed(parameters)
            key, prepared = pending.pop('set', (None, None))
            if key != tuple(changed.items()) and check:
                prepared = check(self._proposed(values, changed))
            vars(values).update(changed)
            if apply:
                apply(changed, prepared)

        node.add_on_set_parameters_callback(on_set)
        node.add_post_set_parameters_callback(post_set)

    def _changed(self, parameters):
        return {p.name: p.value for p in parameters if p.name in self.names}

    @staticmethod
    def _proposed(values, changed):
        proposed = SimpleNamespace(**vars(values))
        vars(proposed).update(changed)
        return proposed
