"""
A recorder killed with SIGKILL, or whose disk is full, leaves a bag that opens with what it kept.

The writer runs in a forked child that is killed mid-recording; the parent repairs the bag and
reads it back with ``rosbags.rosbag2.Reader``, decoding every message. On a full disk (a 2 MB
tmpfs of its own) the writer stops at the refused write: the bag opens as it is, with every
message up to its last complete write, and says why it stopped.
"""

import os
import signal

from dragon_recorder.bag_paths import is_unfinished_bag, next_free_path, repair_bag
from dragon_recorder.bag_writer import BagSink
import pytest

rosbags_typesys = pytest.importorskip('rosbags.typesys')


def _record_then_die(path, storage, flushed, unflushed):
    from rosbags.typesys.stores.ros2_jazzy import std_msgs__msg__String as String
    store = rosbags_typesys.get_typestore(rosbags_typesys.Stores.ROS2_JAZZY)
    pid = os.fork()
    if pid == 0:  # the recorder: flushes, writes more, then is killed before close()
        try:
            sink = BagSink(path, store, storage=storage)
            for i in range(flushed + unflushed):
                if i == flushed:
                    sink.flush()
                raw = store.serialize_cdr(String(data='m%d' % i), 'std_msgs/msg/String')
                sink.write('/chatter', 'std_msgs/msg/String', 1000 + i, raw)
        finally:
            os.kill(os.getpid(), signal.SIGKILL)
    os.waitpid(pid, 0)
    return store


@pytest.mark.parametrize('storage', ['mcap', 'sqlite3'])
def test_killed_bag_is_repaired_and_reads_back_what_was_flushed(tmp_path, storage):
    from rosbags.rosbag2 import Reader
    path = tmp_path / 'bag'
    store = _record_then_die(path, storage, flushed=120, unflushed=30)
    assert is_unfinished_bag(path)
    repair_bag(path)
    with Reader(path) as reader:
        texts = [store.deserialize_cdr(raw, c.msgtype).data for c, _, raw in reader.messages()]
    # Everything flushed before the kill is there, in order; what was only in memory is not.
    assert texts[:120] == ['m%d' % i for i in range(120)]
    assert len(texts) <= 150


def test_a_finished_bag_is_not_unfinished_and_siblings_are_numbered(tmp_path):
    store = rosbags_typesys.get_typestore(rosbags_typesys.Stores.ROS2_JAZZY)
    path = tmp_path / 'bag'
    sink = BagSink(path, store)
    sink.close()
    assert not is_unfinished_bag(path)
    assert next_free_path(path) == tmp_path / 'bag_1'
    (tmp_path / 'bag_1').mkdir()
    assert next_free_path(path) == tmp_path / 'bag_2'
    assert next_free_path(tmp_path / 'new') == tmp_path / 'new'


def _on_disk(path, storage):
    """How much of the bag's data the file holds: messages (sqlite3) or bytes (mcap)."""
    import sqlite3
    files = list(path.glob('*.db3' if storage == 'sqlite3' else '*.mcap'))
    if not files:
        return 0
    if storage == 'mcap':
        return files[0].stat().st_size
    with sqlite3.connect(files[0]) as db:
        return db.execute('SELECT count(*) FROM messages').fetchone()[0]


@pytest.mark.parametrize('storage', ['mcap', 'sqlite3'])
def test_a_kill_right_after_the_data_reaches_the_file_keeps_its_topic(tmp_path, storage):
    """Killed after a flush put a new topic's data in the file, before metadata.yaml caught up."""
    from rosbags.rosbag2 import Reader
    from rosbags.typesys.stores.ros2_jazzy import std_msgs__msg__String as String
    store = rosbags_typesys.get_typestore(rosbags_typesys.Stores.ROS2_JAZZY)
    path = tmp_path / 'bag'
    pid = os.fork()
    if pid == 0:
        try:
            sink = BagSink(path, store, storage=storage)
            for i in range(50):
                raw = store.serialize_cdr(String(data='m%d' % i), 'std_msgs/msg/String')
                sink.write('/chatter', 'std_msgs/msg/String', 1000 + i, raw)
            before = _on_disk(path, storage)
            write_metadata = sink._write_provisional_metadata

            def die_once_the_data_is_on_disk():
                if _on_disk(path, storage) > before:
                    os.kill(os.getpid(), signal.SIGKILL)
                write_metadata()
            sink._write_provisional_metadata = die_once_the_data_is_on_disk
            sink.flush()
        finally:
            os.kill(os.getpid(), signal.SIGKILL)
    os.waitpid(pid, 0)
    repair_bag(path)
    with Reader(path) as reader:
        assert [c.topic for c in reader.connections] == ['/chatter']
        texts = [store.deserialize_cdr(raw, c.msgtype).data for c, _, raw in reader.messages()]
    assert texts == ['m%d' % i for i in range(50)]


