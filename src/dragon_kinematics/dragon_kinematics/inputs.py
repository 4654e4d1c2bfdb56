"""
Every number a user can give the graph, in one table: name, unit, default and sound range.

A ``Quantity`` is one input: a key of the dragon description (``DRAGON``: the benches and the
scenario settings every node, ``dragon_answer`` and the main job read), or another field that
requests and parameters share (``SCENARIO_TIME``, ``PITCH_TOLERANCE``, ``GA_POPULATION``...).
Its range is the one inside which every computation is sound: numerically (no underflow, no
overflow: 5e-324 is finite and positive but not a pitch) and in cost (each answer ends within
the request budgets). The parameter descriptors, the request checks and the ``.srv`` comments
all read their ranges from here (``tests/test_input_ranges.py`` holds the .srv files to it), so a
parameter and the request field that mean the same thing have the same range. Defaults are the
contest's (``contest``); no number of the problem is typed here.

>>> PITCH_TOLERANCE.check(1e-6)
1e-06
>>> COIL_IN_PITCH.check(5e-324)
Traceback (most recent call last):
    ...
ValueError: coil_in_pitch must be in [0.05, 10] m, got 5e-324
>>> COIL_IN_PITCH.or_default(0.0, label='pitch')   # a request field: 0 means the default
0.55
>>> COIL_IN_PITCH.or_default(-1.0, label='pitch')
Traceback (most recent call last):
    ...
ValueError: pitch must be 0 (= 0.55 m) or in [0.05, 10] m, got -1.0
"""

from dataclasses import dataclass, replace
import math
import numbers

from . import contest

__all__ = ['Quantity', 'DRAGON', 'DRAGON_BY_NAME', 'GEOMETRY_KEYS', 'HEAD_LENGTH', 'BODY_LENGTH',
           'WIDTH', 'HOLE_OFFSET', 'N_BENCHES', 'COIL_IN_PITCH', 'TURNAROUND_PITCH',
           'HEAD_SPEED', 'START_ANGLE', 'TURNAROUND_RADIUS', 'RADIUS_RATIO', 'SPEED_LIMIT',
           'PITCH', 'SCENARIO_TIME', 'WINDOW_SPAN', 'PITCH_TOLERANCE', 'GA_POPULATION',
           'GA_GENERATIONS', 'PATH_POSES', 'PATH_PIECES', 'PATH_LENGTH', 'PATH_COORDINATE',
           'LINE_LENGTH', 'ARC_RADIUS', 'ARC_START_ANGLE', 'SPIRAL_PITCH', 'SPIRAL_THETA']


@dataclass(frozen=True)
class Quantity:
    """
    One input of the graph and the closed range [``low``, ``high``] in which it is accepted.

    ``unit`` is SI ('' for a ratio or a count), ``default`` the contest's value; an int default
    makes the quantity a count.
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
        """
        Return ``value`` (float, or int for a count) when it lies in the range.

        Raises ValueError naming ``label`` (default: the quantity's name), the range and the
        value, for a value out of range, NaN, a non-number or a bool.
        """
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
        """
        Request-field rule: 0 means ``default`` (the quantity's own if None), else ``check``.

        The refusal says both: '<label> must be 0 (= 0.55 m) or in [0.05, 10] m, got -1.0'.
        """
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


# --- the dragon description: the benches -------------------------------------------------------
HEAD_LENGTH = Quantity('head_length', 'm', contest.HEAD_BENCH_LENGTH_M, 0.01, 100.0,
                       'Length of the head bench')
BODY_LENGTH = Quantity('body_length', 'm', contest.BODY_BENCH_LENGTH_M, 0.01, 100.0,
                       'Length of each body bench and of the tail bench')
WIDTH = Quantity('width', 'm', contest.BENCH_WIDTH_M, 0.001, 10.0, 'Width of every bench')
# Below half the shorter bench, checked with the lengths (``dragon.Dragon.validate``).
HOLE_OFFSET = Quantity('hole_offset', 'm', contest.HANDLE_OFFSET_M, 0.0005, 50.0,
                       'Distance from a bench end to the centre of its handle hole')
# At least 3: with fewer there is no pair of non-adjacent benches that could touch.
N_BENCHES = Quantity('n_benches', '', contest.N_BENCHES, 3, 10000,
                     'Number of benches (head + body + tail); handles = benches + 1')

# --- the dragon description: the scenarios -----------------------------------------------------
# Any spiral pitch: both scenarios' and the ends of the minimal-pitch search's bracket.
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
# Problem 5's window is in time and the head travels speed_limit x span metres in it.
WINDOW_SPAN = Quantity('window_span', 's', 200.0, 1e-6, 2000.0,
                       'Length of the time window of the maximum head speed')
PITCH_TOLERANCE = Quantity('tolerance', 'm', 1e-6, 1e-12, 1.0,
                           'Width of the final bracket of the minimal-pitch search')
GA_POPULATION = Quantity('population', '', 12, 2, 1000,
                         'Designs per generation of the turnaround GA')
GA_GENERATIONS = Quantity('generations', '', 12, 1, 100000,
                          'Generation cap of the turnaround GA')

# --- a path of your own (msg/PathPiece, srv/SetPath, srv/FirstContact, srv/PathHeadSpeed) -------
# The head speed and the speed limit of those requests are HEAD_SPEED and SPEED_LIMIT.
PATH_POSES = Quantity('poses', '', 100000, 2, 100000,
                      'Poses of a path of your own (at least two distinct)')
PATH_PIECES = Quantity('pieces', '', 100000, 1, 100000, 'Pieces of a path of your own')
# Work grows with the length (the whole motion is placed and searched), hence a cap; also the
# longest line piece.
PATH_LENGTH = Quantity('path_length', 'm', 100000.0, 0.0, 100000.0,
                       'Length of a path of your own')
# Far from the origin a float64 no longer resolves 1e-9 m (2.2e-16 x 1e6 m = 2.2e-10 m).
PATH_COORDINATE = Quantity('coordinate', 'm', 0.0, -1e6, 1e6,
                           'x or y of a point or centre of a path of your own')
# Also > 0 (checked by the route: a line piece needs two distinct ends).
LINE_LENGTH = Quantity('line_length', 'm', 1.0, 0.0, 100000.0, 'Length of a line piece')
ARC_RADIUS = Quantity('radius', 'm', 1.0, 0.001, 100000.0, 'Radius of an arc piece')
# cos and sin of larger angles lose digits; the sweep is 0 < |sweep_angle| <= 2 pi (checked by
# the route).
ARC_START_ANGLE = Quantity('start_angle', 'rad', 0.0, -10000.0, 10000.0,
                           "Polar angle of an arc piece's start about its centre")
# |pitch|: a negative pitch is the point reflection of the spiral through its centre (the
# contest's coil-out), see ``route``.
SPIRAL_PITCH = replace(PITCH, description='Pitch of a spiral piece (|pitch|)')
SPIRAL_THETA = Quantity('theta', 'rad', 0.0, 0.0, 10000.0,
                        'Polar angle at either end of a spiral piece')
