"""
Every number a user can give the graph, in one table: name, unit, default and sound range.

``DRAGON``: the keys of the dragon description. Design notes: docs/kinematics.md#inputs
"""

from dataclasses import dataclass, replace
import math
import numbers
import re

from . import contest
from .arguments import shown

__all__ = ['check_frame_id', 'FRAME_ID_MAX', 'Quantity', 'DRAGON', 'DRAGON_BY_NAME',
           'COIL_IN_PITCH', 'TURNAROUND_PITCH',
           'HEAD_SPEED', 'TURNAROUND_RADIUS', 'RADIUS_RATIO', 'SPEED_LIMIT', 'PITCH',
           'SCENARIO_TIME', 'WINDOW_SPAN', 'PITCH_TOLERANCE', 'GA_POPULATION', 'GA_GENERATIONS',
           'PATH_LENGTH', 'ARC_RADIUS', 'SPIRAL_PITCH', 'SPIRAL_THETA']


@dataclass(frozen=True)
class Quantity:
    """
    One input of the graph and the closed range [``low``, ``high``] in which it is accepted.

    >>> COIL_IN_PITCH.range_text(), COIL_IN_PITCH.or_default(0.0)   # a request's 0: the default
    ('[0.05, 10] m', 0.55)

    Parameters
    ----------
    name, unit, description : str
        The parameter, key or request field; its SI unit ('' for a ratio or a count); one line
        for the parameter descriptors and the .srv comments.
    default : float or int
        The contest's value; an int default makes the quantity a count.
    low, high : float
        The range, both ends included.

    """

    name: str
    unit: str
    default: object
    low: float
    high: float
    description: str

    @property
    def is_count(self):
        """Whether the quantity is an integer count (its default is an int)."""
        return isinstance(self.default, int) and not isinstance(self.default, bool)

    def range_text(self):
        """Return the range as the messages and the .srv comments write it: '[0.05, 10] m'."""
        unit = (' ' + self.unit) if self.unit else ''
        return '[%s, %s]%s' % (_number(self.low), _number(self.high), unit)

    def check(self, value, label=None):
        """Return ``value`` (int for a count) in range; ValueError naming ``label`` or the name."""
        label = label or self.name
        if isinstance(value, bool) or not isinstance(value, numbers.Real):
            raise ValueError('%s must be a number, got %s' % (label, _shown(value)))
        if self.is_count:
            if isinstance(value, numbers.Integral):
                value = int(value)
            elif math.isfinite(value) and float(value).is_integer():
                value = int(value)
            else:
                raise ValueError('%s must be a whole number, got %r' % (label, value))
        else:
            value = float(value)
        if not self.low <= value <= self.high:
            raise ValueError('%s must be in %s, got %r' % (label, self.range_text(), value))
        return value

    def or_default(self, value, default=None, label=None):
        """Return ``default`` (None: the quantity's own) for a request field's 0, else check."""
        default = self.default if default is None else default
        if not isinstance(value, bool) and isinstance(value, numbers.Real) and value == 0:
            return default
        try:
            return self.check(value, label)
        except ValueError as error:
            unit = (' ' + self.unit) if self.unit else ''
            raise ValueError(str(error).replace(' must be ', ' must be 0 (= %s%s) or ' % (
                _number(default) if float(default).is_integer() else '%g' % default, unit), 1)
            ) from None


def _number(value):
    return '%d' % value if float(value).is_integer() and abs(value) < 1e7 else '%g' % value


def _shown(value, limit=60):
    text = repr(value)
    return text if len(text) <= limit else text[:limit] + '...'


# --- the dragon description: the benches (why each range ends where it does: docs/kinematics.md)
HEAD_LENGTH = Quantity('head_length', 'm', contest.HEAD_BENCH_LENGTH_M, 0.01, 100.0,
                       'Length of the head bench')
BODY_LENGTH = Quantity('body_length', 'm', contest.BODY_BENCH_LENGTH_M, 0.01, 100.0,
                       'Length of each body bench and of the tail bench')
WIDTH = Quantity('width', 'm', contest.BENCH_WIDTH_M, 0.001, 10.0, 'Width of every bench')
HOLE_OFFSET = Quantity('hole_offset', 'm', contest.HANDLE_OFFSET_M, 0.0005, 50.0,
                       'Distance from a bench end to the centre of its handle hole')
N_BENCHES = Quantity('n_benches', '', contest.N_BENCHES, 3, 10000,
                     'Number of benches (head + body + tail); handles = benches + 1')

# --- the dragon description: the scenarios -----------------------------------------------------
PITCH = Quantity('pitch', 'm', contest.COIL_IN_PITCH_M, 0.05, 10.0,
                 'Spiral pitch (distance between neighbouring rings)')
COIL_IN_PITCH = replace(PITCH, name='coil_in_pitch',
                        description='Spiral pitch of the coil-in (problems 1 and 2)')
TURNAROUND_PITCH = replace(PITCH, name='turnaround_pitch', default=contest.TURNAROUND_PITCH_M,
                           description='Spiral pitch of the turnaround (problems 4 and 5)')
HEAD_SPEED = Quantity('head_speed', 'm/s', contest.HEAD_SPEED_M_S, 1e-3, 100.0,
                      'Speed of the head front handle along its path')
START_ANGLE = Quantity('start_angle', 'rad', contest.COIL_IN_THETA0_RAD, 0.1, 10000.0,
                       'Polar angle of the head front handle on the coil-in spiral at t = 0')
