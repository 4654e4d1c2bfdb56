"""
Every reader a user of our bags may take, each counting the messages it decoded per topic.

Each function reads a bag directory and returns ``collections.Counter`` {topic: messages
decoded}; a message a reader cannot decode raises, as it would for the user. None of them uses
the project's own reading code (``dragon_recorder.bag_reader``, ``service_events``):

- ``docs_snippet``: the rosbags block of docs/bags.md (where the README sends a reader),
  executed as printed
  (only the bag path replaced);
- ``rosbags_counts``: rosbags' Reader (its MCAP and sqlite3 storages) and a typestore holding
  nothing but what the bag's own definitions give ``get_types_from_msg``;
- ``mcap_ros2_counts``: ``mcap_ros2.reader.read_ros2_messages`` over each MCAP file;
- ``rclpy_counts``: the raw bytes (rosbags' Reader) through rclpy's ``deserialize_message``
  with the installed Python types, resolved from the type names the bag gives.
"""

import collections
import importlib
import json
from pathlib import Path
import re

BAGS_DOC = Path(__file__).resolve().parent.parent / 'docs' / 'bags.md'
DOCS_BAG = 'runs/docs_bag'

__all__ = ['DOCS_BAG', 'mcap_ros2_counts', 'rclpy_counts', 'docs_code', 'docs_snippet',
           'rosbags_counts']


def docs_code():
    """Return the Python block after docs/bags.md's '**rosbags**'."""
    text = BAGS_DOC.read_text(encoding='utf-8')
    start = text.index('**rosbags**')
    match = re.compile(r'```python\n(.*?)```', re.S).search(text, start)
    return match.group(1)


def docs_snippet(path):
    """Run the docs' rosbags snippet on ``path``; its ``read`` Counter."""
    code = docs_code()
    assert DOCS_BAG in code, 'the docs snippet no longer reads %s' % DOCS_BAG
    namespace = {}
    exec(compile(code.replace(repr(DOCS_BAG), repr(str(path))), 'docs/bags.md', 'exec'),
         namespace)
    return namespace['read']


def rosbags_counts(path):
    """Count with rosbags' Reader, types only from the bag's definitions (empty typestore)."""
    from rosbags.rosbag2 import Reader
    from rosbags.typesys import get_types_from_msg, get_typestore, Stores
    store = get_typestore(Stores.EMPTY)
    read = collections.Counter()
    with Reader(path) as reader:
        types = {}
        for connection in reader.connections:
            types.update(get_types_from_msg(connection.msgdef.data, connection.msgtype))
        store.register(types)
        for connection, _, raw in reader.messages():
            store.deserialize_cdr(raw, connection.msgtype)
            read[connection.topic] += 1
    return read


def mcap_ros2_counts(path):
    """Count with Foxglove's Python reader over every MCAP file of the bag."""
    from mcap_ros2.reader import read_ros2_messages
    read = collections.Counter()
    files = sorted(Path(path).glob('*.mcap'))
    assert files, 'no MCAP file in %s' % path
    for file in files:
        for message in read_ros2_messages(str(file)):
            read[message.channel.topic] += 1
    return read


def installed_type(msgtype, ros_types=None, topic=''):
    """
    Return the generated class of a bag type: ``pkg/kind/Name`` is ``pkg.kind.Name``.

    Unless the bag's ``dragon_ros_types`` (``ros_types``) names the channel's ROS type.
    """
    msgtype = (ros_types or {}).get(topic, msgtype)
    package, kind, name = msgtype.split('/')
    return getattr(importlib.import_module('%s.%s' % (package, kind)), name)


def rclpy_counts(path):
    """Count the raw bytes through rclpy's deserialize_message with the installed types."""
    from rclpy.serialization import deserialize_message
    from rosbags.rosbag2 import Reader
    import yaml
    read = collections.Counter()
    with open(Path(path) / 'metadata.yaml') as stream:
        custom = yaml.safe_load(stream)['rosbag2_bagfile_information'].get('custom_data') or {}
    ros_types = json.loads(custom.get('dragon_ros_types', '{}'))
    with Reader(path) as reader:
        for connection, _, raw in reader.messages():
            deserialize_message(bytes(raw), installed_type(connection.msgtype, ros_types,
                                                           connection.topic))
            read[connection.topic] += 1
    return read
