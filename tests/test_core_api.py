"""
The cores' public API: every public module shows an example, every entry point its contract.

A core module is public unless its name starts with ``_`` or it is node side (``*_node``, the
node; ``*_messages``, its ROS message glue: both import rclpy or the interfaces). A public
module's ``__all__`` is its API: what other packages, the nodes, the report, tests/ and users
import (helpers only sibling modules use stay importable but out of it). Each public module
must show at least one doctest example (in its docstring or on anything it defines), and each
function and class its ``__all__`` lists (re-exports too: ``chain.ChainError``) must carry a
numpydoc docstring: ``Parameters`` naming every parameter of its signature (when it takes
any), ``Returns`` (``Yields`` for a generator) when a function returns a value, and ``Raises``
when its own body raises. Every doctest of every core module, private ones too, is collected
as a test of its own and must pass; their printed values are facts checked independently (a
closed form in the example, or the test named next to it).
"""

import ast
import doctest
import importlib
import inspect
import pkgutil
import textwrap

import pytest

CORES = ('dragon_kinematics', 'dragon_collision', 'dragon_planner')
NODE_SIDE_SUFFIXES = ('_node', '_messages')
# The entry points that must show an example (issue #15).
ENTRY_POINTS = (('dragon_kinematics.chain', 'place_chain'),
                ('dragon_collision.frame_check', 'check_frame'),
                ('dragon_collision.contact_search', 'earliest_contact'),
                ('dragon_planner.pitch_search', 'search_pitch'),
                ('dragon_planner.turnaround_search', 'plan_turnaround'),
                ('dragon_planner.head_speed', 'max_head_speed'))


def _core_modules():
    names = []
    for core in CORES:
        names.append(core)
        for info in pkgutil.iter_modules(importlib.import_module(core).__path__):
            if not info.name.endswith(NODE_SIDE_SUFFIXES):
                names.append(core + '.' + info.name)
    return names


def _public_modules():
    """Return the core modules a user imports: not a package's private (``_``) modules."""
    return [name for name in _core_modules()
            if '.' in name and not name.rsplit('.', 1)[-1].startswith('_')]


def examples_of(value, name):
    """Return how many doctest examples doctest finds on ``value`` (a class: with its methods)."""
    return sum(len(test.examples) for test in doctest.DocTestFinder().find(value, name))


def sections(doc):
    """Return {numpydoc section title: [its lines]} of a docstring (a title underlined by -)."""
    lines = inspect.cleandoc(doc or '').splitlines()
    found, current = {}, None
    for i, line in enumerate(lines):
        below = lines[i + 1] if i + 1 < len(lines) else ''
        if line.strip() and below.strip() and set(below.strip()) == {'-'} \
                and len(below.strip()) == len(line.strip()):
            current = found.setdefault(line.strip(), [])
        elif current is not None and not (set(line.strip()) == {'-'}):
            current.append(line)
    return found


def documented_names(lines):
    """Return the names a Parameters section documents: 'a, b : float' names a and b."""
    names = set()
    for line in lines:
        if line and not line[0].isspace():
            head = line.split(' : ')[0].strip()
            names.update(part.strip().lstrip('*') for part in head.split(','))
    return names


def _body(function):
    """Return the AST nodes of ``function``'s own body (not of functions defined in it)."""
    try:
        source = textwrap.dedent(inspect.getsource(inspect.unwrap(function)))
    except (OSError, TypeError):        # generated (a dataclass's __init__): no source
        return []
    tree = ast.parse(source).body[0]
    todo, nodes = list(tree.body), []
    while todo:
        node = todo.pop()
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.Lambda, ast.ClassDef)):
            continue
        nodes.append(node)
        todo.extend(ast.iter_child_nodes(node))
    return nodes


def _parameters(value):
    try:
        signature = inspect.signature(value)
    except (TypeError, ValueError):     # a built-in's, e.g. an exception's inherited __init__
        return []
    return [name for name, p in signature.parameters.items()
            if name not in ('self', 'cls') and not name.startswith('_')
            and not (p.kind in (p.VAR_POSITIONAL, p.VAR_KEYWORD) and inspect.isclass(value))]


def numpydoc_problems(value):
    """Return what ``value``'s docstring lacks of its numpydoc contract (module docstring)."""
    found = sections(value.__doc__)
    problems = []
    wanted = _parameters(value)
    if wanted:
        listed = documented_names(found.get('Parameters', ()))
        if 'Parameters' not in found:
            problems.append('no Parameters section')
        problems += ['parameter %s not in Parameters' % name for name in wanted
                     if name not in listed]
    if inspect.isclass(value):
        bodies = [_body(getattr(value, hook)) for hook in ('__init__', '__post_init__')
                  if hook in vars(value)]
        nodes = [node for body in bodies for node in body]
    else:
        nodes = _body(value)
        yields = any(isinstance(node, (ast.Yield, ast.YieldFrom)) for node in nodes)
        returns = any(isinstance(node, ast.Return) and node.value is not None
                      and not (isinstance(node.value, ast.Constant) and node.value.value is None)
                      for node in nodes)
        if yields and 'Yields' not in found:
            problems.append('no Yields section')
        elif returns and not yields and 'Returns' not in found:
            problems.append('no Returns section')
    if any(isinstance(node, ast.Raise) for node in nodes) and 'Raises' not in found:
        problems.append('no Raises section')
    return problems