def test_a_kill_during_a_metadata_rewrite_leaves_a_repairable_bag(tmp_path):
    """Killed while writing metadata.yaml.tmp: still a bag, unfinished; repair removes it."""
    from rosbags.rosbag2 import Reader
    store = _record_then_die(tmp_path / 'bag', 'mcap', flushed=20, unflushed=5)
    (tmp_path / 'bag' / 'metadata.yaml.tmp').write_text('rosbag2_bagfile_inf')  # cut short
    assert is_unfinished_bag(tmp_path / 'bag')
    assert repair_bag(tmp_path / 'bag')
    assert not (tmp_path / 'bag' / 'metadata.yaml.tmp').exists()
    with Reader(tmp_path / 'bag') as reader:
        texts = [store.deserialize_cdr(raw, c.msgtype).data for c, _, raw in reader.messages()]
    assert texts[:20] == ['m%d' % i for i in range(20)] and len(texts) <= 25


def _fill_until_full(sink, store, size=4000):
    """Write numbered messages of ``size`` bytes, flushing now and then, until DiskFull."""
    from dragon_recorder.bag_writer import DiskFull
    from rosbags.typesys.stores.ros2_jazzy import std_msgs__msg__String as String
    for i in range(100000):
        raw = store.serialize_cdr(String(data='%06d' % i + 'x' * size), 'std_msgs/msg/String')
        try:
            sink.write('/chatter', 'std_msgs/msg/String', 1000 + i, raw)
            if i % 20 == 19:
                sink.flush()
        except DiskFull as full:
            return i, full
    raise AssertionError('a 2 MB disk took 100000 messages of %d bytes' % size)


@pytest.mark.parametrize('storage', ['mcap', 'sqlite3'])
def test_a_full_disk_stops_the_bag_readable_with_what_it_kept(small_disk, storage):
    import yaml
    from dragon_recorder.bag_metadata import STOPPED_KEY
    from dragon_recorder.bag_paths import is_unfinished_bag
    from dragon_recorder.bag_writer import DiskFull
    from rosbags.rosbag2 import Reader
    store = rosbags_typesys.get_typestore(rosbags_typesys.Stores.ROS2_JAZZY)
    path = small_disk / 'bag'
    sink = BagSink(path, store, storage=storage)
    refused, full = _fill_until_full(sink, store)
    assert full.path == path and full.total_bytes > 0, full
    assert str(path) in str(full) and 'free of' in str(full), full
    with pytest.raises(DiskFull):   # and stays stopped
        sink.write('/chatter', 'std_msgs/msg/String', 10 ** 9, b'\x00\x01\x00\x00')
    counts = sink.close()   # after a full disk: the counts of what the file holds
    assert not is_unfinished_bag(path)
    with Reader(path) as reader:
        texts = [store.deserialize_cdr(raw, c.msgtype).data[:6] for c, _, raw
                 in reader.messages()]
        metadata_count = reader.message_count
    # The messages before the refused one, in order, without a gap; each decodes.
    assert texts == ['%06d' % i for i in range(len(texts))]
    assert 0 < len(texts) <= refused and len(texts) == full.kept == metadata_count
    assert counts[0].count == len(texts)
    info = yaml.safe_load((path / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    assert 'is full' in info['custom_data'][STOPPED_KEY]
    if storage == 'mcap':
        from mcap_ros2.reader import read_ros2_messages
        assert sum(1 for _ in read_ros2_messages(str(path / 'bag.mcap'))) == len(texts)


def test_a_disk_full_from_the_start_leaves_no_bag(small_disk):
    from dragon_recorder.bag_writer import DiskFull
    store = rosbags_typesys.get_typestore(rosbags_typesys.Stores.ROS2_JAZZY)
    filler = small_disk / 'filler'
    with open(filler, 'wb') as stream:   # the disk full to the last byte
        try:
            while True:
                stream.write(bytes(65536))
                stream.flush()
        except OSError:
            pass
    with pytest.raises(DiskFull, match='was removed') as refused:
        BagSink(small_disk / 'bag', store)
    assert refused.value.kept is None
    assert not (small_disk / 'bag').exists()
