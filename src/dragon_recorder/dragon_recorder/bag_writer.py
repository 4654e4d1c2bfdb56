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
metadata.yaml describing what has been flushed. Only ``close()`` writes the final, indexed bag.

A killed writer's MCAP file opens as it is: rosbags' MCAP writer puts the footer only at close,
so every chunk it writes here (at a flush, or when a chunk is full) is followed at once by a
footer without summary section, in the same write, and the next chunk overwrites that footer
(``_FooterKeeper``; hand-written because no MCAP writer of rosbags or mcap keeps a file
terminated while it grows). Readers (rosbags, ``mcap``) then scan the chunks. Only a kill inside
that one write (a few ms per flush) leaves a file that needs ``repair_bag``; a restarted
recorder and ``dragon_bringup`` repair it.
"""

from dataclasses import dataclass
from io import BytesIO, StringIO
from pathlib import Path
import shutil
import threading

from rosbags.interfaces import Qos, QosDurability, QosHistory, QosLiveliness, QosReliability
from rosbags.interfaces import QosTime
from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.rosbag2.metadata import dump_qos_v8, dump_qos_v9
from rosbags.typesys import get_types_from_msg, get_typestore, Stores
from ruamel.yaml import YAML

STORAGES = {'mcap': StoragePlugin.MCAP, 'sqlite3': StoragePlugin.SQLITE3}
BAG_VERSION = 9
# rmw's "infinite" duration, as rosbag2 writes it into metadata.yaml (sec, nsec).
INFINITE_NS = 9223372036854775807


class BagExistsError(ValueError):
    """The bag path exists and overwriting was not asked for (or is not safe)."""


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


def duration_time(nanoseconds):
    """Convert a QoS duration (int ns, rmw's infinite = 2**63 - 1) to rosbag2's (sec, nsec)."""
    nanoseconds = int(nanoseconds)
    if nanoseconds < 0:
        raise ValueError('a QoS duration must be >= 0 ns, got %d' % nanoseconds)
    return QosTime(sec=nanoseconds // 1_000_000_000, nsec=nanoseconds % 1_000_000_000)


def make_qos(history, depth, reliability, durability, deadline_ns=INFINITE_NS,
             lifespan_ns=INFINITE_NS, liveliness=1, lease_ns=INFINITE_NS, avoid_ros_ns=False):
    """
    Build a rosbags ``Qos`` from rmw's integer enums and durations in ns.

    The integers are rmw's (and rclpy's ``.value``): history 0 system default, 1 keep last,
    2 keep all, 3 unknown; reliability 1 reliable, 2 best effort; durability 1 transient local,
    2 volatile; liveliness 1 automatic. ``depth`` >= 0.
    """
    if int(depth) < 0:
        raise ValueError('QoS depth must be >= 0, got %r' % depth)
    return Qos(history=QosHistory(int(history)), depth=int(depth),
               reliability=QosReliability(int(reliability)),
               durability=QosDurability(int(durability)), deadline=duration_time(deadline_ns),
               lifespan=duration_time(lifespan_ns), liveliness=QosLiveliness(int(liveliness)),
               liveliness_lease_duration=duration_time(lease_ns),
               avoid_ros_namespace_conventions=bool(avoid_ros_ns))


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


PROVISIONAL_KEY = 'dragon_recorder_unfinished'
_MCAP_MAGIC = b'\x89MCAP0\r\n'
# Footer record (opcode 0x02, 20-byte body) with no summary section: readers then scan the data.
_MCAP_BARE_FOOTER = b'\x02' + (20).to_bytes(8, 'little') + bytes(20) + _MCAP_MAGIC


def _unterminated_mcap(path):
    with open(path, 'rb') as stream:
        stream.seek(0, 2)
        if stream.tell() < 2 * len(_MCAP_MAGIC):
            return True
        stream.seek(-len(_MCAP_MAGIC), 2)
        return stream.read() != _MCAP_MAGIC


def _terminate_mcap(path):
    """Cut an unterminated MCAP file after its last complete record and close it with a footer."""
    with open(path, 'r+b') as stream:
        data = stream.read()
        if not data.startswith(_MCAP_MAGIC):
            raise ValueError('%s is not an MCAP file' % path)
        end = offset = len(_MCAP_MAGIC)
        while offset + 9 <= len(data):
            length = int.from_bytes(data[offset + 1:offset + 9], 'little')
            if offset + 9 + length > len(data) or data[offset] in (0x00, 0x02):
                break
            offset += 9 + length
            end = offset
        stream.seek(end)
        stream.truncate()
        stream.write(_MCAP_BARE_FOOTER)


class _OffsetBuffer:
    """A BytesIO that reports positions as the file's (where its bytes will land)."""

    def __init__(self, base):
        self._base = base
        self._buffer = BytesIO()

    def write(self, data):
        return self._buffer.write(data)

    def tell(self):
        return self._base + self._buffer.tell()

    def getvalue(self):
        return self._buffer.getvalue()


