"""
Scenario time of a playback that can change speed, pause, restart and loop (pure, no rclpy).

Two clocks come out of one count, the scenario seconds *played*: it grows by ``scale`` seconds
per second of the driving clock (the node clock, or a steady clock when the node publishes
/clock), stands still while held, while paused (``scale`` 0) and after the end of a playback
that does not loop, and never goes back. The scenario time is ``t0`` plus what was played since
the last restart (wrapped into the window when looping); ``played_s`` itself is what the
kinematics node publishes on /clock, a ROS time that is monotone and never negative (scenario
times can be: the turnaround window starts at -100 s) and equals the scenario time as long as
a playback that starts at t = 0 is not restarted.

>>> p = Playback((0.0, 10.0), scale=2.0, loop=False, now_s=0.0)
>>> p.at(3.0)
(6.0, False, 6.0)
>>> p.set_scale(0.0, now_s=3.0); p.at(100.0)      # paused
(6.0, False, 6.0)
>>> p.set_scale(1.0, now_s=100.0); p.at(103.0)    # resumed where it stood
(9.0, False, 9.0)
>>> p.at(200.0)                                    # past the end: both stop
(10.0, True, 10.0)
>>> p.restart((0.0, 10.0), now_s=200.0); p.at(201.0)
(1.0, False, 11.0)
"""

import math

__all__ = ['Playback']


class Playback:
    """Scenario time (s) and played seconds (s) as functions of a driving clock's time (s)."""

    def __init__(self, window, scale, loop, now_s, held=False):
        self.loop = bool(loop)
        self._scale = float(scale)
        self._played_at_anchor, self._anchor_s, self._held = 0.0, float(now_s), True
        self._played_at_restart, self._window = 0.0, (0.0, math.inf)
        self.restart(window, now_s, held)

    def restart(self, window, now_s, held=False):
        """Play ``window`` (t0, t1) from t0 at ``now_s``; ``held``: not before ``release``."""
        self._played_at_anchor = self._played(now_s)
        self._anchor_s = float(now_s)
        self._played_at_restart = self._played_at_anchor
        self._window = (float(window[0]), float(window[1]))
        self._held = bool(held)

    def release(self, now_s):
        """End a hold: scenario time starts to run from t0 at ``now_s``."""
        self._anchor_s, self._held = float(now_s), False

    def set_scale(self, scale, now_s):
        """From ``now_s`` on, play ``scale`` scenario seconds per second (0 = pause)."""
        self._played_at_anchor = self._played(now_s)
        self._anchor_s, self._scale = float(now_s), float(scale)

    def _unclipped(self, now_s):
        if self._held:
            return self._played_at_anchor
        return self._played_at_anchor + self._scale * max(now_s - self._anchor_s, 0.0)

    def _played(self, now_s):
        span = self._window[1] - self._window[0]
        played = self._unclipped(now_s)
        return played if self.loop else min(played, self._played_at_restart + span)

    def at(self, now_s):
        """Return (scenario time s, whether playback has passed t1, played seconds s)."""
        played = self._unclipped(now_s)
        since = played - self._played_at_restart
        t0, t1 = self._window
        if since <= t1 - t0:
            return t0 + since, False, played
        if self.loop and t1 > t0:
            return t0 + math.fmod(since, t1 - t0), False, played
        return t1, True, self._played_at_restart + (t1 - t0)
