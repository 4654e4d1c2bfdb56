"""
Who may import whom (docs/architecture.md), checked on the imports of every module under src/.

Pure: the modules are parsed with ``ast``, never imported, so every import counts, also one inside
a function. The rules:

- a core module (dragon_kinematics, dragon_collision, dragon_planner, except their node side:
  the ``*_node`` modules and the ``*_messages`` adapters that write core results into
  interface messages) imports no ROS: not rclpy, rcl*, rosidl*, ament*, no interface package
  (``*_msgs``, ``*_interfaces``, ``*_srvs``), not dragon_ros, no package above the cores
  (dragon_recorder, dragon_report, dragon_bringup, dragon_viewer), no node module;
- the cores depend one way: planner -> collision -> kinematics;
- dragon_ros (the nodes' glue) imports no core, node or package above it: the node packages
  depend on it, so it must not depend on them;
- a node-side module imports its own package, the cores below it, dragon_ros and the interfaces,
  never another package's node or a package above the cores;
- dragon_recorder (the recorder node and its bags) imports dragon_ros, the cores, the interfaces,
  rclpy and rosbags, never the report, the start script or another package's node;
- dragon_report (answers, contest files, figures, summary) imports the cores and only those
  modules of dragon_ros that import no ROS themselves (``graph_names``, ``params_layers``); never
  rclpy or any ROS, the interfaces, a node, the recorder, the start script or the viewer;
- dragon_client (the client library other stacks import) imports rclpy, the interfaces it speaks
  (dragon_msgs, nav_msgs, geometry_msgs, std_msgs, action_msgs), numpy and only those modules
  of dragon_ros that import no ROS (``graph_names``, ``cdr``); never a core, a node or a package
  above; of the project only dragon_bringup and dragon_viewer may import it;
- dragon_bringup (start script, main job) and dragon_viewer sit on top and may import any of them.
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
# The packages above the cores and dragon_ros.
ABOVE = ('dragon_recorder', 'dragon_report', 'dragon_bringup', 'dragon_viewer')
# The client library for other stacks: beside the nodes, below the start script and the viewer.
CLIENT = 'dragon_client'
CLIENT_INTERFACES = ('dragon_msgs', 'nav_msgs', 'geometry_msgs', 'std_msgs', 'action_msgs')
PROJECT = set(CORES) | set(ABOVE) | {'dragon_ros', 'dragon_msgs', CLIENT}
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
    """Whether an import (dotted name) is of ROS: client library, tooling, interfaces, our glue."""
    top = name.split('.')[0]
    return (top.startswith(ROS_PREFIXES) or top.endswith(INTERFACE_SUFFIXES)
            or top in ('dragon_ros', 'dragon_msgs', CLIENT) or top in ABOVE)


def is_node_module(name):
    """Whether a dotted name is a node module (``pkg.something_node``)."""
    return name.split('.')[-1].endswith('_node')


def pure_glue(src=SRC):
    """Return the dragon_ros modules that import no ROS (by name: 'dragon_ros.graph_names')."""
    package_dir = Path(src) / 'dragon_ros'
    imports = {}
    for path in sorted((package_dir / 'dragon_ros').glob('*.py')):
        module = 'dragon_ros.' + path.stem
        imports[module] = imports_of(path, package_dir)
    impure = {m for m, names in imports.items()
              if any(is_ros(n) and not n.startswith('dragon_ros') for n in names)}
    changed = True
    while changed:   # a module that imports an impure one of dragon_ros is impure too
        changed = False
        for module, names in imports.items():
            if module not in impure and any(n in impure or n.rsplit('.', 1)[0] in impure
                                            for n in names if n.startswith('dragon_ros.')):
                impure.add(module)
                changed = True
    return set(imports) - impure - {'dragon_ros.__init__'}


def violations(src=SRC):
    """Return one line per import under ``src`` against the rules of the module docstring."""
    found = []
    pure = pure_glue(src) if (Path(src) / 'dragon_ros').is_dir() else set()
    for package_dir in sorted(p for p in Path(src).iterdir() if (p / p.name).is_dir()):
        package = package_dir.name
        for path in sorted((package_dir / package).rglob('*.py')):
            for name in imports_of(path, package_dir):
                why = _rule_broken(package, path.stem, name, name.split('.')[0], pure)
                if why:
                    found.append('%s imports %s: %s' % (path.relative_to(package_dir), name, why))
    return found


NODE_SIDE_SUFFIXES = ('_node', '_messages')


def _rule_broken(package, module, name, top, pure):
    if top == CLIENT and package not in (CLIENT, 'dragon_bringup', 'dragon_viewer'):
        return 'only the start script, the main job and the viewer import the client'
    if package in CORES and not module.endswith(NODE_SIDE_SUFFIXES):
        if is_ros(name):
            return 'a core imports no ROS'
        if top in PROJECT and top not in CORE_MAY_IMPORT[package]:
            return 'against the direction planner -> collision -> kinematics'
        if is_node_module(name):
            return 'a core imports no node'
    elif package in CORES:  # the node side
        if top in ABOVE:
            return 'a node does not import a package above the cores'
        if top in CORES and top not in CORE_MAY_IMPORT[package]:
            return 'against the direction planner -> collision -> kinematics'
        if is_node_module(name) and not name.endswith('.' + module):
            return "a node does not import another node's module"
    elif package == 'dragon_ros':
        if top in CORES or top in ABOVE:
            return 'the glue imports no core, node or package above it (they depend on it)'
    elif package == 'dragon_recorder':
        if top in ('dragon_report', 'dragon_bringup', 'dragon_viewer'):
            return 'the recorder imports no report, start script or viewer'
        if top in CORES and is_node_module(name):
            return "the recorder does not import another package's node"
    elif package == 'dragon_report':
        return _report_rule_broken(name, top, pure)
    elif package == CLIENT:
        return _client_rule_broken(name, top, pure)
    return None


def _client_rule_broken(name, top, pure):
    if top in CORES or top in ABOVE or is_node_module(name):
        return 'the client imports no core, node or package above it'
    if top == 'dragon_ros' and name != 'dragon_ros' and not any(
            name == m or name.startswith(m + '.') for m in pure):
        return 'the client imports only the modules of dragon_ros that import no ROS'
    if top.endswith(INTERFACE_SUFFIXES) and top not in CLIENT_INTERFACES:
        return 'the client imports only the interfaces it speaks'
    return None


def _report_rule_broken(name, top, pure):
    if top == 'dragon_ros':
        if name != 'dragon_ros' and not any(name == m or name.startswith(m + '.')
                                            for m in pure):
            return 'the report imports only the modules of dragon_ros that import no ROS'
    elif is_ros(name) and top != 'dragon_report':
        return 'the report imports no ROS, interface, recorder, start script or viewer'
    elif is_node_module(name):
        return 'the report imports no node'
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
    module('dragon_bringup', 'main_job', 'from dragon_planner import planner_node\n'
           'from dragon_report import answers\nfrom dragon_recorder import bag_reader\n')
    module('dragon_ros', 'graph_names', 'from dataclasses import dataclass\n')
    module('dragon_ros', 'params_layers', 'import yaml\nfrom .graph_names import NAMESPACE\n')
    module('dragon_ros', 'diagnostics', 'import rclpy\n')
    module('dragon_ros', 'namesakes', 'from .diagnostics import OK\n')   # impure through it
    module('dragon_ros', 'signals', 'from dragon_recorder import bag_writer\n')
    module('dragon_collision', 'collision_node', 'from dragon_report import answers\n')
    module('dragon_recorder', 'recorder_node',
           'import rclpy\nfrom rosbags.rosbag2 import Writer\n'
           'from dragon_ros import qos_overrides\nfrom dragon_kinematics.dragon import Dragon\n'
           'from dragon_report import summary\n')
    module('dragon_recorder', 'bag_reader',
           'from dragon_bringup import processes\nfrom dragon_planner import planner_node\n')
    module('dragon_report', 'answers',
           'from dragon_planner import pitch_search\nfrom dragon_ros.graph_names import NODE_NAMES'
           '\nfrom dragon_ros import params_layers\nfrom . import summary\n')
    module('dragon_report', 'summary', 'import rclpy\nfrom dragon_ros.diagnostics import OK\n')
    module('dragon_report', 'plots',
           'from dragon_ros import namesakes\nimport dragon_recorder\n'
           'from dragon_msgs.msg import ContactArray\n'
           'from dragon_collision import collision_node\n')
    module('dragon_client', 'client',
           'import rclpy\nfrom rclpy.action import ActionClient\nimport numpy\n'
           'from dragon_msgs.srv import CoilInLimit\nfrom nav_msgs.msg import Path\n'
           'from dragon_ros.graph_names import SERVICES\nfrom dragon_ros import diagnostics\n'
           'from dragon_planner import pitch_search\nfrom dragon_bringup import processes\n'
           'from diagnostic_msgs.msg import DiagnosticArray\nfrom . import calls\n')
    module('dragon_recorder', 'bag_paths', 'from dragon_client import DragonClient\n')
    module('dragon_bringup', 'job_client', 'from dragon_client import DragonClient\n')
    found = violations(tmp_path)
    expected = [
        'dragon_collision/sat.py imports dragon_msgs.msg',
        'dragon_kinematics/chain.py imports rclpy',
        'dragon_kinematics/chain.py imports dragon_kinematics.kinematics_node',
        'dragon_kinematics/paths.py imports dragon_collision',
        'dragon_planner/genetic.py imports dragon_ros.cdr',
        'dragon_planner/planner_node.py imports dragon_kinematics.kinematics_node',
        'dragon_ros/parameters.py imports dragon_kinematics.bench',
        'dragon_ros/signals.py imports dragon_recorder',
        'dragon_collision/collision_node.py imports dragon_report',
        'dragon_recorder/recorder_node.py imports dragon_report',
        'dragon_recorder/bag_reader.py imports dragon_bringup',
        'dragon_recorder/bag_reader.py imports dragon_planner.planner_node',
        'dragon_report/summary.py imports rclpy',
        'dragon_report/summary.py imports dragon_ros.diagnostics',
        'dragon_report/plots.py imports dragon_ros.namesakes',
        'dragon_report/plots.py imports dragon_recorder',
        'dragon_report/plots.py imports dragon_msgs.msg',
        'dragon_report/plots.py imports dragon_collision.collision_node',
        'dragon_client/client.py imports dragon_ros.diagnostics',
        'dragon_client/client.py imports dragon_planner',
        'dragon_client/client.py imports dragon_bringup',
        'dragon_client/client.py imports diagnostic_msgs.msg',
        'dragon_recorder/bag_paths.py imports dragon_client',
    ]
    for start in expected:
        assert any(line.startswith(start + ':') for line in found), (start, found)
    # Allowed: a node importing rclpy, dragon_ros and lower cores; a core importing a lower
    # core; the bringup importing a node, the report and the recorder; the recorder importing
    # rclpy, rosbags, dragon_ros and a core; the report importing a core, the pure modules of
    # dragon_ros and itself.
    for allowed in ('kinematics_node.py', 'frame_check.py', 'main_job.py', 'planner_messages.py',
                    'planner_node.py imports dragon_collision', 'answers.py',
                    'recorder_node.py imports rclpy', 'recorder_node.py imports rosbags',
                    'recorder_node.py imports dragon_ros', 'recorder_node.py imports dragon_kin',
                    'params_layers.py', 'graph_names.py', 'job_client.py',
                    'client.py imports rclpy', 'client.py imports numpy',
                    'client.py imports dragon_msgs', 'client.py imports nav_msgs',
                    'client.py imports dragon_ros.graph_names', 'client.py imports dragon_client'):
        assert not any(allowed in line for line in found), (allowed, found)
    # parameters imports a core (a violation of its own, above), not ROS; signals imports the
    # recorder.
    assert pure_glue(tmp_path) == {'dragon_ros.graph_names', 'dragon_ros.params_layers',
                                   'dragon_ros.parameters'}


def module_graph(src=SRC):
    """Return {module: the project modules it imports}, every import counted (also local)."""
    modules = {}
    for package_dir in sorted(p for p in Path(src).iterdir() if (p / p.name).is_dir()):
        for path in sorted((package_dir / package_dir.name).rglob('*.py')):
            name = '.'.join(path.relative_to(package_dir).with_suffix('').parts)
            modules[name[:-len('.__init__')] if name.endswith('.__init__') else name] = path
    graph = {}
    for name, path in modules.items():
        package_dir = Path(src) / name.split('.')[0]
        targets = set()
        for imported in imports_of(path, package_dir):
            while imported and imported not in modules:     # 'pkg.mod.name' -> 'pkg.mod'
                imported = imported.rpartition('.')[0]
            if imported and imported != name and imported != name.split('.')[0]:
                targets.add(imported)
        graph[name] = targets
    return graph


def import_cycles(graph):
    """Return the strongly connected components of more than one module (Tarjan), sorted."""
    index, low, stack, on_stack, found = {}, {}, [], set(), []

    def visit(node):
        index[node] = low[node] = len(index)
        stack.append(node)
        on_stack.add(node)
        for target in sorted(graph.get(node, ())):
            if target not in index:
                visit(target)
                low[node] = min(low[node], low[target])
            elif target in on_stack:
                low[node] = min(low[node], index[target])
        if low[node] == index[node]:
            component = []
            while True:
                top = stack.pop()
                on_stack.discard(top)
                component.append(top)
                if top == node:
                    break
            if len(component) > 1:
                found.append(sorted(component))

    for node in sorted(graph):
        if node not in index:
            visit(node)
    return sorted(found)


def test_no_import_cycle_counting_imports_inside_functions():
    assert import_cycles(module_graph()) == []


def test_the_cycle_check_sees_a_cycle_hidden_in_a_function(tmp_path):
    package = tmp_path / 'dragon_kinematics' / 'dragon_kinematics'
    package.mkdir(parents=True)
    (package / '__init__.py').write_text('')
    (package / 'scenarios.py').write_text('from .route import Route\n')
    (package / 'route.py').write_text('def f():\n    from .scenarios import coil_in\n')
    (package / 'chain.py').write_text('from .route import Route\n')
    assert import_cycles(module_graph(tmp_path)) == [['dragon_kinematics.route',
                                                      'dragon_kinematics.scenarios']]


def private_imports(src=SRC):
    """Return 'module imports private' for each import of another package's ``_`` module."""
    found = []
    for name, targets in module_graph(src).items():
        for target in sorted(targets):
            if (target.split('.')[0] != name.split('.')[0]
                    and any(part.startswith('_') for part in target.split('.')[1:])):
                found.append('%s imports %s' % (name, target))
    return found


def test_no_package_imports_another_packages_private_module():
    assert private_imports() == []
