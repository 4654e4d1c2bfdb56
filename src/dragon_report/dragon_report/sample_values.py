"""
summary.md's sample table values: the paper's sample handles at the contest tables' times.

``sample_lines(answers)`` writes the rows of result1.xlsx (coil-in) and result4.xlsx
(turnaround) at the report's sample times, and of result2.xlsx at the coil-in limit, for the
handles of ``answers.SAMPLE_HANDLES`` (head, body benches 1, 51, 101, 151, 201, tail rear).
Units: m, m/s.
"""

import numpy as np

from .answers import SAMPLE_HANDLES
from .contest_tables import handle_names
from .markdown_table import f6, row

__all__ = ['sample_lines']


def sample_lines(answers):
    """
    Return the sample sections of summary.md (none for the steps that did not run).

    Parameters
    ----------
    answers : answers.Answers
        Its coil-in and turnaround tables' states, and the coil-in limit's chain.

    Returns
    -------
    list of str
        Markdown: the coil-in and turnaround samples, then the coil-in limit's.

    """
    config = answers.config
    lines = []
    if answers.coil_in_state is not None:
        lines += ['', '## Sample table values', '']
        lines += _sample_table(answers.coil_in_state, config.sample_times,
                               'Coil-in (result1.xlsx)')
    if answers.turnaround_state is not None:
        lines += _sample_table(answers.turnaround_state, config.turnaround_sample_times,
                               'Turnaround (result4.xlsx)')
    if answers.contact is not None:
        c = answers.contact
        lines += ['', '#### At the coil-in limit (result2.xlsx)', '',
                  row('handle', 'x (m)', 'y (m)', 'speed (m/s)'),
                  row('---', '---', '---', '---')]
        names = handle_names(c.positions.shape[0])
        for k in SAMPLE_HANDLES:
            if k < len(names):
                lines.append(row(names[k], f6(c.positions[k, 0]), f6(c.positions[k, 1]),
                                 f6(c.speeds[k])))
    return lines


def _sample_table(state, times, title):
    """Return one state's sample rows: x, y and speed of each sample handle at ``times``."""
    lines = ['', '#### ' + title, '',
             row('handle', *('t = %g s' % t for t in times)),
             row(*(['---'] * (len(times) + 1)))]
    names = handle_names(state.positions.shape[0])
    index = [int(np.argmin(np.abs(state.times - t))) for t in times]
    for k in SAMPLE_HANDLES:
        if k >= len(names):
            continue
        for what, values in (('x (m)', state.positions[k, index, 0]),
                             ('y (m)', state.positions[k, index, 1]),
                             ('speed (m/s)', state.speeds[k, index])):
            lines.append(row('%s %s' % (names[k], what), *(f6(v) for v in values)))
    return lines