def _entry_points():
    """Return (module, name) of every function and class a public module's ``__all__`` lists."""
    points = []
    for name in _public_modules():
        module = importlib.import_module(name)
        points += [(name, attr) for attr in getattr(module, '__all__', ())
                   if inspect.isfunction(getattr(module, attr, None))
                   or inspect.isclass(getattr(module, attr, None))]
    return points


def _doctests():
    """Return (module, doctest name) of every doctest with examples in the core modules."""
    found = []
    for name in _core_modules():
        module = importlib.import_module(name)
        found += [(name, test.name) for test in doctest.DocTestFinder().find(module)
                  if test.examples]
    return found


@pytest.mark.parametrize('name', _public_modules())
def test_a_public_module_has_an_all_that_resolves(name):
    module = importlib.import_module(name)
    assert hasattr(module, '__all__'), '%s has no __all__ (its public API)' % name
    missing = [attr for attr in module.__all__ if not hasattr(module, attr)]
    assert missing == [], '%s.__all__ lists names it does not have: %s' % (name, missing)


@pytest.mark.parametrize('name', _public_modules())
def test_every_public_module_shows_an_example(name):
    assert examples_of(importlib.import_module(name), name) > 0, (
        '%s has no doctest example' % name)


@pytest.mark.parametrize('module_name,name', _entry_points())
def test_every_entry_point_has_numpydoc_sections(module_name, name):
    value = getattr(importlib.import_module(module_name), name)
    problems = numpydoc_problems(value)
    assert not problems, '%s.%s (defined in %s): %s' % (
        module_name, name, value.__module__, '; '.join(problems))


def test_the_example_count_sees_a_missing_example():
    def documented():
        """
        Return one.

        >>> documented()
        1
        """
        return 1

    def undocumented():
        """Return two (no example)."""
        return 2

    class Result:
        """A result (no example in the class docstring)."""

        def value(self):
            """
            Return three.

            >>> Result().value()
            3
            """
            return 3

    assert examples_of(documented, 'documented') == 1
    assert examples_of(undocumented, 'undocumented') == 0
    assert examples_of(Result, 'Result') == 1


def test_the_numpydoc_check_sees_what_is_missing():
    def complete(a, b=2):
        """
        Return a + b; ValueError for a negative a.

        Parameters
        ----------
        a, b : float
            The terms.

        Returns
        -------
        float

        Raises
        ------
        ValueError
            For a < 0.
        """
        if a < 0:
            raise ValueError('a < 0')
        return a + b

    def prose(a, b):
        """Return a + b, in words only."""
        if a < 0:
            raise ValueError('a < 0')
        return a + b

    def one_short(a, b):
        """
        Do nothing with a and b.

        Parameters
        ----------
        a : float
            The first.
        """

    def counted(n):
        """
        Yield 0 ... n - 1.

        Parameters
        ----------
        n : int
            How many.
        """
        yield from range(n)

    class Box:
        """
        A box of ``size`` (m), no Parameters section.

        Raises
        ------
        ValueError
            For a size <= 0.
        """

        def __init__(self, size):
            if size <= 0:
                raise ValueError('size must be > 0')
            self.size = size

    assert numpydoc_problems(complete) == []
    assert numpydoc_problems(prose) == ['no Parameters section', 'parameter a not in Parameters',
                                        'parameter b not in Parameters', 'no Returns section',
                                        'no Raises section']
    assert numpydoc_problems(one_short) == ['parameter b not in Parameters']
    assert numpydoc_problems(counted) == ['no Yields section']
    assert numpydoc_problems(Box) == ['no Parameters section', 'parameter size not in Parameters']


@pytest.mark.parametrize('module_name,test_name', _doctests())
def test_doctest_passes(module_name, test_name):
    module = importlib.import_module(module_name)
    test, = [t for t in doctest.DocTestFinder().find(module) if t.name == test_name]
    report = []
    runner = doctest.DocTestRunner(optionflags=doctest.NORMALIZE_WHITESPACE)
    result = runner.run(test, out=report.append)
    assert result.failed == 0, ''.join(report)
    assert result.attempted == len(test.examples) > 0


def test_the_doctests_of_every_public_module_are_collected():
    collected = {module for module, _ in _doctests()}
    assert set(_public_modules()) <= collected


@pytest.mark.parametrize('module_name,function', ENTRY_POINTS)
def test_entry_points_have_examples_and_numpydoc_sections(module_name, function):
    target = getattr(importlib.import_module(module_name), function)
    tests = doctest.DocTestFinder().find(target, function)
    assert tests and tests[0].examples, '%s.%s has no example' % (module_name, function)
    for section in ('Parameters', 'Returns', 'Raises', 'Examples'):
        assert '\n    %s\n    %s\n' % (section, '-' * len(section)) in target.__doc__, section


@pytest.mark.parametrize('core', CORES)
def test_a_package_root_exports_nothing(core):
    """The API is each module's ``__all__``: the package root imports none of its modules."""
    package = importlib.import_module(core)
    assert not hasattr(package, '__all__') and not hasattr(package, '__getattr__')
