"""The ros2msg schemas against the installed .msg files, read and resolved independently here."""

import os
import re
import sys

from ament_index_python.packages import get_package_share_directory, PackageNotFoundError
from dragon_viewer.topics import CONTACT_MARKERS, make_typestore, RELAYED, ros2msg_schema
import pytest

PRIMITIVES = {'bool', 'byte', 'char', 'float32', 'float64', 'int8', 'uint8', 'int16', 'uint16',
              'int32', 'uint32', 'int64', 'uint64', 'string', 'wstring'}


def share(package):
    """Share folder of an installed package: the workspace's, else the wheels' (venv prefix)."""
    try:
        return get_package_share_directory(package)
    except PackageNotFoundError:
        return os.path.join(sys.prefix, 'share', package)


def msg_fields(package, name):
    """(type, name) of each field of an installed .msg file, constants as 'NAME=value'."""
    path = os.path.join(share(package), 'msg', name + '.msg')
    fields = []
    for line in open(path).read().splitlines():
        line = line.split('#', 1)[0].strip()
        if not line:
            continue
        ftype, rest = line.split(None, 1)
        if '=' in rest:
            fields.append((ftype, re.sub(r'\s+', '', rest)))
        else:
            fields.append((ftype, rest.split()[0]))   # a default value may follow the name
    return fields


def base_type(ftype, package):
    ftype = re.sub(r'\[.*\]$', '', ftype).split('<=')[0]
    if ftype in PRIMITIVES:
        return None
    if '/' not in ftype:
        return '%s/%s' % (package, ftype)
    return ftype


def dependencies(package, name, seen):
    for ftype, _ in msg_fields(package, name):
        dep = base_type(ftype, package)
        if dep is not None and dep not in seen:
            seen.add(dep)
            dependencies(*dep.split('/'), seen)
    return seen


def sections(text):
    """{'pkg/Type' or '': [(type, name), ...]} of a ros2msg schema text."""
    out, current = {}, ''
    out[current] = []
    for line in text.splitlines():
        if re.fullmatch(r'=+', line.strip()):
            continue
        if line.startswith('MSG: '):
            current = line[5:].strip()
            out[current] = []
            continue
        if line.strip():
            ftype, rest = line.split(None, 1)
            out[current].append((ftype, re.sub(r'\s+', '', rest) if '=' in rest
                                 else rest.split()[0]))
    return out


@pytest.fixture(scope='module')
def typestore():
    share = get_package_share_directory('dragon_msgs')
    return make_typestore([('dragon_msgs', os.path.join(share, 'msg'))])


@pytest.mark.parametrize('topic', RELAYED + (CONTACT_MARKERS,), ids=lambda t: t.name)
def test_schema_is_the_type_and_every_dependency(typestore, topic):
    package, _, name = topic.msgtype.split('/')
    got = sections(ros2msg_schema(typestore, topic.msgtype))

    def normal(fields, pkg):
        # Same type however written: 'Pose[]' in geometry_msgs is 'geometry_msgs/Pose[]'.
        out = []
        for ftype, fname in fields:
            array = ftype[len(re.sub(r'\[.*\]$', '', ftype)):]
            out.append(((base_type(ftype, pkg) or ftype.split('<=')[0].split('[')[0]) + array,
                        fname))
        return out
    assert normal(got.pop(''), package) == normal(msg_fields(package, name), package)
    assert set(got) == dependencies(package, name, set())
    for dep, fields in got.items():
        pkg, dep_name = dep.split('/')
        assert normal(fields, pkg) == normal(msg_fields(pkg, dep_name), pkg), dep


def test_unknown_type_is_refused(typestore):
    with pytest.raises(KeyError):
        ros2msg_schema(typestore, 'dragon_msgs/msg/NoSuchThing')
