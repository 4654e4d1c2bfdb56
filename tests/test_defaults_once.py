"""
Defaults written once (#19): every value in the shared dragon.yaml equals the node's own default.

The file is what a user reads to learn the defaults; a node whose declared default differs would
behave one way under dragon_bringup and another when run alone. Each node is built in this
process with no overrides and its parameters are compared with the installed file's sections
that apply to it; the recorder's default topics are the registry's (dragon_ros.graph_names).
"""

import os

from dragon_bringup.processes import shared_params_file
from dragon_ros.graph_names import RECORDED
from dragon_ros.params_layers import layered_params, load_params_file
import pytest

pytestmark = pytest.mark.graph

NODES = [
    ('kinematics', 'dragon_kinematics.kinematics_node', 'KinematicsNode', {}),
    ('collision', 'dragon_collision.collision_node', 'CollisionNode', {}),
    ('planner', 'dragon_planner.planner_node', 'PlannerNode', {}),
    ('viewer', 'dragon_viewer.viewer_node', 'ViewerNode',
     {'foxglove_port': 0, 'page_port': 0}),
    ('recorder', 'dragon_recorder.recorder_node', 'RecorderNode', {'bag_path': None}),
]


def _flat(values, prefix=''):
    out = {}
    for key, value in values.items():
        if isinstance(value, dict):
            out.update(_flat(value, prefix + key + '.'))
        else:
            out[prefix + key] = value
    return out


@pytest.mark.parametrize('name,module,cls,overrides', NODES, ids=[n[0] for n in NODES])
def test_the_shared_file_repeats_each_nodes_own_defaults(ros_context, tmp_path, name, module,
                                                         cls, overrides):
    import importlib
    from rclpy.parameter import Parameter
    shared = _flat(layered_params('/dragon/' + name, [load_params_file(shared_params_file())],
                                  []))
    assert shared, 'no section of dragon.yaml applies to %s' % name
    given = {k: (str(tmp_path / 'bag') if v is None else v) for k, v in overrides.items()}
    node = getattr(importlib.import_module(module), cls)(
        context=ros_context, parameter_overrides=[Parameter(k, value=v) for k, v in given.items()])
    try:
        for key, value in shared.items():
            if key in given:
                continue
            assert node.has_parameter(key), '%s has no parameter %s' % (name, key)
            declared = node.get_parameter(key).value
            assert declared == value or (list(declared) == list(value) if isinstance(
                value, list) else False), (name, key, declared, value)
    finally:
        if hasattr(node, 'close'):
            node.close()
        node.destroy_node()


def test_the_recorders_default_topics_are_the_registrys():
    recorder = load_params_file(shared_params_file())['/**/recorder']
    assert tuple(recorder['topics']) == RECORDED
    from dragon_recorder.recorder_topics import DEFAULT_TOPICS
    assert DEFAULT_TOPICS == RECORDED
    assert os.path.basename(shared_params_file()) == 'dragon.yaml'
