"""
Requests from keyword arguments: the fields of a ``.srv`` request (or action goal) by name.

``request_of(message_type, fields)`` sets each field from a plain Python value: numbers for
``float64`` / ``uint32`` fields, sequences or numpy arrays for ``float64[]``, a path as an
(N, 2) array of points (m) or a ``nav_msgs/Path``, pieces as ``dragon_msgs/PathPiece`` or dicts
(``piece_of``). A value a field cannot hold is a ``ValueError`` naming the field; the node
checks the ranges itself and answers a refusal naming the field (``DragonError``).

>>> from dragon_msgs.srv import SetPath
>>> request = request_of(SetPath.Request, {'path': [(0, 0), (10, 0)], 'head_speed': 2})
>>> [(p.pose.position.x, p.pose.position.y) for p in request.path.poses], request.head_speed
([(0.0, 0.0), (10.0, 0.0)], 2.0)
>>> piece_of({'kind': 'arc', 'center': (0, 0), 'radius': 5.0, 'sweep_angle': 3.14}).kind
1
"""

import operator

from dragon_msgs.msg import PathPiece
from dragon_ros.graph_names import FRAME_ID
from geometry_msgs.msg import Point, PoseStamped
from nav_msgs.msg import Path
import numpy as np

__all__ = ['FRAME_ID', 'path_of', 'piece_of', 'request_of']

_KINDS = {'line': PathPiece.LINE, 'arc': PathPiece.ARC, 'spiral': PathPiece.SPIRAL}
_POINTS = ('start', 'end', 'center')
_NUMBERS = ('radius', 'start_angle', 'sweep_angle', 'pitch', 'theta_start', 'theta_end')
_UINT32_MAX = 2 ** 32 - 1


def path_of(points, frame_id=FRAME_ID):
    """
    Return ``points`` as a ``nav_msgs/Path`` (a Path is returned as it is; None: empty).

    ``points``: (N, 2) array-like of x, y (m) in the dragon's frame; orientations identity.
    """
    if isinstance(points, Path):
        return points
    path = Path()
    path.header.frame_id = frame_id
    if points is None:
        return path
    xy = np.asarray(points, dtype=float)
    if xy.size == 0:
        return path
    if xy.ndim != 2 or xy.shape[1] != 2:
        raise ValueError('a path is an (N, 2) array of points (m) or a nav_msgs/Path, got an '
                         'array of shape %s' % (xy.shape,))
    for x, y in xy.tolist():
        pose = PoseStamped()
        pose.header.frame_id = frame_id
        pose.pose.position.x, pose.pose.position.y = x, y
        pose.pose.orientation.w = 1.0
        path.poses.append(pose)
    return path


def _point(value, key):
    if isinstance(value, Point):
        return value
    xy = np.asarray(value, dtype=float).ravel()
    if xy.size not in (2, 3):
        raise ValueError("piece key '%s' is a point (x, y) in m, got %r" % (key, value))
    return Point(x=float(xy[0]), y=float(xy[1]))


def piece_of(value):
    """
    Return ``value`` as a ``dragon_msgs/PathPiece`` (a PathPiece is returned as it is).

    A dict has ``kind`` ('line', 'arc', 'spiral' or PathPiece.LINE / ARC / SPIRAL), points
    ``start``, ``end``, ``center`` as (x, y) m, and numbers ``radius`` (m), ``start_angle``,
    ``sweep_angle`` (rad), ``pitch`` (m), ``theta_start``, ``theta_end`` (rad); keys left out
    are 0 (msg/PathPiece.msg says which each kind uses).
    """
    if isinstance(value, PathPiece):
        return value
    if not isinstance(value, dict):
        raise ValueError('a piece is a dragon_msgs/PathPiece or a dict, got %r' % (value,))
    unknown = sorted(set(value) - {'kind'} - set(_POINTS) - set(_NUMBERS))
    if unknown:
        raise ValueError('piece keys %s are not PathPiece fields (kind, %s)'
                         % (', '.join(unknown), ', '.join(_POINTS + _NUMBERS)))
    kind = value.get('kind', PathPiece.LINE)
    if isinstance(kind, str):
        if kind.lower() not in _KINDS:
            raise ValueError("piece kind must be one of %s, got '%s'" % (', '.join(_KINDS), kind))
        kind = _KINDS[kind.lower()]
    piece = PathPiece(kind=int(kind))
    for key in _POINTS:
        if key in value:
            setattr(piece, key, _point(value[key], key))
    for key in _NUMBERS:
        if key in value:
            setattr(piece, key, float(value[key]))
    return piece


def _value(field_type, value):
    """Return ``value`` in the form a field of ``field_type`` (rosidl's name) takes."""
    if field_type in ('double', 'float'):
        return float(value)
    if field_type.startswith(('uint', 'int')):
        number = operator.index(value)
        if field_type == 'uint32' and not 0 <= number <= _UINT32_MAX:
            raise ValueError('must be in [0, %d], got %d' % (_UINT32_MAX, number))
        return number
    if field_type == 'string':
        return str(value)
    if field_type == 'sequence<double>':
        return np.asarray(value if value is not None else (), dtype=float).ravel()
    if field_type == 'nav_msgs/Path':
        return path_of(value)
    if field_type == 'sequence<dragon_msgs/PathPiece>':
        return [piece_of(p) for p in (value or ())]
    return value


def request_of(message_type, fields):
    """
    Return ``message_type()`` with each of ``fields`` (name -> plain value) set.

    A name that is no field of the message is a TypeError; a value the field cannot hold a
    ValueError naming the field.
    """
    types = message_type.get_fields_and_field_types()
    message = message_type()
    for name, value in fields.items():
        if name not in types:
            raise TypeError("%s has no field '%s' (its fields: %s)"
                            % (message_type.__name__, name, ', '.join(types)))
        try:
            setattr(message, name, _value(types[name], value))
        except (AssertionError, TypeError, ValueError) as error:
            raise ValueError("field '%s' (%s): %s" % (name, types[name], error)) from None
    return message
