"""
The only place the nodes touch rclpy's private API, and why each use has no public equivalent.

- ``RCLError``: the exception rcl raises through the C extension (for example, publishing on a
  context already shut down). rclpy exports it only from ``rclpy._rclpy_pybind11``; catching a
  broader ``Exception`` instead would hide real failures.
- ``parameter_overrides(node)``: the overrides (params file, ``-p``) a node was started with.
  rclpy keeps them in ``Node._parameter_overrides`` and offers no accessor; the nodes need them
  to warn about a misspelt key, which rclpy otherwise ignores silently.

Checked against rclpy 7.1.6 (Jazzy); if a release renames them, only this module changes.
"""

from rclpy._rclpy_pybind11 import RCLError

__all__ = ['RCLError', 'parameter_overrides']


def parameter_overrides(node):
    """Return the names of the parameter overrides ``node`` was started with (a set of str)."""
    return set(node._parameter_overrides)
