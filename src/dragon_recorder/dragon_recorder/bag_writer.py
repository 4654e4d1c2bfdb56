"""
Writing rosbag2 bags of serialized (CDR) messages with ``rosbags``; no rclpy here.

A ``BagSink`` owns one ``rosbags.rosbag2.Writer`` (rosbag2 format version 9, MCAP by default,
sqlite3 on request). Messages arrive as the CDR bytes a ``raw=True`` subscription hands over and
go into the bag unchanged; a topic's connection is added when its first message arrives, with the
QoS profiles its publishers offer (as ``ros2 bag record`` does), so the bag's metadata.yaml and
storage carry the same definitions, RIHS01 type hashes and offered QoS as a rosbag2 bag.

Message definitions come from the Jazzy typestore of rosbags plus the .msg files of the project's
own packages (``register_msg_dir``), registered together so that references between them resolve.

Durability: ``flush()`` hands everything written so far to the kernel (MCAP: closes the pending
chunk; sqlite3: commits), so a process killed with SIGKILL loses at most what arrived since the
last flush; a crash of the whole machine may lose more (no fsync, and sqlite3 runs with
``synchronous=OFF`` as rosbag2's own sqlite3 plugin does). Each flush also writes a provisional
metadata.yaml describing what has been flushed (``bag_metadata``). Only ``close()`` writes the
final, indexed bag. A killed writer's MCAP file opens as it is: every chunk is followed by a
footer in the same write (``mcap_footer.FooterKeeper``).

A full disk (ENOSPC, EDQUOT, sqlite's SQLITE_FULL) at any step stops the bag for good
(``DiskFull``): the write the disk refused is taken back (MCAP: the file ends after its last
complete chunk, terminated; sqlite3: the open transaction rolls back), metadata.yaml is written
final for what the file holds, with the reason (custom_data ``bag_metadata.STOPPED_KEY``), and
every later ``write`` raises the same ``DiskFull``. A bag that the disk refused from its first
byte is removed: no empty, unreadable bag is left behind.
"""

from dataclasses import dataclass
import errno
from pathlib import Path
import shutil
import sqlite3
import threading

from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.typesys import get_types_from_msg, get_typestore, Stores

from .bag_metadata import STOPPED_KEY, write_metadata
from .bag_paths import prepare_bag_path
from .mcap_footer import FooterKeeper, retire

__all__ = ['BagSink', 'DiskFull', 'make_typestore', 'register_msg_dir', 'STORAGES', 'TopicCount']

STORAGES = {'mcap': StoragePlugin.MCAP, 'sqlite3': StoragePlugin.SQLITE3}
BAG_VERSION = 9
#: errno values of a disk that takes no more bytes (full, or over its quota).
DISK_FULL_ERRNOS = (errno.ENOSPC, errno.EDQUOT)
_SQLITE_FULL = 13


class DiskFull(Exception):
    """
    The bag's disk took no more bytes: the recording stopped; what the file holds is readable.

    ``free_bytes`` / ``total_bytes``: of the file system at the refusal; ``kept``: messages in
    the bag (None: the bag was removed, the disk refused its first bytes).
    """

    def __init__(self, path, free_bytes, total_bytes, kept, cause):
        self.path, self.free_bytes, self.total_bytes = Path(path), free_bytes, total_bytes
        self.kept = kept
        where = ('kept the %d messages of its last complete write, closed and readable' % kept
                 if kept is not None else 'was removed: nothing had reached it')
        super().__init__('the disk of %s is full (%s free of %s; %s): recording stopped; the bag '
                         '%s' % (self.path, _size(free_bytes), _size(total_bytes), cause, where))


def _size(count):
    """Format a byte count: '0 B', '12.0 kB', '2.0 MB'."""
    for unit, scale in (('GB', 1e9), ('MB', 1e6), ('kB', 1e3)):
        if count >= scale:
            return '%.1f %s' % (count / scale, unit)
    return '%d B' % count


def _is_disk_full(error):
    if isinstance(error, OSError):
        return error.errno in DISK_FULL_ERRNOS
    return (isinstance(error, sqlite3.OperationalError)
            and getattr(error, 'sqlite_errorcode', None) == _SQLITE_FULL)


