"""
The metadata.yaml of a bag being written: what has reached the file so far (no rclpy here).

rosbags writes metadata.yaml only at close. ``BagSink`` rewrites it after every chunk that
reached the file (``write_metadata``: the same fields rosbags writes, the message counts of
what is on disk), atomically (a temporary file, then a rename), marked provisional
(custom_data ``PROVISIONAL_KEY``) so that a bag whose writer died is known for one and
repaired (``bag_paths.repair_bag``). A bag whose recording stopped early (a full disk) gets it
once more unmarked, final, with the reason under ``STOPPED_KEY``.
"""

from io import StringIO

from rosbags.rosbag2.metadata import dump_qos_v8, dump_qos_v9
from ruamel.yaml import YAML

__all__ = ['PROVISIONAL_KEY', 'STOPPED_KEY', 'write_metadata']

PROVISIONAL_KEY = 'dragon_recorder_unfinished'
#: custom_data key of a bag whose recording stopped before the end: why (a full disk...).
STOPPED_KEY = 'dragon_recorder_stopped'


def write_metadata(writer, counts, custom, provisional=True):
    """
    Write ``writer``'s metadata.yaml for ``counts`` ({connection id: messages on disk}).

    ``writer`` is the bag's ``rosbags.rosbag2.Writer`` (its connections, timestamps, storage);
    ``custom``: the custom_data to keep. A writer of another rosbags without ``metapath`` is
    skipped. If the temporary file cannot be written (a full disk), it is removed and the
    metadata.yaml already there stays.
    """
    if not hasattr(writer, 'metapath'):
        return
    start = writer.min_timestamp if writer.connections else 0
    duration = max(0, writer.max_timestamp - start) if writer.connections else 0
    count = sum(counts.values())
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
             'message_count': counts.get(c.id, 0)}
            for c in writer.connections],
        'compression_format': '',
        'compression_mode': '',
        'files': [{'path': name, 'starting_time': {'nanoseconds_since_epoch': start},
                   'duration': {'nanoseconds': duration}, 'message_count': count}],
        # Marks a bag whose writer has not closed it (close() rewrites metadata without it).
        'custom_data': dict(custom, **({PROVISIONAL_KEY: 'true'} if provisional else {})),
        'ros_distro': 'rosbags',
    }
    yaml = YAML(typ='safe')
    yaml.default_flow_style = False
    text = StringIO()
    yaml.dump({'rosbag2_bagfile_information': info}, text)
    tmp = writer.metapath.with_suffix('.yaml.tmp')
    try:
        tmp.write_text(text.getvalue(), 'utf8')
    except OSError:
        tmp.unlink(missing_ok=True)
        raise
    tmp.replace(writer.metapath)