TURNAROUND_RADIUS = Quantity('turnaround_radius', 'm', contest.TURNAROUND_RADIUS_M, 0.5, 100.0,
                             'Radius of the turnaround circle (where the S-curve starts)')
RADIUS_RATIO = Quantity('radius_ratio', '', contest.RADIUS_RATIO, 0.05, 20.0,
                        'First arc radius / second arc radius of the S-curve')
SPEED_LIMIT = Quantity('speed_limit', 'm/s', contest.SPEED_LIMIT_M_S, 1e-3, 1000.0,
                       'Largest speed allowed for any handle (problem 5)')

#: The dragon description, in the order the parameters files and the README list it.
DRAGON = (HEAD_LENGTH, BODY_LENGTH, WIDTH, HOLE_OFFSET, N_BENCHES, COIL_IN_PITCH,
          TURNAROUND_PITCH, HEAD_SPEED, START_ANGLE, TURNAROUND_RADIUS, RADIUS_RATIO,
          SPEED_LIMIT)
DRAGON_BY_NAME = {q.name: q for q in DRAGON}
GEOMETRY_KEYS = ('head_length', 'body_length', 'width', 'hole_offset', 'n_benches')

# --- fields of requests and parameters besides the dragon --------------------------------------
SCENARIO_TIME = Quantity('time', 's', 0.0, -1e6, 1e6, 'Scenario time')
WINDOW_SPAN = Quantity('window_span', 's', 200.0, 1e-6, 2000.0,
                       'Length of the time window of the maximum head speed')
PITCH_TOLERANCE = Quantity('tolerance', 'm', 1e-6, 1e-12, 1.0,
                           'Width of the final bracket of the minimal-pitch search')
GA_POPULATION = Quantity('population', '', 12, 2, 1000,
                         'Designs per generation of the turnaround GA')
GA_GENERATIONS = Quantity('generations', '', 12, 1, 100000,
                          'Generation cap of the turnaround GA')

# --- a path of your own (msg/PathPiece, srv/SetPath, srv/FirstContact, srv/PathHeadSpeed) -------
PATH_POSES = Quantity('poses', '', 100000, 2, 100000,
                      'Poses of a path of your own (at least two distinct)')
PATH_PIECES = Quantity('pieces', '', 100000, 1, 100000, 'Pieces of a path of your own')
PATH_LENGTH = Quantity('path_length', 'm', 100000.0, 0.0, 100000.0,
                       'Length of a path of your own')
PATH_COORDINATE = Quantity('coordinate', 'm', 0.0, -1e6, 1e6,
                           'x or y of a point or centre of a path of your own')
LINE_LENGTH = Quantity('line_length', 'm', 1.0, 0.0, 100000.0, 'Length of a line piece')
ARC_RADIUS = Quantity('radius', 'm', 1.0, 0.001, 100000.0, 'Radius of an arc piece')
ARC_START_ANGLE = Quantity('start_angle', 'rad', 0.0, -10000.0, 10000.0,
                           "Polar angle of an arc piece's start about its centre")
SPIRAL_PITCH = replace(PITCH, description='Pitch of a spiral piece (|pitch|)')
SPIRAL_THETA = Quantity('theta', 'rad', 0.0, 0.0, 10000.0,
                        'Polar angle at either end of a spiral piece')


#: Longest frame name taken (characters): tf2 sets no limit, but every frame name is copied
#: into every message; 256 is far beyond any name in use.
FRAME_ID_MAX = 256
#: Frames a list parameter may name (``same_frames``): each path's check looks through them.
FRAME_IDS_MAX = 64
_FRAME_NAME = re.compile(r'[A-Za-z0-9_./-]+')


def check_frame_ids(frame_ids, what='same_frames'):
    """Raise ValueError unless ``frame_ids`` is at most FRAME_IDS_MAX frame names."""
    if len(frame_ids) > FRAME_IDS_MAX:
        raise ValueError('%s: %d frames, at most %d' % (what, len(frame_ids), FRAME_IDS_MAX))
    for frame_id in frame_ids:
        check_frame_id(frame_id, what)


def check_frame_id(frame_id, what='frame_id'):
    """
    Raise ValueError unless ``frame_id`` is a frame name.

    A frame name is 1 to FRAME_ID_MAX characters, each a letter, digit, '_', '.', '/' or '-'
    (what tf2's tools print and parse unquoted).

    Parameters
    ----------
    frame_id : str
        The name checked.
    what : str
        What it is, named in the refusal (a parameter, a path's header).

    Raises
    ------
    ValueError
        Empty, longer than FRAME_ID_MAX, or a character outside the set, with the name cut.

    Examples
    --------
    >>> check_frame_id('dragon')
    >>> check_frame_id('')
    Traceback (most recent call last):
        ...
    ValueError: frame_id is empty: name a frame

    """
    if not isinstance(frame_id, str) or not frame_id:
        raise ValueError('%s is empty: name a frame' % what)
    if len(frame_id) > FRAME_ID_MAX:
        raise ValueError('%s %s is longer than %d characters'
                         % (what, shown(frame_id), FRAME_ID_MAX))
    if not _FRAME_NAME.fullmatch(frame_id):
        raise ValueError("%s %s has characters other than letters, digits and '_./-'"
                         % (what, shown(frame_id)))
