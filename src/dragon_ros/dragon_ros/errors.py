"""
A node's configuration errors: the one exception type its ``main`` turns into exit code 2.

A node that cannot run as configured (a parameter out of its range at start, a QoS override rclpy
refuses, a dragon description whose keys do not fit together) must not start on a guess: it says
why in one line and exits with ``EXIT_CONFIG_ERROR``, which the start script never restarts.

A node that has to stop for a cause a restart would meet again, while the rest of the graph can
go on without it (the recorder on a full disk), exits with ``EXIT_NO_RESTART``: the start script
does not restart it and keeps the other nodes running.
"""

__all__ = ['ConfigError', 'EXIT_CONFIG_ERROR', 'EXIT_NO_RESTART']

EXIT_CONFIG_ERROR = 2
EXIT_NO_RESTART = 3


class ConfigError(ValueError):
    """The node cannot start as configured; the message names the parameter and the rule."""
