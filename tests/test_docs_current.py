"""
The docs cite only what exists: every file, line, test, module and name they put in backticks.

README.md and docs/*.md (and a package's README, if one has it) are read outside their fenced
blocks (those run in ``test_docs_recipes``). In each inline code span:

- a path under ``src/``, ``tests/``, ``benchmarks/``, ``scripts/`` or ``docs/``, or one that
  starts with a package (``dragon_report/contest_tables.py``), must exist; a bare ``name.py``
  must be a file of one of those folders;
- ``file.py:N`` must have a line N; ``file.py::test_name`` must define that test, and a bare
  ``test_name`` must be a test of the suite;
- ``dragon_pkg.module[.name[.attribute]]`` must be a module of that package (an interface of
  dragon_msgs), ``name`` defined in it and ``attribute`` in that class; ``module.name`` with a
  module of ours (``chain.place_chain``, ``graph_helpers.STOP_BOUND_S``) likewise, and a module
  name that git history says was removed from ``src/`` is refused as such;
- ``Class.attribute`` of a class of ours or of a dragon_msgs interface must name a member.

A variable named like a module of ours reads as that module (``dragon.radius_ratio`` is the
module ``dragon``): write the class instead (``Dragon.radius_ratio``).

Relative markdown links must reach a file, and their ``#anchor`` one of its headings; and
docs/packages.md must list every module of every package, no more. Everything the docs say of
other libraries (``np.median``, ``rclpy.Context``) is not ours and is not checked. Pure: nothing
is imported or run but ``git log`` (history, when there is one).
"""

import ast
import functools
from pathlib import Path
import re
import subprocess

import pytest

ROOT = Path(__file__).resolve().parents[1]
SRC = ROOT / 'src'
DOCS = ([ROOT / 'README.md'] + sorted((ROOT / 'docs').glob('*.md'))
        + sorted(SRC.glob('*/README*')))
#: Folders whose files the docs cite by path from the workspace root.
TREES = ('src', 'tests', 'benchmarks', 'scripts', 'docs')
INTERFACE_KINDS = ('msg', 'srv', 'action')
#: Suffixes rosidl adds to an interface's name for its parts.
INTERFACE_PARTS = ('_Request', '_Response', '_Event', '_Goal', '_Result', '_Feedback')

CODE_SPAN = re.compile(r'(?<!`)`([^`\n]+)`(?!`)')
FENCE = re.compile(r'^\s*```')
LINK = re.compile(r'\[[^\]\n]*\]\(([^)\s]+)\)')
FILE_REF = re.compile(r'^(?P<path>[\w./+-]*\w\.(?:py|md|yaml|yml|json|srv|msg|action|rst|cfg|'
                      r'toml|txt|sh|bash|html|cmake|xml|ini))'
                      r'(?::(?P<line>\d+)(?:-\d+)?|::(?P<test>\w+)(?:\[[^\]]*\])?)?$')
DOTTED = re.compile(r'^[A-Za-z_]\w*(?:\.[A-Za-z_]\w*)+$')
BARE_TEST = re.compile(r'^test_\w+$')
TOKEN = re.compile(r'[^\s,;()`\'"=]+')


# --- the tree ------------------------------------------------------------------------------------


@functools.lru_cache(maxsize=None)
def _files_named(name):
    """Files called ``name`` in the cited folders (build products left out)."""
    found = []
    for tree in TREES:
        found += [p for p in (ROOT / tree).rglob(name) if '__pycache__' not in p.parts]
    return tuple(found)


@functools.lru_cache(maxsize=None)
def packages():
    """{package: its module folder} of the Python packages under src/."""
    return {p.name: p / p.name for p in sorted(SRC.iterdir())
            if (p / p.name / '__init__.py').exists()}


@functools.lru_cache(maxsize=None)
def modules_named(name):
    """Return the Python files under src/, tests/, benchmarks/ whose module name is ``name``."""
    return tuple(p for p in _files_named(name + '.py') if p.parts[len(ROOT.parts)] != 'docs')


@functools.lru_cache(maxsize=None)
def _tree(path):
    return ast.parse(path.read_text(encoding='utf-8'), filename=str(path))


def _defined(body):
    """{name: node} of what a module or class body defines (functions, classes, names)."""
    out = {}
    for node in body:
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)):
            out[node.name] = node
        elif isinstance(node, ast.Assign):
            for target in node.targets:
                for name in ast.walk(target):
                    if isinstance(name, ast.Name):
                        out[name.id] = node
        elif isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name):
            out[node.target.id] = node
        elif isinstance(node, (ast.Import, ast.ImportFrom)):
            for alias in node.names:
                out[(alias.asname or alias.name).split('.')[0]] = node
        elif isinstance(node, (ast.If, ast.Try)):
            out.update(_defined(node.body))
            for handler in getattr(node, 'handlers', ()):
                out.update(_defined(handler.body))
            out.update(_defined(node.orelse))
    return out