class _FooterKeeper:
    """
    Keep a growing MCAP file of rosbags' McapWriter terminated after every chunk it writes.

    The chunk, its message indexes and a bare footer go to the file in one write; the position
    then steps back over the footer, so the next chunk (or the summary at close) replaces it.
    ``on_chunk()`` is called after each chunk reached the kernel.
    """

    def __init__(self, storage, on_chunk):
        self._storage = storage
        self._close_chunk = storage.close_chunk
        self._on_chunk = on_chunk
        storage.close_chunk = self.close_chunk
        self._terminate(b'')   # the header alone already makes an (empty) readable file

    def _terminate(self, data):
        file = self._storage.bio
        file.write(data + _MCAP_BARE_FOOTER)
        file.flush()
        file.seek(-len(_MCAP_BARE_FOOTER), 1)

    def close_chunk(self):
        file = self._storage.bio
        self._storage.bio = buffer = _OffsetBuffer(file.tell())
        try:
            self._close_chunk()
        finally:
            self._storage.bio = file
        self._terminate(buffer.getvalue())
        self._on_chunk()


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
        if _unterminated_mcap(mcap):
            _terminate_mcap(mcap)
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
            self._footer_keeper = _FooterKeeper(self._writer.storage, self._chunk_on_disk)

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
        writer = self._writer
        if not hasattr(writer, 'metapath'):
            return
        flushed = self._flushed_counts
        start = writer.min_timestamp if writer.connections else 0
        duration = max(0, writer.max_timestamp - start) if writer.connections else 0
        count = sum(flushed.values())
        dump_qos = dump_qos_v9 if writer.version >= 9 else dump_qos_v8
        name = writer.storage.path.name
        info = {
            'version': writer.version,
            'storage_identifier': writer.storage_plugin.name.lower(),
            'relative_file_paths': [name],
            'duration': {'nanoseconds': duration},
            'starting_time': {'nanoseconds_since_epoch': start},
            'message_count': count,
            'topics_with_message_count': [
                {'topic_metadata': {
                    'name': c.topic, 'type': c.msgtype,
                    'serialization_format': c.ext.serialization_format,
                    'offered_qos_profiles': dump_qos(c.ext.offered_qos_profiles),
                    'type_description_hash': c.digest},
                 'message_count': flushed.get(c.id, 0)}
                for c in writer.connections],
            'compression_format': '',
            'compression_mode': '',
            'files': [{'path': name, 'starting_time': {'nanoseconds_since_epoch': start},
                       'duration': {'nanoseconds': duration}, 'message_count': count}],
            # Marks a bag whose writer has not closed it (close() rewrites metadata without it).
            'custom_data': dict(self._custom, **{PROVISIONAL_KEY: 'true'}),
            'ros_distro': 'rosbags',
        }
        yaml = YAML(typ='safe')
        yaml.default_flow_style = False
        text = StringIO()
        yaml.dump({'rosbag2_bagfile_information': info}, text)
        tmp = writer.metapath.with_suffix('.yaml.tmp')
        tmp.write_text(text.getvalue(), 'utf8')
        tmp.replace(writer.metapath)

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
