"""
A node's ``--help``: its usage, parameters with ranges, topics and services, without ROS.

``node_runner.run`` prints ``usage(factory, name, argv)`` and exits 0 when the command line
asks for help (``wants_help``), before rclpy is initialised: no context, no node, no DDS
participant, no file. The parameters are read from the node's own declarations: its
``parameters.ParameterTable`` rows (module-level tables, read as data), the calls
``declare(node, NAME, DEFAULT, DESCRIPTION, LOW, HIGH, read_only=...)``,
``declare_quantity(node, QUANTITY, name=...)``, ``declare_dragon(node, QUANTITIES, ...)`` and
``introspect(node, ...)`` in the source of the node's module and of the modules of its own
package it imports (parsed with ``ast``; their arguments evaluated in the module's namespace,
shown as written when that fails). Nothing else declares them without a node: building one is
what ``--help`` must not do. Topics, services and actions come from ``graph_names``.

>>> wants_help(['kinematics_node', '--ros-args', '-p', 'loop:=true']), wants_help(['x', '-h'])
(False, True)
>>> parameter_line(Declared('publish_rate_hz', 10.0, 'Publishing rate (Hz)', 0.1, 2000.0))
'  publish_rate_hz (double, default 10.0, in [0.1, 2000]): Publishing rate (Hz)'
"""

import ast
from dataclasses import dataclass
import inspect
import os
import sys
import textwrap

from . import graph_names

__all__ = ['Declared', 'declared_parameters', 'parameter_line', 'usage', 'wants_help']

HELP_FLAGS = ('-h', '--help')
_TYPE_NAMES = {bool: 'bool', int: 'integer', float: 'double', str: 'string',
               list: 'string array'}


@dataclass(frozen=True)
class Declared:
    """One parameter as the node declares it (``low``/``high``: its range, None if open)."""

    name: str
    default: object
    description: str
    low: object = None
    high: object = None
    read_only: bool = False
    group: str = ''


def wants_help(argv):
    """Whether the command line (``argv[0]`` the program) holds ``-h`` or ``--help``."""
    return any(arg in HELP_FLAGS for arg in argv[1:])


def _number(value):
    return '%g' % value if isinstance(value, float) else str(value)


def parameter_line(entry):
    """Return one parameter's help line: name, type, default, range, read-only, description."""
    kind = _TYPE_NAMES.get(type(entry.default), type(entry.default).__name__)
    facts = ['%s, default %r' % (kind, entry.default)]
    if entry.low is not None or entry.high is not None:
        facts.append('in [%s, %s]' % (_number(entry.low), _number(entry.high)))
    if entry.read_only:
        facts.append('read-only')
    return '  %s (%s): %s' % (entry.name, ', '.join(facts), entry.description)


def _evaluate(node, namespace):
    try:
        code = compile(ast.Expression(node), '<declaration>', 'eval')
        return eval(code, namespace)  # noqa: S307 - the node's own source, as it runs it
    except Exception:  # noqa: B902 - an argument that needs the node: shown as written
        return ast.unparse(node)


def _call_name(call):
    func = call.func
    return func.id if isinstance(func, ast.Name) else getattr(func, 'attr', None)


def _arguments(call, names, namespace):
    """Map ``call``'s positional and keyword arguments onto ``names`` (evaluated)."""
    values = {name: _evaluate(arg, namespace) for name, arg in zip(names, call.args)}
    values.update({k.arg: _evaluate(k.value, namespace) for k in call.keywords if k.arg})
    return values


def _quantity(quantity, name=None, read_only=False, group=''):
    unit = ' (%s)' % quantity.unit if quantity.unit else ''
    return Declared(name or quantity.name, quantity.default, quantity.description + unit,
                    quantity.low, quantity.high, read_only, group)


def _from_call(call, namespace):
    """Return the Declared entries one declaring call makes (none for another call)."""
    kind = _call_name(call)
    if kind == 'declare':
        a = _arguments(call, ('node', 'name', 'default', 'description', 'low', 'high',
                              'read_only'), namespace)
        if 'name' not in a:     # a ParameterTable's declare(node): its rows are read as data
            return []
        return [Declared(a['name'], a['default'], a['description'], a.get('low'),
                         a.get('high'), bool(a.get('read_only', False)))]
    if kind == 'declare_quantity':
        a = _arguments(call, ('node', 'quantity', 'read_only', 'strict', 'name'), namespace)
        return [_quantity(a['quantity'], a.get('name'), bool(a.get('read_only', False)))]
    if kind == 'declare_dragon':
        quantities = _arguments(call, ('node', 'quantities'), namespace)['quantities']
        return [_quantity(q, read_only=True, group='dragon') for q in quantities]
    if kind == 'introspect':
        from .introspection import MODES, PARAMETER
        return [Declared(PARAMETER, 'off', 'Service calls on <service>/_service_event: %s'
                         % ', '.join(MODES), read_only=True)]
    return []


