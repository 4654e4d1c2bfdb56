"""
The Foxglove WebSocket server of the viewer, built on the ``foxglove-sdk`` wheel (no rclpy).

One ``foxglove.Context`` per relay (so two relays in one process never share channels), one
``cdr`` channel per topic with its ``ros2msg`` schema, and ``foxglove.start_server``, which
speaks the WebSocket subprotocol ``foxglove.sdk.v1`` (foxglove-sdk 0.30 answers a client that
offers only the older ``foxglove.websocket.v1`` with HTTP 400; current Foxglove and Lichtblick
offer both): the app (``ws://HOST:PORT``) decodes the CDR bytes itself, exactly as it would
from foxglove_bridge. The SDK runs the server on its own
threads and queues at most ``message_backlog_size`` messages per client, dropping the oldest
for a slow client, so a client can never hold back ``relay``.

>>> relay = FoxgloveRelay({'/demo': ('std_msgs/msg/Empty', 'uint8 structure_needs_at_least_one')},
...                       port=0)
>>> relay.url.startswith('ws://127.0.0.1:')
True
>>> relay.close()
"""

import foxglove

from .ports import DEFAULT_PORTS, HOST

__all__ = ['FoxgloveRelay']

BACKLOG_MESSAGES = 256


class FoxgloveRelay:
    """
    Relay serialized ROS 2 messages to Foxglove clients.

    channels: {topic (absolute name): (msgtype 'pkg/msg/Type', ros2msg schema text)}; host and
    port to bind (port 0 = a free port, see ``port``). Raises RuntimeError when the server
    cannot start (port in use ...).
    """

    def __init__(self, channels, host=HOST, port=DEFAULT_PORTS[0], name='bench dragon'):
        self._context = foxglove.Context()
        self._channels = {}
        for topic, (msgtype, schema) in channels.items():
            self._channels[topic] = foxglove.Channel(
                topic, message_encoding='cdr', context=self._context,
                schema=foxglove.Schema(name=msgtype, encoding='ros2msg',
                                       data=schema.encode('utf-8')))
        self.host = host
        try:
            self._server = foxglove.start_server(
                name=name, host=host, port=port, context=self._context,
                message_backlog_size=BACKLOG_MESSAGES)
        except Exception as error:  # noqa: B902  the SDK raises its own error types
            raise RuntimeError('cannot start the Foxglove server on %s:%s: %s'
                               % (host, port, error)) from None

    @property
    def port(self):
        """Return the port the server listens on."""
        return self._server.port

    @property
    def url(self):
        """Return the WebSocket URL a Foxglove client connects to."""
        return 'ws://%s:%d' % (self.host, self.port)

    def wants(self, topic):
        """Tell whether any client subscribes to ``topic`` (skip work nobody watches)."""
        channel = self._channels.get(topic)
        return channel is not None and channel.has_sinks()

    def relay(self, topic, data, log_time_ns=None):
        """Send the CDR bytes ``data`` of ``topic`` to its subscribers; KeyError if unknown."""
        self._channels[topic].log(bytes(data), log_time=log_time_ns)

    def close(self):
        """Stop the server and close the channels."""
        self._server.stop()
        for channel in self._channels.values():
            channel.close()
        self._channels.clear()
