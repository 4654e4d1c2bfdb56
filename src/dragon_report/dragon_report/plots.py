"""
Figures of the main job's report: matplotlib (Agg, no display), one PNG per function.

Pure: no rclpy. Every function takes plain numpy data (metres, seconds, m/s, in the dragon's
frame: origin at the spiral centre) plus the bench geometry, writes one PNG and returns its
path. Benches are drawn as their true 0.30 m wide rectangles (from
``dragon_collision.rectangles``) on equal axes, so a picture of the dragon is to scale.
"""

from pathlib import Path

from dragon_collision.rectangles import bench_rectangles
import matplotlib

matplotlib.use('Agg')

from matplotlib.collections import PolyCollection  # noqa: E402  (after choosing the backend)
from matplotlib.patches import Circle  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

DPI = 120
HEAD_COLOR = '#c0392b'
BODY_COLOR = '#2e86c1'
TAIL_COLOR = '#7d3c98'


def _save(fig, path):
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=DPI)
    plt.close(fig)
    return path


def _check_positions(positions, geometry):
    positions = np.asarray(positions, dtype=float)
    if positions.shape != (geometry.n_handles, 2):
        raise ValueError('positions must have shape (%d, 2), got %s'
                         % (geometry.n_handles, positions.shape))
    if not np.all(np.isfinite(positions)):
        raise ValueError('positions contain NaN or inf')
    return positions


def draw_benches(ax, positions, geometry, highlight=(), alpha=0.85):
    """
    Draw every bench of one frame on ``ax`` as its true-size rectangle.

    positions: (H, 2) m handle centres; highlight: bench indices filled in orange (e.g. a
    colliding pair). Returns the (B, 4, 2) corner array drawn.
    """
    positions = _check_positions(positions, geometry)
    corners = bench_rectangles(positions, geometry).corners()
    colors = [BODY_COLOR] * len(corners)
    colors[0] = HEAD_COLOR
    colors[-1] = TAIL_COLOR
    for k in highlight:
        colors[int(k)] = '#f39c12'
    ax.add_collection(PolyCollection(corners, facecolors=colors, edgecolors='k',
                                     linewidths=0.3, alpha=alpha))
    ax.plot(positions[:, 0], positions[:, 1], '.', color='k', markersize=1.0)
    return corners


def _frame_axes(ax, corners, pad=0.5):
    lo = corners.reshape(-1, 2).min(axis=0) - pad
    hi = corners.reshape(-1, 2).max(axis=0) + pad
    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(lo[1], hi[1])
    ax.set_aspect('equal')
    ax.set_xlabel('x (m)')
    ax.set_ylabel('y (m)')
    ax.grid(True, linewidth=0.3)


def plot_dragon_snapshots(path, times, positions, geometry, title='Coil-in'):
    """
    Draw the dragon to scale at several times, one panel each.

    times: (T,) s; positions: (H, T, 2) m. All panels share one extent, so sizes compare.
    """
    times = np.asarray(times, dtype=float)
    positions = np.asarray(positions, dtype=float)
    if positions.ndim != 3 or positions.shape[1] != times.size or times.size < 1:
        raise ValueError('positions must be (H, T, 2) with T = len(times)')
    n = times.size
    cols = int(np.ceil(np.sqrt(n)))
    rows = int(np.ceil(n / cols))
    fig, axes = plt.subplots(rows, cols, figsize=(4.2 * cols, 4.2 * rows), squeeze=False)
    every = []
    for i, t in enumerate(times):
        ax = axes.flat[i]
        every.append(draw_benches(ax, positions[:, i, :], geometry))
        ax.set_title('%s, t = %g s' % (title, t))
    allc = np.concatenate(every)
    for i in range(n):
        _frame_axes(axes.flat[i], allc)
    for j in range(n, rows * cols):
        axes.flat[j].set_visible(False)
    fig.tight_layout()
    return _save(fig, path)