def _own_modules(module):
    """Return ``module`` and the modules of its package it imports (already imported)."""
    package = module.__name__.split('.')[0]
    found = [module]
    for value in vars(module).values():
        owner = inspect.getmodule(value)
        if (owner is not None and owner not in found
                and owner.__name__.split('.')[0] == package):
            found.append(owner)
    return found


def _table_rows(module):
    """Return the Declared rows of the ParameterTables ``module`` defines (duck-typed)."""
    rows = []
    for value in vars(module).values():
        settings = getattr(value, 'settings', None)
        if isinstance(settings, tuple) and all(hasattr(r, 'live') for r in settings):
            rows += [Declared(r.name, r.default, r.description, r.low, r.high, r.read_only)
                     for r in settings]
    return rows


def declared_parameters(module):
    """Return the Declared parameters of a node module, in the order of its source."""
    out, seen = [], set()
    for source_module in _own_modules(module):
        try:
            tree = ast.parse(inspect.getsource(source_module))
        except (OSError, TypeError, SyntaxError):
            continue
        calls = sorted((n for n in ast.walk(tree) if isinstance(n, ast.Call)),
                       key=lambda n: (n.lineno, n.col_offset))
        entries = [e for call in calls for e in _from_call(call, vars(source_module))]
        for entry in _table_rows(source_module) + entries:
            if entry.name not in seen:
                seen.add(entry.name)
                out.append(entry)
    return out


def _graph_lines(name):
    """Return the lines of what node ``name`` publishes, subscribes, serves (graph_names)."""
    rows = [('publishes', t.name, t.msgtype) for t in graph_names.TOPICS if t.publisher == name]
    rows += [('subscribes', t.name, t.msgtype) for t in graph_names.TOPICS
             if name in t.subscribers]
    rows += [('publishes', '/diagnostics', 'diagnostic_msgs/msg/DiagnosticArray (1 Hz)')]
    rows += [('serves', s.name, s.srvtype) for s in graph_names.SERVICES if s.server == name]
    rows += [('action', a.name, a.actiontype) for a in graph_names.ACTIONS if a.server == name]
    return ['  %-10s %-28s %s' % row for row in rows]


def usage(factory, name, argv):
    """Return the ``--help`` text of the node ``factory`` builds (``name`` its node name)."""
    module = sys.modules[factory.__module__]
    package = module.__name__.split('.')[0]
    program = os.path.basename(argv[0]) if argv else name
    summary = (module.__doc__ or '').strip().splitlines()[:1]
    parameters = declared_parameters(module)
    own = [parameter_line(p) for p in parameters if not p.group]
    dragon = [parameter_line(p) for p in parameters if p.group == 'dragon']
    text = ['usage: scripts/ros2_run %s %s [-h] [--ros-args ARGS...]' % (package, program),
            '       (ros2 run %s %s ... elsewhere)' % (package, program), '']
    text += summary + ['', 'Node: %s (run under -r __ns:=%s as dragon_bringup runs it; names '
                       'below are relative to the namespace)' % (name, graph_names.NAMESPACE)]
    text += ['', 'Parameters (-p NAME:=VALUE or --params-file FILE):'] + own
    text += ['  use_sim_time (bool, default False): follow /clock (every ROS node has it)',
             '  qos_overrides.<topic>.<publisher|subscription>.<policy> (read-only): the QoS of '
             'an endpoint that takes them (docs/running.md)']
    if dragon:
        text += ['', 'The dragon (read-only, the same keys on every node: docs/dragon.md):']
        text += dragon
    text += ['']
    text += ['Topics, services and actions:'] + _graph_lines(name) + ['']
    text += textwrap.dedent("""\
        ROS arguments (after --ros-args):
          -r __ns:=/dragon          the namespace (dragon_bringup's)
          -r __node:=NAME           another node name
          -p NAME:=VALUE            one parameter (a value out of its range is refused)
          --params-file FILE        parameters from a file, e.g.
                                    install/dragon_bringup/share/dragon_bringup/config/dragon.yaml
          --log-level LEVEL         debug, info, warn, error or fatal
        Stops on SIGINT / SIGTERM (exit 0); exit 2: a configuration refused.""").splitlines()
    return '\n'.join(text) + '\n'
