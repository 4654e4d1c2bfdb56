"""
Who may import whom (docs/architecture.md), checked on the imports of every module under src/.

Pure: the modules are parsed with ``ast``, never imported, so every import counts, also one inside
a function. The rules:

- a core module (dragon_kinematics, dragon_collision, dragon_planner, except their node side:
  the ``*_node`` modules and the ``*_messages`` adapters that write core results into
  interface messages) imports no ROS: not rclpy, rcl*, rosidl*, ament*, no interface package
  (``*_msgs``, ``*_interfaces``, ``*_srvs``), not dragon_ros or dragon_bringup, no node module;
- the cores depend one way: planner -> collision -> kinematics;
- dragon_ros (the nodes' glue) imports no core, node or dragon_bringup: the node packages depend
  on it, so it must not depend on them;
- a node-side module imports its own package, the cores below it, dragon_ros and the interfaces,
  never another package's node or dragon_bringup;
- dragon_bringup and dragon_viewer sit on top and may import any of them.
"""

import ast
from pathlib import Path

SRC = Path(__file__).resolve().parent.parent / 'src'
CORES = ('dragon_kinematics', 'dragon_collision', 'dragon_planner')
# What each core package may import of the project's packages (the direction of dependency).
CORE_MAY_IMPORT = {
    'dragon_kinematics': {'dragon_kinematics'},
    'dragon_collision': {'dragon_collision', 'dragon_kinematics'},
    'dragon_planner': {'dragon_planner', 'dragon_collision', 'dragon_kinematics'},
}
PROJECT = set(CORES) | {'dragon_ros', 'dragon_bringup', 'dragon_msgs'}
ROS_PREFIXES = ('rcl', 'rosidl', 'ament', 'rmw', 'launch')
INTERFACE_SUFFIXES = ('_msgs', '_interfaces', '_srvs')


def imports_of(path, package_dir):
    """Return the dotted names module ``path`` imports (relative ones resolved in its package)."""
    tree = ast.parse(path.read_text(), filename=str(path))
    # dragon_x/sub/mod.py -> ['dragon_x', 'sub', 'mod']; for __init__.py one level up is the
    # package itself, as it should be.
    here = list(path.relative_to(package_dir).with_suffix('').parts)
    names = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names += [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = here[:-node.level]
                prefix = '.'.join(base + ([node.module] if node.module else []))
            else:
                prefix = node.module
            names.append(prefix)
            # "from pkg import module" imports the module: a node imported that way counts too.
            names += ['%s.%s' % (prefix, alias.name) for alias in node.names]
    return names


def is_ros(name):
    """Whether an import (dotted name) is of ROS: client library, tooling or interfaces."""
    top = name.split('.')[0]
    return (top.startswith(ROS_PREFIXES) or top.endswith(INTERFACE_SUFFIXES)
            or top in ('dragon_ros', 'dragon_bringup', 'dragon_msgs'))


def is_node_module(name):
    """Whether a dotted name is a node module (``pkg.something_node``)."""
    return name.split('.')[-1].endswith('_node')


def violations(src=SRC):
    """Return one line per import under ``src`` against the rules of the module docstring."""
    found = []
    for package_dir in sorted(p for p in Path(src).iterdir() if (p / p.name).is_dir()):
        package = package_dir.name
        for path in sorted((package_dir / package).rglob('*.py')):
            for name in imports_of(path, package_dir):
                why = _rule_broken(package, path.stem, name, name.split('.')[0])
                if why:
                    found.append('%s imports %s: %s' % (path.relative_to(package_dir), name, why))
    return found


NODE_SIDE_SUFFIXES = ('_node', '_messages')


def _rule_broken(package, module, name, top):
    if package in CORES and not module.endswith(NODE_SIDE_SUFFIXES):
        if is_ros(name):
            return 'a core imports no ROS'
        if top in PROJECT and top not in CORE_MAY_IMPORT[package]:
            return 'against the direction planner -> collision -> kinematics'
        if is_node_module(name):
            return 'a core imports no node'
    elif package in CORES:  # the node side
        if top == 'dragon_bringup':
            return 'a node does not import the bringup'
        if top in CORES and top not in CORE_MAY_IMPORT[package]:
            return 'against the direction planner -> collision -> kinematics'
        if is_node_module(name) and not name.endswith('.' + module):
            return "a node does not import another node's module"
    elif package == 'dragon_ros':
        if top in CORES or top == 'dragon_bringup':
            return 'the glue imports no core, node or bringup (they depend on it)'
    return None


def test_the_packages_import_along_the_dependency_direction():
    assert violations() == []


def test_the_check_catches_imports_against_the_direction(tmp_path):
    def module(package, name, text):
        path = tmp_path / package / package / (name + '.py')
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text)
    module('dragon_kinematics', '__init__', '')
    module('dragon_kinematics', 'chain', 'import rclpy\nfrom . import kinematics_node\n')
    module('dragon_kinematics', 'paths', 'def f():\n    from dragon_collision import sat\n')
    module('dragon_kinematics', 'kinematics_node', 'import rclpy\nfrom dragon_ros import cdr\n')
    module('dragon_collision', 'sat', 'from dragon_msgs.msg import ContactArray\n')
    module('dragon_collision', 'frame_check', 'from dragon_kinematics.bench import B\n')
    module('dragon_planner', 'genetic', 'from dragon_ros.cdr import decode_pose_array\n')
    module('dragon_planner', 'planner_messages', 'from dragon_msgs.msg import TurnaroundPlan\n')
    module('dragon_planner', 'planner_node',
           'from dragon_kinematics import kinematics_node\nfrom dragon_collision import sat\n')
    module('dragon_ros', 'parameters', 'from dragon_kinematics.bench import BenchGeometry\n')
    module('dragon_bringup', 'main_job', 'from dragon_planner import planner_node\n')
    found = violations(tmp_path)
    expected = [
        'dragon_collision/sat.py imports dragon_msgs.msg',
        'dragon_kinematics/chain.py imports rclpy',
        'dragon_kinematics/chain.py imports dragon_kinematics.kinematics_node',
        'dragon_kinematics/paths.py imports dragon_collision',
        'dragon_planner/genetic.py imports dragon_ros.cdr',
        'dragon_planner/planner_node.py imports dragon_kinematics.kinematics_node',
        'dragon_ros/parameters.py imports dragon_kinematics.bench',
    ]
    for start in expected:
        assert any(line.startswith(start + ':') for line in found), (start, found)
    # Allowed: a node importing rclpy, dragon_ros and lower cores; a core importing a lower
    # core; the bringup importing a node.
    for allowed in ('kinematics_node.py', 'frame_check.py', 'main_job.py', 'planner_messages.py',
                    'planner_node.py imports dragon_collision'):
        assert not any(allowed in line for line in found), (allowed, found)
