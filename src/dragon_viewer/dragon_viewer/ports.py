"""
The viewer's ports: its defaults, and any free port in place of one that is taken.

``DEFAULT_PORTS`` (Foxglove WebSocket, page) are the viewer node's parameter defaults.
``free_or_any(ports)`` tries to bind each on the viewer's loopback address; a port that cannot
be bound (another viewer, another program) becomes 0, which the viewer reads as "any free
port" and then says which it took (its log and /diagnostics, ``viewer: servers``). Nothing is
held: the viewer binds its ports itself, so no port can be taken between the choice and it
(a port given as a number can, and the viewer then stops with the reason).

>>> free_or_any((0, 0))
((0, 0), [])
"""

import socket

__all__ = ['DEFAULT_PORTS', 'HOST', 'free_or_any', 'is_free']

DEFAULT_PORTS = (8765, 8766)
HOST = '127.0.0.1'


def is_free(port, host=HOST):
    """Whether a TCP listener could bind ``host:port`` now."""
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as probe:
        try:
            probe.bind((host, port))
        except OSError:
            return False
    return True


def free_or_any(ports=DEFAULT_PORTS, host=HOST):
    """Return (the ports, 0 for each that is taken; the taken ones)."""
    taken = [port for port in ports if port and not is_free(port, host)]
    return tuple(0 if port in taken else port for port in ports), taken
