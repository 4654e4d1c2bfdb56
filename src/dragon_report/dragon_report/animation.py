"""
Animated GIFs of the dragon for the run folder: Pillow draws and encodes, no rclpy, no display.

Pure: every function takes plain arrays (metres, seconds, the dragon's frame) plus the bench
geometry. Each frame is drawn straight into a palette image (``P`` mode) with the benches as
their true rectangles (``dragon_collision.rectangles``), so the GIF needs no colour
quantisation and stays small; frames are subsampled to at most ``max_frames`` and the view is
fixed for the whole animation so that the picture does not jump.

Colours (palette index: RGB): head gold, body blue, tail purple, touching benches red.

>>> from dragon_kinematics.scenarios import coil_in
>>> import numpy as np, tempfile, os
>>> times = np.linspace(0.0, 10.0, 5)
>>> positions = coil_in().state(times).positions.transpose(1, 0, 2)
>>> path = os.path.join(tempfile.mkdtemp(), 'demo.gif')
>>> info = write_animation(path, times, positions, coil_in().geometry, size_px=120,
...                        progress=None)
>>> info.frames
5
"""

from dataclasses import dataclass
from pathlib import Path
import time

from dragon_collision.rectangles import bench_rectangles
from dragon_kinematics import contest
import numpy as np
from PIL import Image, ImageDraw

__all__ = ['AnimationInfo', 'COLOURS', 'run_animations', 'View', 'write_animation']

COLOURS = {'background': (255, 255, 255), 'outline': (60, 60, 60), 'text': (20, 20, 20),
           'head': (241, 196, 15), 'body': (46, 134, 193), 'tail': (125, 60, 152),
           'touching': (227, 26, 28), 'circle': (170, 170, 170)}
_INDEX = {name: i for i, name in enumerate(COLOURS)}
MAX_BYTES = 10 * 1024 * 1024


@dataclass(frozen=True)
class View:
    """Metres to pixels: x_px = (x - x0) * scale, y_px = (y1 - y) * scale (y up on screen)."""

    x0: float
    y1: float
    scale: float
    size_px: int

    def to_pixels(self, points):
        """Return pixel coordinates (N, 2) of points (N, 2) in metres."""
        points = np.asarray(points, dtype=float).reshape(-1, 2)
        return np.column_stack([(points[:, 0] - self.x0) * self.scale,
                                (self.y1 - points[:, 1]) * self.scale])


@dataclass(frozen=True)
class AnimationInfo:
    """What was written: path, number of frames, size_bytes, encoding time (s), the view."""

    path: Path
    frames: int
    size_bytes: int
    seconds: float
    view: View


def _view(positions, size_px, bounds, pad_m=1.0):
    if bounds is None:
        flat = positions.reshape(-1, 2)
        lo, hi = flat.min(axis=0) - pad_m, flat.max(axis=0) + pad_m
    else:
        lo, hi = np.array(bounds[:2], dtype=float), np.array(bounds[2:], dtype=float)
    span = float(max(hi - lo))
    centre = 0.5 * (lo + hi)
    return View(x0=centre[0] - span / 2, y1=centre[1] + span / 2, scale=size_px / span,
                size_px=size_px)


def _palette():
    flat = [c for rgb in COLOURS.values() for c in rgb]
    return flat + [0] * (768 - len(flat))


def draw_frame(positions, geometry, view, touching=(), caption='', circle_m=None):
    """
    Draw one frame as a palette image; return it.

    positions: (H, 2) handle centres (m); touching: bench indices drawn red; circle_m: radius
    (m) of a circle about the origin to outline (the turnaround circle), or None.
    """
    image = Image.new('P', (view.size_px, view.size_px), _INDEX['background'])
    image.putpalette(_palette())
    draw = ImageDraw.Draw(image)
    if circle_m:
        (cx, cy), = view.to_pixels([(0.0, 0.0)])
        r = circle_m * view.scale
        draw.ellipse([cx - r, cy - r, cx + r, cy + r], outline=_INDEX['circle'])
    corners = bench_rectangles(np.asarray(positions, dtype=float), geometry).corners()
    last = len(corners) - 1
    touching = {int(k) for k in touching}
    for k in range(last, -1, -1):   # the head last, on top
        colour = ('touching' if k in touching else 'head' if k == 0
                  else 'tail' if k == last else 'body')
        polygon = [tuple(p) for p in view.to_pixels(corners[k]).tolist()]
        draw.polygon(polygon, fill=_INDEX[colour], outline=_INDEX['outline'])
    if caption:
        draw.text((6, 6), caption, fill=_INDEX['text'])
    return image


def _subsample(count, max_frames):
    if count <= max_frames:
        return np.arange(count)
    return np.unique(np.linspace(0, count - 1, max_frames).round().astype(int))


