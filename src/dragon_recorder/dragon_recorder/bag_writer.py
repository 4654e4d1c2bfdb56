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
"""

from dataclasses import dataclass
from pathlib import Path
import threading

from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.typesys import get_types_from_msg, get_typestore, Stores

from .bag_metadata import write_metadata
from .bag_paths import prepare_bag_path
from .mcap_footer import FooterKeeper

__all__ = ['BagSink', 'make_typestore', 'register_msg_dir', 'STORAGES', 'TopicCount']

STORAGES = {'mcap': StoragePlugin.MCAP, 'sqlite3': StoragePlugin.SQLITE3}
BAG_VERSION = 9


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
    One bag being written; ``write`` is thread-safe and never drops a message.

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
        self._writer = Writer(self.path, version=BAG_VERSION, storage_plugin=STORAGES[storage])
        self._writer.open()
        connection = getattr(self._writer.storage, 'conn', None)
        if storage == 'sqlite3' and connection is not None:
            # The journal stays on disk (a killed writer's transaction rolls back cleanly);
            # only the fsyncs go, which would stall the recording thread on every commit.
            connection.execute('PRAGMA synchronous=OFF')
        self._closed = False
        self._dirty = False
        self._last_stamp = 0
        # Messages handed to the writer and as of the last flush (or chunk on disk), per
        # connection id: the provisional metadata never claims more than the file holds.
        self._counts = {}
        self._flushed_counts = {}
        self._custom = {}
        # From the start a killed writer leaves a bag marked unfinished, so it can be repaired.
        self._write_provisional_metadata()
        self._footer_keeper = None
        if storage == 'mcap' and hasattr(self._writer.storage, 'close_chunk'):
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
        """
        with self._lock:
            connection = self._add(topic, msgtype, offered_qos)
            stamp = max(int(timestamp_ns), self._last_stamp)
            self._last_stamp = stamp
            # Counted first: a full MCAP chunk goes to the file inside this call, this message
            # with it.
            self._counts[connection.id] += 1
            try:
                self._writer.write(connection, stamp, data)
            except Exception:
                self._counts[connection.id] -= 1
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
        """
        with self._lock:
            if self._closed or not self._dirty:
                return
            storage = self._writer.storage
            if self._footer_keeper is not None:
                if storage.chunk.bio.tell():
                    storage.close_chunk()   # chunk + footer to the kernel, then the metadata
                else:
                    self._chunk_on_disk()
            else:
                if self.storage == 'sqlite3' and hasattr(storage, 'conn'):
                    storage.conn.commit()
                self._chunk_on_disk()
            self._dirty = False

    def _write_provisional_metadata(self):
        """Write metadata.yaml for what has been flushed (atomic replace; close() rewrites it)."""
        write_metadata(self._writer, self._flushed_counts, self._custom)

    def counts(self):
        """Messages written so far, one TopicCount per topic, in the order topics were added."""
        with self._lock:
            return [TopicCount(c.topic, c.msgtype, self._writer.counts[c.id])
                    for c in self._connections.values()]

    def close(self):
        """Close the bag (writes metadata.yaml); idempotent; return the final counts."""
        counts = self.counts()
        with self._lock:
            if not self._closed:
                self._closed = True
                for key, value in self._custom.items():
                    self._writer.set_custom_data(key, value)
                self._writer.close()
        return counts
