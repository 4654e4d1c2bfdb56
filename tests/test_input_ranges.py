"""
One table of input ranges (``dragon_kinematics.inputs``) read by the .srv files and the nodes.

Every request field whose meaning has a range states that range in the comment above it,
written exactly as the table writes it; a parameter of the same meaning declares the same range
in its descriptor. A range changed in one place and not the other turns this red.
"""

from pathlib import Path

from dragon_kinematics import inputs
import pytest

MSGS = Path(__file__).resolve().parents[1] / 'src' / 'dragon_msgs'

# (interface file, field, quantity whose range the comment must state)
FIELDS = [
    ('srv/CoilInLimit.srv', 'pitch', inputs.COIL_IN_PITCH),
    ('srv/CoilInLimit.srv', 'head_speed', inputs.HEAD_SPEED),
    ('srv/GetState.srv', 'pitch', inputs.PITCH),
    ('srv/GetState.srv', 'head_speed', inputs.HEAD_SPEED),
    ('srv/GetState.srv', 'times', inputs.SCENARIO_TIME),
    ('srv/GetStateTable.srv', 'pitch', inputs.PITCH),
    ('srv/GetStateTable.srv', 'head_speed', inputs.HEAD_SPEED),
    ('srv/GetStateTable.srv', 'times', inputs.SCENARIO_TIME),
    ('srv/MaxHeadSpeed.srv', 'pitch', inputs.TURNAROUND_PITCH),
    ('srv/MaxHeadSpeed.srv', 'turnaround_radius', inputs.TURNAROUND_RADIUS),
    ('srv/MaxHeadSpeed.srv', 'speed_limit', inputs.SPEED_LIMIT),
    ('srv/MaxHeadSpeed.srv', 't_start', inputs.SCENARIO_TIME),
    ('srv/MaxHeadSpeed.srv', 't_start', inputs.WINDOW_SPAN),
    ('srv/PlanTurnaround.srv', 'pitch', inputs.TURNAROUND_PITCH),
    ('srv/PlanTurnaround.srv', 'turnaround_radius', inputs.TURNAROUND_RADIUS),
    ('srv/PlanTurnaround.srv', 'radius_ratio', inputs.RADIUS_RATIO),
    ('srv/PlanTurnaround.srv', 'population', inputs.GA_POPULATION),
    ('srv/PlanTurnaround.srv', 'population', inputs.GA_GENERATIONS),
    ('action/OptimizeTurnaround.action', 'pitch', inputs.TURNAROUND_PITCH),
    ('action/OptimizeTurnaround.action', 'turnaround_radius', inputs.TURNAROUND_RADIUS),
    ('action/OptimizeTurnaround.action', 'radius_ratio', inputs.RADIUS_RATIO),
    ('action/OptimizeTurnaround.action', 'population', inputs.GA_POPULATION),
    ('action/OptimizeTurnaround.action', 'population', inputs.GA_GENERATIONS),
    ('srv/SearchPitch.srv', 'pitch_min', inputs.PITCH),
    ('srv/SearchPitch.srv', 'tolerance', inputs.PITCH_TOLERANCE),
    ('srv/SearchPitch.srv', 'turnaround_radius', inputs.TURNAROUND_RADIUS),
    ('srv/SetPath.srv', 'path', inputs.PATH_LENGTH),
    ('srv/SetPath.srv', 'head_speed', inputs.HEAD_SPEED),
    ('srv/FirstContact.srv', 'head_speed', inputs.HEAD_SPEED),
    ('srv/PathHeadSpeed.srv', 'speed_limit', inputs.SPEED_LIMIT),
    ('msg/PathPiece.msg', 'radius', inputs.ARC_RADIUS),
    ('msg/PathPiece.msg', 'pitch', inputs.SPIRAL_PITCH),
    ('msg/PathPiece.msg', 'pitch', inputs.SPIRAL_THETA),
]


def _comment_above(path, field):
    """Return the comment lines directly above the first declaration of ``field``."""
    lines = (MSGS / path).read_text().splitlines()
    index = next(i for i, line in enumerate(lines)
                 if line.split('#')[0].split()[1:2] == [field])
    block = []
    for line in reversed(lines[:index]):
        if not line.startswith('#'):
            if line.split()[1:2] and block:   # a field of the same group (t_start / t_end)
                continue
            break
        block.append(line.lstrip('# '))
    return ' '.join(reversed(block))


@pytest.mark.parametrize('path,field,quantity', FIELDS,
                         ids=['%s:%s:%s' % (p.split('/')[-1], f, q.name) for p, f, q in FIELDS])
def test_request_fields_state_the_tables_range(path, field, quantity):
    comment = _comment_above(path, field)
    assert quantity.range_text() in comment, (path, field, quantity.range_text(), comment)


def test_every_range_is_a_real_interval_holding_its_default():
    quantities = [q for q in vars(inputs).values() if isinstance(q, inputs.Quantity)]
    assert len(quantities) >= len(inputs.DRAGON) + 5
    for q in quantities:
        assert q.low < q.high, q
        assert q.low <= q.default <= q.high or q.default == 0, q
        assert q.check(q.default) == q.default


@pytest.mark.parametrize('value', [5e-324, 1e-323, -0.0, 0.0, float('nan'), float('inf'),
                                   -float('inf'), 1.7976931348623157e308, True, '0.5', None])
def test_edge_values_are_refused_with_the_range(value):
    """The IEEE edge values are outside every pitch's range; non-numbers are named."""
    for q in (inputs.PITCH, inputs.COIL_IN_PITCH, inputs.TURNAROUND_PITCH):
        with pytest.raises(ValueError, match=q.name):
            q.check(value)


@pytest.mark.graph
@pytest.mark.parametrize('module,cls', [
    ('dragon_kinematics.kinematics_node', 'KinematicsNode'),
    ('dragon_collision.collision_node', 'CollisionNode'),
    ('dragon_planner.planner_node', 'PlannerNode'),
])
def test_each_node_declares_the_dragon_with_the_tables_ranges(ros_context, module, cls):
    import importlib
    node = getattr(importlib.import_module(module), cls)(context=ros_context)
    try:
        for q in inputs.DRAGON:
            descriptor = node.describe_parameter(q.name)
            ranges = descriptor.integer_range if q.is_count else descriptor.floating_point_range
            assert (ranges[0].from_value, ranges[0].to_value) == (q.low, q.high), q.name
            assert descriptor.read_only, q.name
            assert node.get_parameter(q.name).value == q.default
        if cls == 'PlannerNode':
            for name, q in (('ga_population', inputs.GA_POPULATION),
                            ('ga_generations', inputs.GA_GENERATIONS)):
                r = node.describe_parameter(name).integer_range[0]
                assert (r.from_value, r.to_value) == (q.low, q.high)
    finally:
        node.destroy_node()


def test_the_dragon_table_of_the_docs_is_the_tables():
    """docs/dragon.md lists every key of the dragon with the unit, default and range here."""
    text = (MSGS.parents[1] / 'docs' / 'dragon.md').read_text()
    rows = {line.split('|')[1].strip(' `'): [c.strip() for c in line.split('|')[2:6]]
            for line in text.splitlines() if line.startswith('| `')}
    assert list(rows) == [q.name for q in inputs.DRAGON]
    for q in inputs.DRAGON:
        unit, default, bounds, what = rows[q.name]
        assert unit == (q.unit or '—') and float(default) == q.default, q.name
        assert bounds + ((' ' + q.unit) if q.unit else '') == q.range_text(), q.name
        assert what == q.description, q.name