def plot_contact(path, positions, geometry, bench_a, bench_b, time, inset_half_width=1.5):
    """
    Draw the dragon at the coil-in limit, the touching pair marked, with a zoom inset.

    positions: (H, 2) m at ``time`` (s); bench_a < bench_b: the pair (0 = head bench); the
    inset spans +-``inset_half_width`` m about the midpoint of the pair's centres.
    """
    positions = _check_positions(positions, geometry)
    fig, ax = plt.subplots(figsize=(8.0, 8.0))
    corners = draw_benches(ax, positions, geometry, highlight=(bench_a, bench_b))
    _frame_axes(ax, corners)
    ax.set_title('Coil-in limit t = %.6f s: benches %d and %d touch'
                 % (time, bench_a, bench_b))
    centre = 0.5 * (corners[bench_a].mean(axis=0) + corners[bench_b].mean(axis=0))
    inset = ax.inset_axes([0.62, 0.62, 0.36, 0.36])
    draw_benches(inset, positions, geometry, highlight=(bench_a, bench_b))
    inset.set_xlim(centre[0] - inset_half_width, centre[0] + inset_half_width)
    inset.set_ylim(centre[1] - inset_half_width, centre[1] + inset_half_width)
    inset.set_aspect('equal')
    inset.tick_params(labelsize=6)
    inset.set_title('zoom', fontsize=7)
    ax.indicate_inset_zoom(inset, edgecolor='k')
    return _save(fig, path)


