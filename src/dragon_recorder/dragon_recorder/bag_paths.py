"""
Where a bag goes, and a killed writer's bag made readable again (no rclpy here).

A bag directory holds only what a bag holds (metadata.yaml, .mcap, .db3 and their journals):
only such a directory is ever replaced (``prepare_bag_path`` with ``overwrite``), and only such
a directory whose metadata is still provisional (``bag_metadata.PROVISIONAL_KEY``: its writer
died before close) is repaired (``repair_bag``). A recorder restarted on the same path records
on into the first free sibling (``next_free_path``: ``PATH_1``, ``PATH_2``...).
"""

from pathlib import Path
import shutil

from .bag_metadata import PROVISIONAL_KEY
from .mcap_footer import terminate, unterminated

__all__ = ['BagExistsError', 'is_bag_dir', 'is_unfinished_bag', 'next_free_path',
           'prepare_bag_path', 'repair_bag']


class BagExistsError(ValueError):
    """The bag path exists and overwriting was not asked for (or is not safe)."""


def is_bag_dir(path):
    """Whether ``path`` is a directory holding only what a bag holds (metadata, .mcap, .db3)."""
    path = Path(path)
    if not path.is_dir() or path.is_symlink():
        return False
    # '.yaml.tmp': a writer killed while replacing its provisional metadata leaves one.
    allowed = ('.mcap', '.db3', '.db3-journal', '.db3-wal', '.db3-shm', '.yaml', '.yaml.tmp',
               '.zstd')
    entries = list(path.iterdir())
    return all(e.is_file() and e.name.endswith(allowed) for e in entries)


def prepare_bag_path(path, overwrite):
    """
    Check that a bag can be created at ``path``; with ``overwrite`` remove an existing bag there.

    Raises BagExistsError when ``path`` exists and ``overwrite`` is false, or when it exists but
    is not a bag directory (a file, or a directory holding other files: never deleted).
    """
    path = Path(path)
    if not str(path).strip():
        raise ValueError('the bag path is empty')
    if not (path.exists() or path.is_symlink()):
        return path
    if not overwrite:
        raise BagExistsError('%s exists already; choose another bag_path or set overwrite:=true'
                             % path)
    if not is_bag_dir(path):
        raise BagExistsError('%s exists and does not look like a bag (only metadata.yaml, .mcap '
                             'and .db3 files): not deleting it' % path)
    shutil.rmtree(path)
    return path


def is_unfinished_bag(path):
    """Whether ``path`` is a bag whose writer died before close (its metadata is provisional)."""
    path = Path(path)
    if not is_bag_dir(path) or not (path / 'metadata.yaml').is_file():
        return False
    return PROVISIONAL_KEY in (path / 'metadata.yaml').read_text('utf8')


def repair_bag(path):
    """
    Make the bag of a killed recorder readable; return whether anything was repaired.

    MCAP: the file is cut after its last complete record and given a footer without summary
    (readers scan it); sqlite3 needs nothing (a hot journal rolls back on open). The provisional
    metadata.yaml of the last flush stays: counts may be lower than what the file holds.
    """
    path = Path(path)
    repaired = False
    for partial in path.glob('*.yaml.tmp'):  # a metadata rewrite cut short; metadata.yaml stands
        partial.unlink()
        repaired = True
    for mcap in path.glob('*.mcap'):
        if unterminated(mcap):
            terminate(mcap)
            repaired = True
    return repaired


def next_free_path(path):
    """``path`` if free, else the first of ``path_1``, ``path_2``... that does not exist."""
    path = Path(path)
    if not (path.exists() or path.is_symlink()):
        return path
    index = 1
    while True:
        candidate = path.with_name('%s_%d' % (path.name, index))
        if not (candidate.exists() or candidate.is_symlink()):
            return candidate
        index += 1