def _instance_attributes(cls):
    """Names a class sets on ``self`` in its methods (``self.x = ...``)."""
    names = set()
    for node in ast.walk(cls):
        if (isinstance(node, ast.Attribute) and isinstance(node.ctx, ast.Store)
                and isinstance(node.value, ast.Name) and node.value.id == 'self'):
            names.add(node.attr)
    return names


@functools.lru_cache(maxsize=None)
def classes():
    """{class name: [ClassDef, ...]} of every class under src/ and tests/."""
    out = {}
    for folder in (SRC, ROOT / 'tests'):
        for path in folder.rglob('*.py'):
            if '__pycache__' in path.parts:
                continue
            for node in ast.walk(_tree(path)):
                if isinstance(node, ast.ClassDef):
                    out.setdefault(node.name, []).append(node)
    return out


def _class_has(cls, name, seen=()):
    """Whether class ``cls`` (or a base class of ours) has member ``name``."""
    if name in _defined(cls.body) or name in _instance_attributes(cls):
        return True
    for base in cls.bases:
        base_name = base.id if isinstance(base, ast.Name) else getattr(base, 'attr', None)
        if base_name in seen:
            continue
        if any(_class_has(b, name, seen + (base_name,)) for b in classes().get(base_name, ())):
            return True
    return False


@functools.lru_cache(maxsize=None)
def suite_tests():
    """Every test function name of the suite (tests/ and src/*/test/)."""
    names = set()
    for path in list((ROOT / 'tests').glob('test_*.py')) + list(SRC.glob('*/test/test_*.py')):
        names |= {n.name for n in ast.walk(_tree(path))
                  if isinstance(n, (ast.FunctionDef, ast.AsyncFunctionDef))
                  and n.name.startswith('test_')}
    return names


@functools.lru_cache(maxsize=None)
def removed_modules():
    """Return the module names git history saw deleted under src/ (none without history)."""
    try:
        log = subprocess.run(['git', 'log', '--diff-filter=D', '--name-only', '--format=',
                              '--', 'src'], cwd=ROOT, capture_output=True, text=True,
                             timeout=60)
    except (OSError, subprocess.TimeoutExpired):
        return frozenset()
    if log.returncode != 0:
        return frozenset()
    return frozenset(Path(line).stem for line in log.stdout.split()
                     if line.endswith('.py') and '/test/' not in line)


def interface(name):
    """Return the dragon_msgs file of interface ``name`` (CoilInLimit_Event: its .srv), or None."""
    for part in INTERFACE_PARTS:
        if name.endswith(part):
            name = name[:-len(part)]
    for kind in INTERFACE_KINDS:
        path = SRC / 'dragon_msgs' / kind / ('%s.%s' % (name, kind))
        if path.exists():
            return path
    return None


def _interface_has(path, member):
    """Whether an interface file has a field or constant ``member`` (or the part it names)."""
    if member in ('Request', 'Response', 'Event', 'Goal', 'Result', 'Feedback'):
        return True
    for line in path.read_text(encoding='utf-8').splitlines():
        words = line.split('#')[0].replace('=', ' = ').split()
        if len(words) >= 2 and words[1] == member:
            return True
    return False


# --- the references ------------------------------------------------------------------------------


def code_spans(text):
    """Yield (line number, text) of each inline code span outside fenced blocks."""
    fenced = False
    for number, line in enumerate(text.splitlines(), 1):
        if FENCE.match(line):
            fenced = not fenced
            continue
        if not fenced:
            for match in CODE_SPAN.finditer(line):
                yield number, match.group(1)


def _resolve_path(path):
    """Return the files (or folders) a cited path may mean: [] if none exists, None if not ours."""
    first = path.split('/')[0]
    if '/' not in path:
        return list(_files_named(path))
    if first in TREES:
        return [ROOT / path] if (ROOT / path).exists() else []
    if first in packages() or (SRC / first).is_dir():
        candidates = [SRC / path, SRC / first / path]
        return [p for p in candidates if p.exists()]
    return None   # not a path of ours (an output such as runs/..., share/..., install/...)


def check_file(token):
    """Return what is wrong with a file reference, '' if nothing; None if it names no file."""
    match = FILE_REF.match(token)
    if not match:
        return None
    path = match.group('path').rstrip('/')
    if '/' not in path and not path.endswith('.py'):
        return ''   # a bare non-Python name is an output (summary.md, metadata.yaml)
    found = _resolve_path(path)
    if found is None:
        return ''   # a file that is not ours to check (runs/..., install/..., share/...)
    if not found:
        return 'no file %s' % path
    if match.group('line'):
        line = int(match.group('line'))
        lengths = [len(p.read_text(encoding='utf-8').splitlines()) for p in found if p.is_file()]
        if not any(1 <= line <= n for n in lengths):
            return '%s has %s lines, not %d' % (path, '/'.join(map(str, lengths)), line)
    if match.group('test'):
        test = match.group('test')
        if not any(test in _defined(_tree(p).body) for p in found if p.suffix == '.py'):
            return '%s defines no %s' % (path, test)
    return ''


