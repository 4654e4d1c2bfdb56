"""
What the viewer relays: the graph's topics, their types, and their ``ros2msg`` schemas (no rclpy).

A Foxglove ``ros2msg`` schema is the message's own definition followed by the definition of
every type it uses, each introduced by a line of '=' and ``MSG: pkg/Type``: the text rosbag2
stores in a bag. ``rosbags`` generates exactly that text from its typestore (the Jazzy types
plus the project's .msg files), so nothing here concatenates definitions by hand.

>>> from dragon_viewer.topics import RELAYED
>>> [topic.name for topic in RELAYED][:2]
['handle_poses', 'dragon_state']
"""

from dataclasses import dataclass
from pathlib import Path

from dragon_ros.graph_names import TOPICS
from rosbags.typesys import get_types_from_msg, get_typestore, Stores

__all__ = ['CONTACT_MARKERS', 'RELAYED', 'Relayed', 'make_typestore', 'ros2msg_schema']


@dataclass(frozen=True)
class Relayed:
    """
    One topic the viewer subscribes to and relays.

    name: relative to the viewer's namespace (``/dragon``); msgtype: ``pkg/msg/Type``;
    transient_local: the publisher keeps its last message for late joiners (the plan), so the
    viewer asks for it; every other topic is read volatile and best effort (a slow viewer must
    never hold a publisher back).
    """

    name: str
    msgtype: str
    transient_local: bool = False

    @property
    def python_type(self):
        """Return the (module, class) of the generated Python message: ('pkg.msg', 'Type')."""
        package, _, cls = self.msgtype.split('/')
        return package + '.msg', cls


# Every topic of the graph the viewer reads (dragon_ros.graph_names); transient local only for
# a publisher that keeps just its latest message (the plan), never 500 frames of history.
RELAYED = tuple(Relayed(t.name, t.msgtype, t.transient_local and t.depth == 1)
                for t in TOPICS if 'viewer' in t.subscribers)
# Made by the viewer itself: red boxes over the benches that touch (see contact_markers).
CONTACT_MARKERS = Relayed('viewer/contact_markers', 'visualization_msgs/msg/MarkerArray')


def make_typestore(msg_dirs):
    """
    Return the Jazzy typestore of rosbags plus every ``.msg`` of ``msg_dirs``.

    msg_dirs: iterable of (package name, directory of .msg files); all registered in one call so
    that references between them resolve.
    """
    typestore = get_typestore(Stores.ROS2_JAZZY)
    types = {}
    for package, directory in msg_dirs:
        files = sorted(Path(directory).glob('*.msg'))
        if not files:
            raise ValueError('no .msg files in %s (is %s installed?)' % (directory, package))
        for path in files:
            types.update(get_types_from_msg(path.read_text(), '%s/msg/%s' % (package, path.stem)))
    typestore.register(types)
    return typestore


def ros2msg_schema(typestore, msgtype):
    """
    Return the full ``ros2msg`` schema text of ``msgtype`` (``pkg/msg/Type``).

    >>> from rosbags.typesys import get_typestore, Stores
    >>> text = ros2msg_schema(get_typestore(Stores.ROS2_JAZZY), 'geometry_msgs/msg/Point')
    >>> text.split()
    ['float64', 'x', 'float64', 'y', 'float64', 'z']
    """
    if msgtype not in typestore.fielddefs:
        raise KeyError('no message definition for %s' % msgtype)
    text, _ = typestore.generate_msgdef(msgtype, ros_version=2)
    return text
