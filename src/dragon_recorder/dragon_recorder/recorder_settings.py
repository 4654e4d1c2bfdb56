"""
The recorder's parameters, read once at start, and the message types its topics name.

``read_settings(node)`` declares them (descriptors, ranges, read-only where the bag depends on
them) and returns ``Settings``; ``message_types`` builds the typestore the bag's definitions come
from and imports the Python class of every topic. Both raise ``ConfigError`` with the reason:
a recorder with a bad setting must not start (it would record the wrong thing).
"""

from dataclasses import dataclass
import datetime
import functools
import importlib
import os

from ament_index_python.packages import get_package_share_directory
from dragon_kinematics.dragon import Dragon
from dragon_kinematics.inputs import DRAGON
from dragon_ros.errors import ConfigError
from dragon_ros.parameters import declare_dragon, ParameterRefused, ParameterTable
from dragon_ros.parameters import Setting

from .bag_writer import make_typestore, STORAGES
from .recorder_topics import DEFAULT_TOPICS, parse_topics
from .service_events import register_srv

__all__ = ['DRAIN_LIMIT_S', 'MSG_PACKAGES', 'PARAMETERS', 'Settings', 'default_bag_path',
           'message_types', 'read_settings']

MSG_PACKAGES = ('dragon_msgs',)
DRAIN_LIMIT_S = 2.0


def default_bag_path(now=None):
    """Name the default bag directory: ``dragon_bag_<UTC YYYYmmdd_HHMMSS>`` (relative)."""
    now = now or datetime.datetime.now(datetime.timezone.utc)
    return 'dragon_bag_' + now.strftime('%Y%m%d_%H%M%S')


@dataclass(frozen=True)
class Settings:
    """The recorder's parameters as read at start (see recorder_node's docstring)."""

    bag_path: str
    storage: str
    overwrite: bool
    specs: tuple
    flush_period_s: float
    drain_limit_s: float
    dragon: object
    values: object      # the parameters as PARAMETERS.declare read them (for PARAMETERS.watch)


# Read-only: each shapes the open bag and its subscriptions; the two periods apply live.
PARAMETERS = ParameterTable(
    Setting('bag_path', '', 'Bag directory; empty = dragon_bag_<UTC time>', read_only=True),
    Setting('storage', 'mcap', "Storage plugin: 'mcap' or 'sqlite3'", read_only=True),
    Setting('overwrite', False, 'Replace an existing bag directory at bag_path',
            read_only=True),
    Setting('topics', list(DEFAULT_TOPICS),
            "Topics to record: 'name' or 'name:pkg/msg/Type[:durability]'", read_only=True),
    Setting('flush_period_s', 1.0, 'Seconds between flushes to disk; 0 = only at close', 0.0,
            3600.0),
    Setting('drain_limit_s', DRAIN_LIMIT_S, 'Longest wait (s) after the stop signal for '
            'messages already received by DDS', 0.0, 3600.0))


def read_settings(node):
    """Declare the recorder's parameters on ``node``; return the Settings, or ConfigError."""
    try:
        values = PARAMETERS.declare(node, strict=True)
        # The graph's dragon (the same keys as every node): the bag says what it recorded.
        dragon = declare_dragon(node, DRAGON, Dragon)
    except ParameterRefused as error:
        raise ConfigError(str(error)) from None
    bag_path, storage, overwrite = values.bag_path, values.storage, values.overwrite
    topics, flush_period_s, drain_limit_s = (values.topics, values.flush_period_s,
                                             values.drain_limit_s)
    if storage not in STORAGES:
        raise ConfigError("storage must be one of %s, got '%s'"
                          % (', '.join(sorted(STORAGES)), storage))
    try:
        specs = tuple(parse_topics(topics))
    except ValueError as error:
        raise ConfigError('topics: %s' % error) from None
    return Settings(bag_path or default_bag_path(), storage, overwrite, specs, flush_period_s,
                    drain_limit_s, dragon, values)


def message_types(specs):
    """
    Return (typestore, {topic name: message class}) for the TopicSpecs ``specs``.

    The typestore holds the Jazzy types, the .msg files of MSG_PACKAGES and each recorded
    service's event types; ConfigError names a topic whose type is unknown or not importable.
    """
    typestore = make_typestore(
        (package, os.path.join(get_package_share_directory(package), 'msg'))
        for package in MSG_PACKAGES)
    classes = {}
    for spec in specs:
        if spec.service is not None and spec.msgtype not in typestore.fielddefs:
            package, name = spec.service
            try:
                register_srv(typestore, package, os.path.join(
                    get_package_share_directory(package), 'srv'), name)
            except (ValueError, LookupError) as error:
                raise ConfigError('topic %s: %s' % (spec.name, error)) from None
        if spec.msgtype not in typestore.fielddefs:
            raise ConfigError("no message definition for '%s' (topic %s)"
                              % (spec.msgtype, spec.name))
        module, cls = spec.python_type
        try:
            classes[spec.name] = functools.reduce(getattr, cls.split('.'),
                                                  importlib.import_module(module))
        except (ImportError, AttributeError) as error:
            raise ConfigError('cannot import %s.%s for topic %s: %s'
                              % (module, cls, spec.name, error)) from None
    return typestore, classes