def check_tree_path(token):
    """Return what is wrong with a folder or extensionless path under a cited tree, or None."""
    token = token.rstrip('/.:')
    first = token.split('/')[0]
    if '/' not in token or first not in TREES or re.search(r'[<>*{}$]', token):
        return None
    return '' if (ROOT / token).exists() else 'no %s' % token


def _check_attributes(where, node, rest, label):
    """Check ``rest`` (names after a module or class) against the AST ``node`` defines."""
    if not rest:
        return ''
    defined = _defined(node.body)
    if rest[0] not in defined:
        return '%s defines no %s' % (label, rest[0])
    target = defined[rest[0]]
    if len(rest) > 1 and isinstance(target, ast.ClassDef) and not _class_has(target, rest[1]):
        return '%s.%s has no %s' % (label, rest[0], rest[1])
    return ''


def check_dotted(token):
    """Return what is wrong with a dotted reference, '' if nothing; None if it is not ours."""
    if not DOTTED.match(token):
        return None
    parts = token.split('.')
    head = parts[0]
    if head == 'dragon_msgs':
        if len(parts) >= 3 and parts[1] in INTERFACE_KINDS:
            path = interface(parts[2])
            if path is None:
                return 'dragon_msgs has no interface %s' % parts[2]
            return '' if len(parts) == 3 or _interface_has(path, parts[3]) else \
                '%s has no field %s' % (path.name, parts[3])
        return None
    if head in packages():
        folder = packages()[head]
        if len(parts) == 1:
            return ''
        module = folder / (parts[1] + '.py')
        if not module.exists():
            if (folder / parts[1]).is_dir():
                return ''
            return 'package %s has no module %s' % (head, parts[1])
        return _check_attributes(token, _tree(module), parts[2:], '.'.join(parts[:2]))
    if head.startswith('dragon_') and (SRC / head).is_dir():
        return None   # a data package (dragon_msgs) or a folder
    if head.startswith('dragon_'):
        return None if len(parts) < 2 else 'no package %s' % head
    found = modules_named(head)
    if found:
        problems = [_check_attributes(token, _tree(p), parts[1:], head) for p in found]
        return '' if '' in problems else problems[0]
    if head in removed_modules():
        return 'module %s was removed from src/' % head
    if head[:1].isupper():
        path = interface(head)
        if path is not None:
            return '' if _interface_has(path, parts[1]) else \
                '%s has no field %s' % (path.name, parts[1])
        defined = classes().get(head)
        if defined and not any(_class_has(c, parts[1]) for c in defined):
            return 'class %s has no %s' % (head, parts[1])
    return None


def check_test_name(token):
    """Return what is wrong with a bare test name (``test_x``), or None if it is none."""
    if not BARE_TEST.match(token):
        return None
    if token in suite_tests() or modules_named(token):
        return ''   # a test, or a test module named without its .py
    return 'no test %s in the suite' % token


def _tokens(span):
    for token in TOKEN.findall(span):
        token = token.rstrip('.:')
        if token.endswith('()'):
            token = token[:-2]
        yield token


def span_problems(span):
    """Every problem of one code span's references."""
    problems = []
    for token in _tokens(span):
        for check in (check_file, check_tree_path, check_dotted, check_test_name):
            problem = check(token)
            if problem is not None:
                if problem:
                    problems.append('`%s`: %s' % (token, problem))
                break
    return problems


def _slug(heading):
    """
    Return the anchor GitHub gives a heading: lower case, punctuation dropped, spaces '-'.

    Its rendered text: code spans as written, emphasis marks (``*``, ``_`` at a word's edge)
    dropped; an underscore inside a word stays (``## chain_newton`` is ``#chain_newton``).
    """
    parts = re.split(r'(`[^`]*`)', heading.strip().lower())
    text = ''.join(part[1:-1] if part.startswith('`') else
                   re.sub(r'(?<![0-9a-z])_+|_+(?![0-9a-z])', '', part.replace('*', ''))
                   for part in parts)
    text = re.sub(r'[^\w\- ]', '', text)
    return text.replace(' ', '-')


def anchors(path):
    """Return the anchors of a markdown file's headings."""
    fenced, out = False, set()
    for line in path.read_text(encoding='utf-8').splitlines():
        if FENCE.match(line):
            fenced = not fenced
        elif not fenced and line.startswith('#'):
            out.add(_slug(line.lstrip('#')))
    return out