def make_typestore(msg_dirs=()):
    """
    Return the ROS 2 Jazzy typestore of rosbags plus the messages of ``msg_dirs``.

    ``msg_dirs`` is a sequence of (package name, directory of .msg files) pairs; every .msg file
    of a directory is registered as ``<package>/msg/<file stem>``, all in one call.
    """
    typestore = get_typestore(Stores.ROS2_JAZZY)
    for package, directory in msg_dirs:
        register_msg_dir(typestore, package, directory)
    return typestore


def register_msg_dir(typestore, package, directory):
    """Register every ``<directory>/*.msg`` as ``<package>/msg/<stem>``; return the type names."""
    files = sorted(Path(directory).glob('*.msg'))
    if not files:
        raise ValueError('no .msg files in %s (is package %s installed?)' % (directory, package))
    types = {}
    for path in files:
        types.update(get_types_from_msg(path.read_text(), '%s/msg/%s' % (package, path.stem)))
    typestore.register(types)
    return sorted(types)


@dataclass(frozen=True)
class TopicCount:
    """Messages written on one topic of a closed bag."""

    topic: str
    msgtype: str
    count: int


class BagSink:
    """
    One bag being written; ``write`` is thread-safe and never drops a message silently.

    Timestamps are int nanoseconds (the recorder passes the receive time, system clock).
    """

    def __init__(self, path, typestore, storage='mcap', overwrite=False):
        if storage not in STORAGES:
            raise ValueError("storage must be one of %s, got '%s'"
                             % (', '.join(sorted(STORAGES)), storage))
        self.path = prepare_bag_path(path, overwrite)
        self.storage = storage
        self._typestore = typestore
        self._lock = threading.Lock()
        self._connections = {}
        self._closed = False
        self._dirty = False
        self._last_stamp = 0
        #: Set once the disk refused a write (see the module docstring).
        self.full = None
        # Messages handed to the writer and as of the last flush (or chunk on disk), per
        # connection id: the metadata never claims more than the file holds.
        self._counts = {}
        self._flushed_counts = {}
        self._custom = {}
        self._footer_keeper = None
        self._writer = Writer(self.path, version=BAG_VERSION, storage_plugin=STORAGES[storage])
        try:
            self._open()
        except Exception as error:  # noqa: B902  a full disk at the start leaves no bag
            if not _is_disk_full(error):
                raise
            self._abandon()
            shutil.rmtree(self.path, ignore_errors=True)
            raise self._disk_full(error, kept=None) from None

    def _open(self):
        self._writer.open()
        connection = getattr(self._writer.storage, 'conn', None)
        if self.storage == 'sqlite3' and connection is not None:
            # The journal stays on disk (a killed writer's transaction rolls back cleanly);
            # only the fsyncs go, which would stall the recording thread on every commit.
            connection.execute('PRAGMA synchronous=OFF')
        # From the start a killed writer leaves a bag marked unfinished, so it can be repaired.
        self._write_provisional_metadata()
        if self.storage == 'mcap' and hasattr(self._writer.storage, 'close_chunk'):
            self._footer_keeper = FooterKeeper(self._writer.storage, self._chunk_on_disk)

    def has_topic(self, topic):
        """Whether ``topic`` has a connection in the bag."""
        with self._lock:
            return topic in self._connections

    def _add(self, topic, msgtype, offered_qos):
        if self._closed:
            raise ValueError('the bag %s is closed' % self.path)
        if topic not in self._connections:
            if msgtype not in self._typestore.fielddefs:
                raise ValueError("message type '%s' of topic %s is unknown to the typestore"
                                 % (msgtype, topic))
            self._connections[topic] = connection = self._writer.add_connection(
                topic, msgtype, typestore=self._typestore,
                offered_qos_profiles=list(offered_qos))
            self._counts[connection.id] = 0
            # Named in metadata.yaml before any of its data can reach the file (readers list
            # topics from it), with no message counted yet.
            self._write_provisional_metadata()
        return self._connections[topic]

    def write(self, topic, msgtype, timestamp_ns, data, offered_qos=()):
        """
        Write the CDR bytes ``data`` on ``topic`` at ``timestamp_ns``; adds the topic if new.

        Timestamps are kept non-decreasing in file order (a stamp earlier than the last one
        written is raised to it): callbacks of different topics may run out of their receive
        order, and a bag repaired after a kill has no index, so readers need the file in order.
        Raises ``DiskFull`` when the disk is full (then and at every later call).
        """
        with self._lock:
            if self.full is not None:
                raise self.full
            try:
                connection = self._add(topic, msgtype, offered_qos)
                stamp = max(int(timestamp_ns), self._last_stamp)
                self._last_stamp = stamp
                # Counted first: a full MCAP chunk goes to the file inside this call, this
                # message with it.
                self._counts[connection.id] += 1
                try:
                    self._writer.write(connection, stamp, data)
                except Exception:
                    self._counts[connection.id] -= 1
                    raise
            except Exception as error:  # noqa: B902  a full disk stops the bag, others raise
                self._stop_if_full(error)
                raise
            self._dirty = True

    def set_custom(self, key, value):
        """Keep ``key: value`` (str) in the bag's metadata custom_data, from the next flush on."""
        with self._lock:
            self._custom[str(key)] = str(value)

    def _chunk_on_disk(self):
        """Let the metadata catch up with what reached the kernel (lock held)."""
        self._flushed_counts = dict(self._counts)
        self._write_provisional_metadata()

    def flush(self):
        """
        Push everything written so far to the file (see the module docstring); cheap when idle.

        Uses the storage objects of rosbags 0.11 (pinned); a storage without them is skipped.
        Raises ``DiskFull`` when the disk is full.
        """
        with self._lock:
            if self.full is not None:
                raise self.full
            if self._closed or not self._dirty:
                return
            storage = self._writer.storage
            try:
                if self._footer_keeper is not None:
                    if storage.chunk.bio.tell():
                        storage.close_chunk()   # chunk + footer to the kernel, then metadata
                    else:
                        self._chunk_on_disk()
                else:
                    if self.storage == 'sqlite3' and hasattr(storage, 'conn'):
                        storage.conn.commit()
                    self._chunk_on_disk()
            except Exception as error:  # noqa: B902
                self._stop_if_full(error)
                raise
            self._dirty = False

    def _write_provisional_metadata(self):
        """Write metadata.yaml for what has been flushed (atomic replace; close() rewrites it)."""
        write_metadata(self._writer, self._flushed_counts, self._custom)

    def _stop_if_full(self, error):
        """On a full disk: take the refused write back, close the bag final, raise DiskFull."""
        if not _is_disk_full(error):
            return
        self._abandon()
        kept = sum(self._flushed_counts.values())
        self.full = full = self._disk_full(error, kept)
        self._custom[STOPPED_KEY] = str(full)
        try:
            write_metadata(self._writer, self._flushed_counts, self._custom, provisional=False)
        except OSError:
            pass   # the provisional metadata.yaml of the last flush stays: readable as well
        raise full from None

    def _abandon(self):
        """Stop using the writer: the refused write taken back, its files closed, no more I/O."""
        self._closed = True
        storage = getattr(self._writer, 'storage', None)
        if self._footer_keeper is not None:
            self._footer_keeper.take_back()
        elif getattr(storage, 'bio', None) is not None:
            retire(storage.bio)
        connection = getattr(storage, 'conn', None)
        if connection is not None:
            try:
                connection.rollback()
            except sqlite3.Error:
                pass
            connection.close()

    def _disk_full(self, error, kept):
        where = self.path if self.path.exists() else self.path.parent
        try:
            usage = shutil.disk_usage(where)
            free, total = usage.free, usage.total
        except OSError:
            free = total = 0
        return DiskFull(self.path, free, total, kept, error.strerror
                        if isinstance(error, OSError) else str(error))

    def counts(self):
        """Messages in the bag so far (on disk, after a full disk), one TopicCount per topic."""
        with self._lock:
            counts = self._flushed_counts if self.full is not None else self._writer.counts
            return [TopicCount(c.topic, c.msgtype, counts.get(c.id, 0))
                    for c in self._connections.values()]

    def close(self):
        """
        Close the bag (writes metadata.yaml); idempotent; return the final counts.

        Raises ``DiskFull`` if the disk refuses the index at close (the bag is readable then
        too, as after any full disk); after a full disk it only returns the counts.
        """
        counts = self.counts()
        with self._lock:
            if not self._closed:
                self._closed = True
                for key, value in self._custom.items():
                    self._writer.set_custom_data(key, value)
                try:
                    self._writer.close()
                except Exception as error:  # noqa: B902
                    self._stop_if_full(error)
                    raise
        return counts
