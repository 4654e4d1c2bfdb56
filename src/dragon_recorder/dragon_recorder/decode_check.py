"""
A recorded message that does not decode as its type is kept out of its typed channel.

A bag must hold only what its readers read: a message of garbage bytes on a topic a client can
publish to (``path``: kinematics refuses it) was written verbatim, and rosbags and rclpy then
failed on it in the middle of a bag that said nothing. ``DecodeCheck.problem(topic, data)``
decodes the bytes as the topic's type with rosbags (the strict reader: a message must fill its
bytes exactly); a message rosbags refuses is taken only if rclpy decodes it and it fills its
bytes as rclpy would write it, up to the padding (well-formed Fast CDR that rosbags 0.11
misreads: an empty ``float64[]`` followed by more fields, docs/bags.md). The bytes themselves
cannot be compared: Fast CDR leaves its padding bytes as they were in memory. Both decoders are
bounded by the message's own size (rclpy's refuses a sequence longer than the bytes left), so a
hostile length costs nothing.

A message that fails goes, as received, onto ``<topic>/_undecodable`` (``raw_channel``), typed
``std_msgs/msg/UInt8MultiArray`` (``RAW_TYPE``: ``data`` the bytes, empty layout), which every
reader decodes; the recorder counts it per topic (/diagnostics, the bag's gap report).

Which topics are checked (``TopicSpec.checked``): every one but the two frame streams the
graph's own kinematics node encodes (``handle_poses``, ``dragon_state``, up to 200 Hz each),
whose check would cost the recorder its rate (docs/bags.md has the figures). No rclpy at import.
"""

import numpy as np

__all__ = ['DecodeCheck', 'RAW_SUFFIX', 'RAW_TYPE', 'raw_channel']

RAW_SUFFIX = '/_undecodable'
RAW_TYPE = 'std_msgs/msg/UInt8MultiArray'


def raw_channel(topic):
    """
    Return the channel of ``topic``'s messages that do not decode as its type.

    >>> raw_channel('/dragon/path')
    '/dragon/path/_undecodable'
    """
    return topic + RAW_SUFFIX


class DecodeCheck:
    """
    Decode recorded bytes as their type (see the module docstring).

    ``typestore``: the recorder's (the bag's definitions); ``classes``: {topic: the generated
    Python class}; ``bag_types``: {topic: the type name in the bag}.
    """

    def __init__(self, typestore, classes, bag_types):
        self._typestore = typestore
        self._classes = dict(classes)
        self._bag_types = dict(bag_types)
        self._raw = typestore.types[RAW_TYPE]
        self._layout = typestore.types['std_msgs/msg/MultiArrayLayout'](dim=[], data_offset=0)

    def problem(self, topic, data):
        """Return why ``data`` is not a message of ``topic``'s type, or None when it is one."""
        try:
            self._typestore.deserialize_cdr(data, self._bag_types[topic])
            return None
        except Exception as error:  # noqa: B902  any failure of the reader is the verdict
            refusal = 'rosbags: %s: %s' % (type(error).__name__, error)
        from rclpy.serialization import deserialize_message, serialize_message
        try:
            message = deserialize_message(bytes(data), self._classes[topic])
        except Exception as error:  # noqa: B902
            return '%s; rclpy: %s' % (refusal, error)
        # Fast CDR ignores bytes after the message: more than the padding to 4 is not one.
        extra = len(data) - len(serialize_message(message))
        if not 0 <= extra < 4:
            return '%s; rclpy reads it, with %d bytes left over' % (refusal, extra)
        return None

    def wrap(self, data):
        """Return the CDR bytes of a ``RAW_TYPE`` message holding ``data``."""
        message = self._raw(layout=self._layout, data=np.frombuffer(bytes(data), np.uint8))
        return bytes(self._typestore.serialize_cdr(message, RAW_TYPE))
