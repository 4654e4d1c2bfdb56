"""
The report's figures: which answer is drawn into which PNG under ``figures/``.

The plots themselves (matplotlib, Agg) are in ``figures``; this module only picks the data.
"""

import math
from pathlib import Path

from dragon_kinematics.turnaround_shape import turnaround_curve
import numpy as np

from . import plots
from .answers import progress_printer, SAMPLE_HANDLES


def turnaround_pieces(pitch, shape, turns_shown=2.0, n=400):
    """
    Polylines (m) of the turnaround path: coil-in spiral, its arcs, coil-out spiral.

    ``shape``: the ``TurnaroundShape``. Each spiral is drawn over ``turns_shown`` turns
    outward from the circle; returns a dict label -> (N, 2).
    """
    curve = turnaround_curve(pitch, shape)
    b = pitch / (2.0 * math.pi)
    theta = np.linspace(curve.entry_theta, curve.entry_theta + 2.0 * math.pi * turns_shown, n)
    spiral_in = np.column_stack((b * theta * np.cos(theta), b * theta * np.sin(theta)))
    pieces = {'coil-in spiral': spiral_in}
    for i, arc in enumerate(curve.arcs):
        pieces['arc %d (R%d = %.3f m)' % (i + 1, i + 1, arc.radius)] = arc.point(
            np.linspace(0.0, arc.length, n))
    pieces['coil-out spiral'] = -spiral_in
    return pieces


def write_figures(run_dir, answers, progress=None):
    """Write the report's PNGs into ``run_dir/figures``; return the paths written."""
    say = progress_printer(progress)
    config = answers.config
    geometry = config.geometry
    out = Path(run_dir) / 'figures'
    out.mkdir(parents=True, exist_ok=True)
    written = []

    def attempt(name, fn):
        try:
            written.append(fn())
            say('figure %s' % name)
        except Exception as error:  # noqa: B902 - one bad figure must not lose the others
            answers.failures['figure ' + name] = '%s: %s' % (type(error).__name__, error)
            say('figure %s FAILED: %s' % (name, error))

    scenario = config.dragon.coil_in()
    snap = np.asarray(config.snapshot_times, dtype=float)
    attempt('dragon_coil_in', lambda: plots.plot_dragon_snapshots(
        out / 'dragon_coil_in.png', snap, scenario.state(snap).positions, geometry))
    labels = ['head', 'body 1', 'body 51', 'body 101', 'body 151', 'body 201', 'tail (rear)']
    if answers.coil_in_state is not None:
        st = answers.coil_in_state
        attempt('speeds_coil_in', lambda: plots.plot_speeds(
            out / 'speeds_coil_in.png', st.times, st.speeds, SAMPLE_HANDLES, labels,
            'Coil-in (pitch %.2f m): handle speeds' % config.coil_in_pitch))
    if answers.turnaround_state is not None:
        st = answers.turnaround_state
        attempt('speeds_turnaround', lambda: plots.plot_speeds(
            out / 'speeds_turnaround.png', st.times, st.speeds, SAMPLE_HANDLES, labels,
            'Turnaround (pitch %.2f m): handle speeds' % config.turnaround_pitch))
    if answers.contact is not None:
        c = answers.contact
        attempt('coil_in_limit', lambda: plots.plot_contact(
            out / 'coil_in_limit.png', c.positions, geometry, c.bench_a, c.bench_b, c.time))
    if answers.pitch is not None:
        hist = {m: (r.lower_history, r.upper_history, r.evaluations)
                for m, r in answers.pitch.results.items()}
        attempt('pitch_search', lambda: plots.plot_search_convergence(
            out / 'pitch_search.png', hist))
    ta = answers.turnaround
    if ta is not None and ta.ga and ta.ga.get('best_history'):
        attempt('ga_convergence', lambda: plots.plot_ga_convergence(
            out / 'ga_convergence.png', ta.ga['best_history'], ta.ga.get('mean_history')))

    def turn_figure():
        scen = config.dragon.turnaround()
        t_show = 10.0
        pos = scen.state(np.array([t_show])).positions[:, 0, :]
        return plots.plot_turnaround_path(
            out / 'turnaround_path.png',
            turnaround_pieces(config.turnaround_pitch, config.shape),
            config.turnaround_radius, positions=pos, geometry=geometry, time=t_show)
    attempt('turnaround_path', turn_figure)
    attempt('paper_table1', lambda: _paper_table1(out / 'paper_table1.png', geometry))
    return written


def _paper_table1(path, geometry):
    from .paper_tables_check import compare_table1, our_rows, TABLE_TIMES_S
    t = compare_table1(geometry)
    names = our_rows()
    return plots.plot_table_residuals(
        path, TABLE_TIMES_S, t.labels, t.paper - t.ours[list(t.literal)],
        np.abs(t.paper) - np.abs(t.mapped), [names[j] for j in t.mapping])


__all__ = ['turnaround_pieces', 'write_figures']
