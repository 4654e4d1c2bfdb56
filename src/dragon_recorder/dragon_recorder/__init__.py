"""
Bench Dragon recorder: the recorder node and the rosbag2 bags it writes, repairs and reads.

Modules:

- ``recorder_node``    the node ``recorder``: raw subscriptions into one bag, drained at stop
- ``recorder_topics``  what it records: its ``topics`` entries parsed (no rclpy)
- ``bag_writer``       rosbag2 bags of CDR bytes with rosbags; repair of a killed writer's bag
- ``service_events``   service calls (``_service_event`` topics) in a bag: types, reading
- ``bag_reader``       a recorded bag read back (counts, contacts, frames, calls) for the report
"""
