"""
The Bench Dragon nodes' shared ROS 2 glue: a library package, no executables.

Every node (kinematics, collision, planner, recorder) and the main job import from here; the pure
cores (dragon_kinematics, dragon_collision, dragon_planner outside their ``*_node`` modules) never
do. This package imports rclpy and the interfaces only, never a core, a node or dragon_bringup
(the node packages depend on it: a core type it needs, such as the bench geometry, is passed in).
Modules:

- ``node_runner``     every node's ``main``: init, spin, SIGINT / SIGTERM, shutdown, exit code
- ``signals``         SIGINT / SIGTERM: stop spinning, destroy the node, then shut rclpy down
- ``signal_flags``    signals as flags a loop polls (the start script; a node's last work)
- ``graph_names``     the graph's namespace, nodes, topics, services and actions (pure data)
- ``params_layers``   parameter files read and layered as rcl does (pure: yaml, no rclpy)
- ``parameters``      declare parameters with descriptors and ranges; bench geometry; typo warnings
- ``publishing``      publish from work that may outlive the context
- ``state_messages``  the kinematics core's arrays as DragonState and MarkerArray messages
- ``cdr``             the hot-path messages encoded and decoded straight from numpy (no rclpy)
- ``qos_overrides``   publishers / subscriptions whose QoS ``qos_overrides.*`` parameters change
- ``sim_clock``       the playback's clock; /clock from the kinematics node (publish_clock)
- ``diagnostics``     /diagnostics at 1 Hz: a small updater and each node's status functions
- ``introspection``   parameter ``service_introspection``: service calls on ``_service_event``
- ``rclpy_private``   the only uses of rclpy's private API, and why
- ``domain_id``       ROS_DOMAIN_ID checked before rclpy starts (pure)
"""
