"""
The one place that knows the graph's nodes, where their executables are and how to start one.

There is no ``ros2`` CLI among the wheels: ``executable(package, name)`` resolves a file exactly
as ``ros2 run`` does (package prefix from the ament index + ``lib/<package>/<name>``).
``child_env`` is the environment of every process the project starts: discovery stays on this
machine (``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST``) unless the variable is set to a non-empty
value on purpose; EMPTY counts as unset, because rmw reads an empty value as its default, which
multicasts off the machine. ``node_argv`` is a node's command line (namespace, parameter files,
further ROS arguments) and ``start_node`` runs it. ``NODES`` is the graph's node table.

The start script, the main job, the tests and the benchmarks go through here;
``python -m dragon_bringup.processes PACKAGE EXECUTABLE [ARGS...]`` runs one as ``ros2 run``
would. ``scripts/ros2_run`` does the same in bash, without starting a Python only to find the
file (tests/test_ros2_run.py holds the two to the same paths and errors).
"""

from dataclasses import dataclass
import os
import subprocess
import sys

from dragon_ros.graph_names import NAMESPACE, NODE_NAMES

__all__ = ['child_env', 'DISCOVERY_RANGE', 'executable', 'ExecutableNotFound',
           'keep_discovery_local', 'NAMESPACE', 'node_argv', 'node_entry', 'NodeEntry', 'NODES',
           'shared_params_file', 'start_node']

DISCOVERY_RANGE = 'ROS_AUTOMATIC_DISCOVERY_RANGE'


@dataclass(frozen=True)
class NodeEntry:
    """One node of the graph: its name (under NAMESPACE), package and installed executable."""

    name: str
    package: str
    executable: str


# Package and executable of each node of the graph (dragon_ros.graph_names.NODE_NAMES).
_EXECUTABLES = {
    'kinematics': ('dragon_kinematics', 'kinematics_node'),
    'collision': ('dragon_collision', 'collision_node'),
    'planner': ('dragon_planner', 'planner_node'),
    'recorder': ('dragon_recorder', 'recorder_node'),
    'viewer': ('dragon_viewer', 'viewer_node'),
}
#: The graph's nodes, in the start script's start order; the recorder only with --record, the
#: viewer only with --view.
NODES = tuple(NodeEntry(name, *_EXECUTABLES[name]) for name in NODE_NAMES)


class ExecutableNotFound(FileNotFoundError):
    """An executable is not installed (the package is unknown or has no such file)."""


def node_entry(name):
    """Return the NodeEntry of node ``name``; KeyError for a name not in NODES."""
    for entry in NODES:
        if entry.name == name:
            return entry
    raise KeyError("no node '%s' in the graph (one of %s)"
                   % (name, ', '.join(e.name for e in NODES)))


def executable(package, name):
    """
    Return the path of an installed executable, as ``ros2 run package name`` finds it.

    Raises ExecutableNotFound when the package is not in the ament index (a name with '/' never
    is) or the file is missing or not executable (both say to run ``make setup``).
    ``scripts/ros2_run`` resolves the same way in bash (tests/test_ros2_run.py): ``name`` is
    appended to ``<prefix>/lib/<package>/`` as given.
    """
    from ament_index_python.packages import get_package_prefix, PackageNotFoundError
    try:
        if '/' in package or not package:
            raise PackageNotFoundError(package)
        prefix = get_package_prefix(package)
    except PackageNotFoundError:
        raise ExecutableNotFound("package '%s' is not installed (run make setup, then source "
                                 'scripts/setup.bash)' % package) from None
    path = '%s/lib/%s/%s' % (prefix, package, name)
    if not (os.path.isfile(path) and os.access(path, os.X_OK)):
        raise ExecutableNotFound('%s is not an executable (run make setup)' % path)
    return path


def shared_params_file():
    """Return the installed shared parameters file, share/dragon_bringup/config/dragon.yaml."""
    from ament_index_python.packages import get_package_share_directory
    return os.path.join(get_package_share_directory('dragon_bringup'), 'config', 'dragon.yaml')


def child_env(base=None):
    """
    Return the environment of a child process: ``base`` (default os.environ), loopback default.

    A copy; ``ROS_AUTOMATIC_DISCOVERY_RANGE`` becomes LOCALHOST when unset, empty or blank, and
    output is unbuffered (a child's last lines reach its log before it dies).
    """
    env = dict(os.environ if base is None else base)
    if not env.get(DISCOVERY_RANGE, '').strip():
        env[DISCOVERY_RANGE] = 'LOCALHOST'
    env.setdefault('PYTHONUNBUFFERED', '1')
    return env


def keep_discovery_local(environ=None):
    """Apply ``child_env``'s discovery rule to ``environ`` in place (default: this process's)."""
    environ = os.environ if environ is None else environ
    environ[DISCOVERY_RANGE] = child_env(environ)[DISCOVERY_RANGE]


def node_argv(package, name, *ros_args, namespace=NAMESPACE, params_files=()):
    """
    Return the command line of an installed node.

    ``[executable, '--ros-args', '-r', '__ns:=<namespace>', '--params-file', f ..., *ros_args]``;
    later parameter files win over earlier ones. ExecutableNotFound if it is not installed.
    """
    argv = [executable(package, name), '--ros-args', '-r', '__ns:=' + namespace]
    for path in params_files:
        argv += ['--params-file', str(path)]
    return argv + [str(a) for a in ros_args]


def start_node(package, name, *ros_args, namespace=NAMESPACE, params_files=(), env=None,
               stdout=None, stderr=None, **popen_options):
    """
    Start an installed node as a child process (``subprocess.Popen``), stdin from /dev/null.

    ``env`` is passed through ``child_env``; ``stdout``, ``stderr`` and ``popen_options`` (for
    example ``preexec_fn``) as for Popen. The caller stops the process (SIGINT, as a terminal
    would).
    """
    return subprocess.Popen(node_argv(package, name, *ros_args, namespace=namespace,
                                      params_files=params_files),
                            env=child_env(env), stdin=subprocess.DEVNULL, stdout=stdout,
                            stderr=stderr, text=True, **popen_options)


def main(argv=None):
    """Run ``PACKAGE EXECUTABLE [ARGS...]`` as ``ros2 run`` would, with the child environment."""
    argv = sys.argv[1:] if argv is None else argv
    if len(argv) < 2:
        print('usage: ros2_run PACKAGE EXECUTABLE [ARGS...]', file=sys.stderr)
        return 2
    try:
        path = executable(argv[0], argv[1])
    except ExecutableNotFound as error:
        print('ros2_run: %s' % error, file=sys.stderr)
        return 2
    os.execve(path, [path] + argv[2:], child_env())


if __name__ == '__main__':
    sys.exit(main())
