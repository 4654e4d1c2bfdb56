"""
ROS 2 parameter files read as rcl reads them, and layered so that a later layer wins (no rclpy).

rcl merges every ``--params-file`` and ``-p`` of a command line into one list of node sections,
kept in the order in which each section key FIRST appears, and a node applies the matching
sections in that order. So a ``-p`` (stored under ``/**``) loses against a ``/**/kinematics``
section of any file in which ``/**`` appeared first (dragon.yaml puts ``/**`` last for that
reason), and a user file's ``/**/kinematics`` value loses against dragon.yaml's ``/**``. The
start script therefore passes the shared file and the user's files as given, then one generated
file whose ``/<ns>/<node>`` sections repeat, per node, everything the user's files and the
command-line options set for that node, in order. That section key
first appears after every key of the shared file (and after the user's, unless the user wrote
the same exact key before another one matching the node), so the generated values win.
PyYAML is imported by the functions that read or write YAML: ``dragon_answer`` without
``--params`` / ``-p`` never needs it (docs/performance.md, start-up).
"""

import re

__all__ = ['PARAMS_KEY', 'deep_merge', 'dump_sections', 'layered_params', 'load_params_file',
           'node_matches', 'parse_assignment']

PARAMS_KEY = 'ros__parameters'


def node_matches(pattern, fqn):
    """
    Tell whether the section key ``pattern`` applies to the node ``fqn`` ('/ns/name').

    ``**`` matches any run of characters, ``*`` one name component; a key without a leading '/'
    is relative to the node's namespace.
    """
    if not pattern.startswith('/'):
        pattern = fqn.rsplit('/', 1)[0] + '/' + pattern
    regex = ''.join('.*' if token == '**' else '[^/]*' if token == '*' else re.escape(token)
                    for token in re.split(r'(\*\*|\*)', pattern))
    return re.fullmatch(regex, fqn) is not None or (pattern == '/**')


def load_params_file(path):
    """Read a ROS 2 parameters file: {section key: {name: value}}; ValueError if malformed."""
    import yaml
    try:
        with open(path) as stream:
            data = yaml.safe_load(stream)
    except (OSError, yaml.YAMLError) as error:
        raise ValueError('cannot read parameters file %s: %s' % (path, error)) from None
    if data is None:
        return {}
    if not isinstance(data, dict):
        raise ValueError('parameters file %s: the top level must map node keys to sections'
                         % path)
    sections = {}
    for key, section in data.items():
        if not (isinstance(key, str) and isinstance(section, dict)
                and isinstance(section.get(PARAMS_KEY, {}), dict)):
            raise ValueError("parameters file %s: section '%s' must hold a '%s' mapping"
                             % (path, key, PARAMS_KEY))
        sections[key] = section.get(PARAMS_KEY) or {}
    return sections


def deep_merge(base, update):
    """Return ``base`` updated by ``update``; nested mappings (dotted parameter names) merged."""
    merged = dict(base)
    for name, value in update.items():
        if isinstance(value, dict) and isinstance(merged.get(name), dict):
            merged[name] = deep_merge(merged[name], value)
        else:
            merged[name] = value
    return merged


def parse_assignment(assignment):
    """Split 'name:=value' and read the value as YAML, as ``-p`` does."""
    name, sep, text = assignment.partition(':=')
    if not (sep and name):
        raise ValueError("expected name:=value, got '%s'" % assignment)
    import yaml
    try:
        return name, yaml.safe_load(text) if text.strip() else ''
    except yaml.YAMLError as error:
        raise ValueError("cannot read the value of '%s': %s" % (assignment, error)) from None


def layered_params(fqn, user_files, assignments):
    """
    Merge everything the user set for node ``fqn``: matching sections of ``user_files``, in order.

    ``user_files`` are loaded files (load_params_file); ``assignments`` 'name:=value' strings
    applied last.
    """
    merged = {}
    for sections in user_files:
        for key, values in sections.items():
            if node_matches(key, fqn):
                merged = deep_merge(merged, values)
    for assignment in assignments:
        name, value = parse_assignment(assignment)
        merged = deep_merge(merged, {name: value})
    return merged


def dump_sections(per_node):
    """Return the YAML text of {node fqn: params} (nodes without params left out)."""
    import yaml
    data = {fqn: {PARAMS_KEY: params} for fqn, params in per_node.items() if params}
    return yaml.safe_dump(data, default_flow_style=False, sort_keys=False)
