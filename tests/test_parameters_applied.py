"""
Parameters are applied or refused, never accepted and ignored (item 5 of #25).

Each node's writable parameters are exactly the ones listed here, each with the effect that
shows it applied; everything else is read-only, so a set at run time is refused with a reason
instead of answering "successful" and changing nothing.
"""

from graph_helpers import wait_for
from liveness import liveness_s
import pytest

pytestmark = pytest.mark.graph

WRITABLE = {
    # playback: each restarts or retimes it (time_scale continues, frame_id the next frame)
    ('dragon_kinematics.kinematics_node', 'KinematicsNode'): {
        'scenario', 'publish_rate_hz', 'time_scale', 't_start', 't_end', 'loop', 'frame_id',
        'path_budget_s', 'stop_at_end', 'same_frames',
        'use_sim_time'},
    ('dragon_collision.collision_node', 'CollisionNode'): {'link_tolerance', 'use_sim_time'},
    # request defaults and the time bound, read at each request
    ('dragon_planner.planner_node', 'PlannerNode'): {
        'request_timeout_s', 'request_memory_mb', 'ga_population', 'ga_generations', 'frame_id',
        'use_sim_time'},
}


def _node(module, cls, context, **overrides):
    import importlib
    from rclpy.parameter import Parameter
    return getattr(importlib.import_module(module), cls)(
        context=context, parameter_overrides=[Parameter(k, value=v) for k, v in overrides.items()])


@pytest.mark.parametrize('module,cls', sorted(WRITABLE), ids=[c for _, c in sorted(WRITABLE)])
def test_only_the_listed_parameters_are_writable(ros_context, module, cls):
    node = _node(module, cls, ros_context)
    try:
        names = node.list_parameters([], 0).names
        writable = {n for n in names if not node.describe_parameter(n).read_only}
        assert writable == WRITABLE[(module, cls)]
        from rclpy.parameter import Parameter
        from rclpy.exceptions import ParameterUninitializedException
        for name in sorted(set(names) - writable):
            try:
                value = node.get_parameter(name).value
            except ParameterUninitializedException:   # an empty list of names, unset
                value = ['collision']
            result = node.set_parameters([Parameter(name, value=value)])[0]
            assert not result.successful and 'read-only' in result.reason, name
    finally:
        node.destroy_node()


def test_kinematics_applies_frame_id_and_rate_at_once(ros_context):
    from diagnostic_msgs.msg import DiagnosticArray
    from geometry_msgs.msg import PoseArray
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.parameter import Parameter
    import rclpy
    node = _node('dragon_kinematics.kinematics_node', 'KinematicsNode', ros_context,
                 publish_rate_hz=20.0, discovery_hold_s=0.0)
    client = rclpy.create_node('applied_client', context=ros_context)
    executor = SingleThreadedExecutor(context=ros_context)
    executor.add_node(node)
    executor.add_node(client)
    frames, requested = [], []
    client.create_subscription(PoseArray, '/handle_poses', frames.append, 10)
    client.create_subscription(DiagnosticArray, '/diagnostics', lambda a: requested.extend(
        float(kv.value) for s in a.status if s.name == 'kinematics: playback'
        for kv in s.values if kv.key == 'requested_hz'), 10)
    try:
        assert wait_for(lambda: frames, liveness_s(0.2), executor)
        assert all(r.successful for r in node.set_parameters([
            Parameter('frame_id', value='parade_ground'),
            Parameter('publish_rate_hz', value=40.0)]))
        frames.clear()
        requested.clear()
        assert wait_for(lambda: frames and frames[-1].header.frame_id == 'parade_ground'
                        and 40.0 in requested, liveness_s(0.3), executor), (requested,)
    finally:
        executor.shutdown()
        client.destroy_node()
        node.destroy_node()
