"""
The kinematics node's scenario settings, checked and turned into a scenario (pure, no rclpy).

A node-level setting of 0 means the contest's default: pitch 0 is the scenario's pitch (0.55 m
coil-in, 1.7 m turnaround), head speed 0 is 1 m/s, the window 0..0 is the scenario's table
window (0..300 s coil-in, -100..100 s turnaround).

>>> scenario_window('turnaround', 0.0, 0.0)
(-100.0, 100.0)
>>> build_scenario('coil_in', 0.0, 0.0, BenchGeometry()).pitch
0.55
"""

import math

from . import contest
from .bench import BenchGeometry  # noqa: F401  (the doctest's geometry)
from .refusal import shown
from .scenarios import coil_in, turnaround

__all__ = ['DEFAULT_PITCH', 'DEFAULT_WINDOW', 'SCENARIOS', 'build_scenario', 'scenario_window']

SCENARIOS = ('coil_in', 'turnaround')
DEFAULT_PITCH = {'coil_in': contest.COIL_IN_PITCH_M, 'turnaround': contest.TURNAROUND_PITCH_M}
DEFAULT_WINDOW = {'coil_in': contest.COIL_IN_WINDOW_S,
                  'turnaround': contest.TURNAROUND_WINDOW_S}


def _check_scenario(name):
    if name not in SCENARIOS:
        raise ValueError('scenario must be one of %s, got %s' % (', '.join(SCENARIOS),
                                                                 shown(name)))


def build_scenario(name, pitch, head_speed, geometry):
    """Build a scenario from node-level settings (0 pitch = the scenario's default pitch)."""
    _check_scenario(name)
    for label, value in (('pitch', pitch), ('head_speed', head_speed)):
        if not math.isfinite(value) or value < 0.0:
            raise ValueError('%s must be finite and >= 0 (0 = default), got %r' % (label, value))
    pitch = pitch or DEFAULT_PITCH[name]
    head_speed = head_speed or contest.HEAD_SPEED_M_S
    factory = coil_in if name == 'coil_in' else turnaround
    return factory(pitch=pitch, head_speed=head_speed, geometry=geometry)


def scenario_window(name, t_start, t_end):
    """Return the playback window (s); 0 and 0 = the scenario's default window."""
    _check_scenario(name)
    if t_start == 0.0 and t_end == 0.0:
        return DEFAULT_WINDOW[name]
    if not (math.isfinite(t_start) and math.isfinite(t_end)) or t_end <= t_start:
        raise ValueError('need finite t_start < t_end, got [%r, %r]' % (t_start, t_end))
    return t_start, t_end
