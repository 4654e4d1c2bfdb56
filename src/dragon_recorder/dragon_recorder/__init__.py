"""
Bench Dragon recorder: the recorder node and the rosbag2 bags it writes, repairs and reads.

Modules:

- ``recorder_node``      the node ``recorder``: raw subscriptions into one bag; a full disk
- ``recorder_settings``  its parameters read at start, and the message types they name
- ``recorder_topics``    what it records: its ``topics`` entries parsed (no rclpy)
- ``drain``              what DDS already delivered, taken at the stop
- ``bag_qos``            the subscriptions' QoS, and the publishers' offers as the bag keeps them
- ``bag_writer``         rosbag2 bags of CDR bytes with rosbags; a full disk stops them readable
- ``bag_metadata``       metadata.yaml of what reached the file (provisional, then final)
- ``mcap_footer``        a growing MCAP file kept terminated after every chunk
- ``bag_paths``          where a bag goes; repair of a killed writer's bag
- ``service_events``     service calls (``_service_event`` topics) in a bag: types, reading
- ``bag_reader``         a recorded bag read back (counts, contacts, frames, calls) for the report
"""