def write_animation(path, times, positions, geometry, touching=None, max_frames=120,
                    size_px=480, frame_ms=80, hold_last_ms=2000, bounds=None, circle_m=None,
                    title='', progress=print):
    """
    Write an animated GIF of the dragon; return an AnimationInfo.

    times: (T,) s; positions: (T, H, 2) m; touching: None or a sequence of T collections of
    bench indices to draw red in that frame; repeated frames (same time as the one before) drawn
    once, at most ``max_frames`` frames (evenly subsampled, first and last kept), the last
    held ``hold_last_ms``; bounds: (xmin, ymin, xmax, ymax) m or
    None (all positions, 1 m margin). ``progress(text)`` is told every 10 % (None: silent).
    Raises ValueError on empty or inconsistent input.
    """
    times = np.asarray(times, dtype=float)
    positions = np.asarray(positions, dtype=float)
    if times.ndim != 1 or not times.size or positions.shape != (times.size, geometry.n_handles,
                                                                2):
        raise ValueError('need times (T,) and positions (T, %d, 2), got %s and %s'
                         % (geometry.n_handles, times.shape, positions.shape))
    if not np.all(np.isfinite(positions)):
        raise ValueError('positions contain NaN or inf')
    if touching is not None and len(touching) != times.size:
        raise ValueError('touching needs one entry per frame (%d), got %d'
                         % (times.size, len(touching)))
    started = time.monotonic()
    # A frozen playback repeats its frame (the bag's t = 0 frames before playback starts);
    # one of them is enough, and the GIF writer would merge identical frames anyway.
    distinct = np.flatnonzero(np.r_[True, np.diff(times) != 0.0])
    keep = distinct[_subsample(distinct.size, max_frames)]
    view = _view(positions[keep], size_px, bounds)
    frames, step = [], max(1, len(keep) // 10)
    for n, i in enumerate(keep):
        caption = '%st = %.2f s' % (title + '  ' if title else '', times[i])
        frames.append(draw_frame(positions[i], geometry, view,
                                 touching[i] if touching is not None else (), caption, circle_m))
        if progress is not None and (n + 1) % step == 0:
            progress('%s: frame %d of %d' % (Path(path).name, n + 1, len(keep)))
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    durations = [frame_ms] * (len(frames) - 1) + [max(frame_ms, hold_last_ms)]
    frames[0].save(path, save_all=True, append_images=frames[1:], duration=durations, loop=0,
                   optimize=False, disposal=1)
    size = path.stat().st_size
    if size > MAX_BYTES:
        raise ValueError('%s is %d bytes, over the %d-byte bound: lower max_frames or size_px'
                         % (path, size, MAX_BYTES))
    seconds = time.monotonic() - started
    if progress is not None:
        progress('%s: %d frames, %.1f MB, %.1f s' % (path.name, len(frames), size / 1e6, seconds))
    return AnimationInfo(path, len(frames), size, seconds, view)


def run_animations(figures_dir, times, positions, touching, config, final_pair=(),
                   progress=print, route=None):
    """
    Write the run folder's animations; return {name: AnimationInfo or error text}.

    ``coil_in.gif``: the recorded playback (times (T,) s, positions (T, H, 2) m, touching: T
    collections of benches in contact, from the bag), with ``final_pair`` (the coil-in limit's
    pair) red on the last frame. ``turnaround.gif``: the S-curve turnaround of ``config`` (a
    report.ReportConfig), t = -100 .. 100 s from the kinematics core, framed on the turnaround
    circle. ``route``: (frames, points) of a path of the graph's own played after the coil-in
    (frames: times, positions, touching from the bag; points (N, 2) m, the path, drawn framed on
    it with a 12 m margin) gives ``your_path.gif``. One failing animation does not stop another.
    """
    figures_dir = Path(figures_dir)
    out = {}
    if len(times):
        touching = [set(t) for t in touching]
        touching[-1] |= set(final_pair)
        try:
            out['coil_in.gif'] = write_animation(
                figures_dir / 'coil_in.gif', times, positions, config.geometry, touching,
                title='coil-in', progress=progress)
        except (ValueError, OSError) as error:
            out['coil_in.gif'] = '%s: %s' % (type(error).__name__, error)
    try:
        scenario = config.dragon.turnaround()
        t = np.linspace(*contest.TURNAROUND_WINDOW_S, 241)
        span = 2.6 * config.turnaround_radius
        out['turnaround.gif'] = write_animation(
            figures_dir / 'turnaround.gif', t, scenario.state(t).positions.transpose(1, 0, 2),
            config.geometry, bounds=(-span, -span, span, span),
            circle_m=config.turnaround_radius, title='turnaround', progress=progress)
    except (ValueError, OSError) as error:
        out['turnaround.gif'] = '%s: %s' % (type(error).__name__, error)
    if route is not None:
        out['your_path.gif'] = _route_animation(figures_dir / 'your_path.gif', route, config,
                                                progress)
    return out


def _route_animation(path, route, config, progress):
    """Write the animation of a played path (``run_animations``); return its info or error."""
    frames, points = route
    points = np.asarray(points, dtype=float)
    low, high = points.min(axis=0) - 12.0, points.max(axis=0) + 12.0
    try:
        return write_animation(path, frames['times'], frames['positions'], config.geometry,
                               [set(t) for t in frames['touching']],
                               bounds=(low[0], low[1], high[0], high[1]),
                               title='your path', progress=progress)
    except (ValueError, OSError) as error:
        return '%s: %s' % (type(error).__name__, error)