def plot_speeds(path, times, speeds, handles, labels, title):
    """
    Speeds (m/s) of chosen handles over time (s).

    times: (T,); speeds: (H, T); handles: handle indices to draw; labels: one per handle.
    """
    times = np.asarray(times, dtype=float)
    speeds = np.asarray(speeds, dtype=float)
    if speeds.ndim != 2 or speeds.shape[1] != times.size:
        raise ValueError('speeds must be (H, T) with T = len(times)')
    if len(handles) != len(labels):
        raise ValueError('need one label per handle')
    fig, ax = plt.subplots(figsize=(8.0, 4.5))
    for k, label in zip(handles, labels):
        ax.plot(times, speeds[int(k)], label=label, linewidth=1.0)
    ax.set_xlabel('t (s)')
    ax.set_ylabel('speed (m/s)')
    ax.set_title(title)
    ax.grid(True, linewidth=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    return _save(fig, path)


def plot_search_convergence(path, histories):
    """
    Bracket width (m, log scale) against iteration for each threshold search.

    histories: mapping method name -> (lower_history, upper_history, evaluations).
    """
    if not histories:
        raise ValueError('no search histories to plot')
    fig, ax = plt.subplots(figsize=(7.0, 4.5))
    for name, (lows, ups, evaluations) in histories.items():
        width = np.asarray(ups, dtype=float) - np.asarray(lows, dtype=float)
        ax.semilogy(np.arange(width.size), np.maximum(width, 1e-16), 'o-', markersize=3,
                    label='%s (%d evaluations)' % (name, evaluations))
    ax.set_xlabel('iteration')
    ax.set_ylabel('bracket width (m)')
    ax.set_title('Minimal pitch: bracket width per iteration')
    ax.grid(True, which='both', linewidth=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    return _save(fig, path)


def plot_ga_convergence(path, best_history, mean_history=None):
    """Plot the best (and mean) fitness (m) per generation of the turnaround GA."""
    best = np.asarray(best_history, dtype=float)
    if best.ndim != 1 or best.size < 1:
        raise ValueError('best_history must be a non-empty 1-D sequence')
    fig, ax = plt.subplots(figsize=(7.0, 4.5))
    ax.plot(np.arange(best.size), best, 'o-', markersize=3, label='best')
    if mean_history is not None and len(mean_history) == best.size:
        mean = np.asarray(mean_history, dtype=float)
        finite = np.isfinite(mean)
        ax.plot(np.arange(best.size)[finite], mean[finite], '-', linewidth=0.8, label='mean')
        top = np.nanpercentile(mean[finite], 90) if finite.any() else best.max()
        ax.set_ylim(best.min() - 0.05 * abs(best.min()), max(top, best.max()) * 1.02)
    ax.set_xlabel('generation')
    ax.set_ylabel('fitness (m)')
    ax.set_title('Turnaround GA: fitness per generation')
    ax.grid(True, linewidth=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    return _save(fig, path)


def plot_turnaround_path(path, pieces, radius, positions=None, geometry=None, time=None):
    """
    Draw the turnaround path: both spirals, both arcs and the turnaround circle.

    pieces: mapping label -> (N, 2) m polyline; radius: m of the circle about the origin;
    positions (H, 2) m and geometry: optionally the dragon at ``time`` (s) drawn on top.
    """
    fig, ax = plt.subplots(figsize=(8.0, 8.0))
    styles = ['-', '-', '-', '--']
    colors = ['#1f77b4', '#d62728', '#2ca02c', '#ff7f0e']
    points = []
    for i, (label, xy) in enumerate(pieces.items()):
        xy = np.asarray(xy, dtype=float)
        if xy.ndim != 2 or xy.shape[1] != 2:
            raise ValueError('piece %r must be (N, 2)' % label)
        ax.plot(xy[:, 0], xy[:, 1], styles[i % 4], color=colors[i % 4],
                linewidth=2.0 if 'arc' in label.lower() else 1.0, label=label)
        points.append(xy)
    ax.add_patch(Circle((0.0, 0.0), radius, fill=False, linestyle=':', color='k',
                        label='turnaround circle r = %g m' % radius))
    if positions is not None and geometry is not None:
        corners = draw_benches(ax, positions, geometry, alpha=0.35)
        points.append(corners.reshape(-1, 2))
        if time is not None:
            ax.set_title('Turnaround path (dragon at t = %g s)' % time)
    else:
        ax.set_title('Turnaround path')
    allp = np.concatenate(points + [np.array([[-radius, -radius], [radius, radius]])])
    extent = np.abs(allp).max() + 0.5
    ax.set_xlim(-extent, extent)
    ax.set_ylim(-extent, extent)
    ax.set_aspect('equal')
    ax.set_xlabel('x (m)')
    ax.set_ylabel('y (m)')
    ax.grid(True, linewidth=0.3)
    ax.legend(fontsize=8, loc='upper right')
    fig.tight_layout()
    return _save(fig, path)


def plot_table_residuals(path, times, labels, literal, mapped, mapping_names):
    """
    Plot the paper's Table 1 against ours: one line per printed row, residual (m) over t (s).

    literal: (R, T) paper - ours for the row each label names; mapped: (R, T) |paper| - |ours|
    under the best row mapping; mapping_names: our row each printed row holds. Log scale of
    the absolute residual (floored at 1e-7 m: equal to the printed 6 decimals).
    """
    times = np.asarray(times, dtype=float)
    fig, axes = plt.subplots(1, 2, figsize=(12, 4.8), sharey=True)
    colors = plt.cm.tab20(np.linspace(0.0, 1.0, len(labels)))
    for ax, values, title in ((axes[0], literal, 'rows read as labelled'),
                              (axes[1], mapped, 'rows under the best mapping (magnitudes)')):
        for i, label in enumerate(labels):
            name = label if ax is axes[0] else '%s = our %s' % (label, mapping_names[i])
            ax.semilogy(times, np.maximum(np.abs(values[i]), 1e-7), 'o-', color=colors[i],
                        markersize=3, linewidth=1.0, label=name)
        ax.set_title('Paper Table 1 minus ours: ' + title, fontsize=10)
        ax.set_xlabel('t (s)')
        ax.grid(True, which='both', linewidth=0.3)
        ax.legend(fontsize=6, loc='lower right', ncol=2)
    axes[0].set_ylabel('|residual| (m)')
    fig.tight_layout()
    return _save(fig, path)
