"""
The contest files of the answers: result1/result2/result4 (.xlsx and .csv, contest layout).

The layouts (sheets, labels, 6-decimal rounding) are ``contest_tables``'; this module
only says which answer goes into which file.  ``write_tables`` writes all of them,
``contest_paths`` names the files a question writes.
"""

from pathlib import Path

#: The files each table answer writes, relative to the run folder.
FILES = {
    'coil_in_tables': ('result1.xlsx', 'result1_位置.csv', 'result1_速度.csv'),
    'coil_in_limit': ('result2.xlsx', 'result2.csv'),
    'turnaround_tables': ('result4.xlsx', 'result4_位置.csv', 'result4_速度.csv'),
}


def contest_paths(run_dir, step):
    """Paths (Path) of the files ``step`` ('coil_in_tables', ...) writes into ``run_dir``."""
    return [Path(run_dir) / name for name in FILES.get(step, ())]


def write_coil_in_tables(run_dir, state):
    """Write result1.xlsx and its two CSVs from the coil-in ChainState; return the paths."""
    from .contest_tables import write_motion_tables
    write_motion_tables(state, Path(run_dir) / 'result1.xlsx', Path(run_dir) / 'result1')
    return contest_paths(run_dir, 'coil_in_tables')


def write_contact_table(run_dir, contact):
    """Write result2.xlsx and result2.csv from a ContactAnswer; return the paths."""
    from .contest_tables import write_snapshot_table
    write_snapshot_table(contact.state, Path(run_dir) / 'result2.xlsx',
                         Path(run_dir) / 'result2.csv')
    return contest_paths(run_dir, 'coil_in_limit')


def write_turnaround_tables(run_dir, state):
    """Write result4.xlsx and its two CSVs from the turnaround ChainState; return the paths."""
    from .contest_tables import write_motion_tables
    write_motion_tables(state, Path(run_dir) / 'result4.xlsx', Path(run_dir) / 'result4')
    return contest_paths(run_dir, 'turnaround_tables')


def write_tables(run_dir, answers):
    """Write result1/result2/result4 (.xlsx + .csv) into ``run_dir``; return the paths."""
    run_dir = Path(run_dir)
    run_dir.mkdir(parents=True, exist_ok=True)
    written = []
    if answers.coil_in_state is not None:
        written += write_coil_in_tables(run_dir, answers.coil_in_state)
    if answers.contact is not None:
        written += write_contact_table(run_dir, answers.contact)
    if answers.turnaround_state is not None:
        written += write_turnaround_tables(run_dir, answers.turnaround_state)
    return written


__all__ = ['FILES', 'contest_paths', 'write_coil_in_tables', 'write_contact_table',
           'write_tables', 'write_turnaround_tables']