def link_problems(doc, text):
    """Every relative link of ``text`` (in file ``doc``) that reaches no file or heading."""
    problems = []
    for number, line in enumerate(text.splitlines(), 1):
        for match in LINK.finditer(line):
            target = match.group(1)
            if re.match(r'^[a-z]+:', target):
                continue   # http:, https:, mailto:
            file_part, _, anchor = target.partition('#')
            path = (doc.parent / file_part).resolve() if file_part else doc
            if ROOT not in path.parents and path != ROOT:
                continue   # outside the workspace (the paper beside it)
            if not path.exists():
                problems.append('%d: link to %s: no such file' % (number, file_part))
            elif anchor and path.suffix == '.md' and anchor not in anchors(path):
                problems.append('%d: link to %s#%s: no such heading'
                                % (number, file_part, anchor))
    return problems


def doc_problems(doc, text):
    """Every stale reference of one markdown text, as 'line: problem'."""
    problems = ['%d: %s' % (number, problem) for number, span in code_spans(text)
                for problem in span_problems(span)]
    return problems + link_problems(doc, text)


# --- the tests -----------------------------------------------------------------------------------


@pytest.mark.parametrize('doc', DOCS, ids=[str(p.relative_to(ROOT)) for p in DOCS])
def test_every_reference_of_a_doc_exists(doc):
    problems = doc_problems(doc, doc.read_text(encoding='utf-8'))
    assert not problems, '%s cites what is not there:\n  %s' % (
        doc.relative_to(ROOT), '\n  '.join(problems))


def test_stale_references_are_caught():
    """Each kind of bad reference fails; each good one of the same kind passes."""
    doc = ROOT / 'docs' / 'example.md'
    bad = '\n'.join([
        '`src/dragon_kinematics/dragon_kinematics/no_such_module.py`',
        '`dragon_kinematics/inputs.py:100000`',
        '`no_such_file_anywhere.py`',
        '`tests/test_docs_current.py::test_that_is_not_there`',
        '`dragon_kinematics.no_such_module.place`',
        '`dragon_kinematics.chain.no_such_function`',
        '`dragon_kinematics.turnaround_shape.TurnaroundShape.no_such_member`',
        '`inputs.NO_SUCH_QUANTITY`',
        '`dragon_msgs.srv.NoSuchService`',
        '`DragonState.no_such_field`',
        '`test_that_is_not_in_the_suite`',
        '`tests/no_such_folder/`',
        '[gone](no_such_page.md)',
        '[gone](packages.md#no-such-heading)',
        '```python',
        '`dragon_kinematics.not_checked_inside_a_fence`',
        '```',
    ])
    problems = doc_problems(doc, bad)
    assert len(problems) == 14, problems
    assert [int(p.split(':')[0]) for p in problems] == list(range(1, 15)), problems
    good = '\n'.join([
        '`src/dragon_kinematics/dragon_kinematics/chain.py`',
        '`dragon_kinematics/inputs.py:1`, `inputs.py`, `tests/liveness.py`',
        '`tests/test_docs_current.py::test_stale_references_are_caught`',
        '`dragon_kinematics.chain.place_chain`, `dragon_kinematics.interrupt`',
        '`dragon_kinematics.turnaround_shape.TurnaroundShape.radius_ratios`',
        '`inputs.PATH_LENGTH`, `dragon_msgs.srv.CoilInLimit_Event`, `DragonState.segments`',
        '`test_stale_references_are_caught`, `np.median`, `runs/<UTC time>/summary.md`',
        '[fine](packages.md), [fine](../README.md#the-answers)',
    ])
    assert doc_problems(doc, good) == []


def test_a_removed_module_is_named_as_removed():
    """A module git history saw deleted (when there is history) is refused as removed."""
    gone = sorted(removed_modules() - {p.stem for p in SRC.rglob('*.py')})
    if not gone:
        pytest.skip('no history here (or nothing removed): nothing to name')
    assert check_dotted(gone[0] + '.anything') == 'module %s was removed from src/' % gone[0]


def test_packages_md_lists_every_module():
    """docs/packages.md has a section per package listing each of its modules, once."""
    text = (ROOT / 'docs' / 'packages.md').read_text(encoding='utf-8')
    sections = dict(re.findall(r'^## `(dragon_\w+)`\n(.*?)(?=^## |\Z)', text, re.S | re.M))
    problems = []
    for package, folder in packages().items():
        listed = re.findall(r'^- `(\w+)`', sections.get(package, ''), re.M)
        modules = sorted(p.stem for p in folder.glob('*.py') if p.stem != '__init__')
        if sorted(listed) != modules:
            problems.append('%s: listed %s, modules %s' % (package, sorted(listed), modules))
    assert not problems, '\n'.join(problems)
