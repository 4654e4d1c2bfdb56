"""
The cores' public API: ``__all__`` resolves, each entry point shows an example, all doctests pass.

The public entry points of a core are the functions and classes its package's ``__all__`` lists
(``from dragon_kinematics import place_chain``): each must carry at least one doctest example
(for a class, in its own docstring or a method's), so no public name is documented without one.
The examples are part of the documentation; running them here keeps them true. Their printed
values are facts checked independently (a closed form in the example, or the test named next
to it). The node side (``*_node``, ``*_messages``) is not a core and has no doctests here.
"""

import doctest
import importlib
import inspect
import pkgutil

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
    return [name for name in _core_modules() if not name.rsplit('.', 1)[-1].startswith('_')]


def examples_of(value, name):
    """Return how many doctest examples doctest finds on ``value`` (a class: with its methods)."""
    return sum(len(test.examples) for test in doctest.DocTestFinder().find(value, name))


def _entry_points():
    """Return every function and class a core module lists in ``__all__`` (the public API)."""
    points = []
    for name in _public_modules():
        module = importlib.import_module(name)
        points += [(name, attr) for attr in getattr(module, '__all__', ())
                   if (inspect.isfunction(getattr(module, attr))
                       or inspect.isclass(getattr(module, attr)))
                   and getattr(module, attr).__module__ == name]
    return points


@pytest.mark.parametrize('core,name', _entry_points())
def test_every_public_entry_point_shows_an_example(core, name):
    value = getattr(importlib.import_module(core), name)
    assert examples_of(value, name) > 0, '%s.%s (%s) has no doctest example' % (
        core, name, value.__module__)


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


@pytest.mark.parametrize('name', _core_modules())
def test_doctests_pass(name):
    module = importlib.import_module(name)
    result = doctest.testmod(module, optionflags=doctest.NORMALIZE_WHITESPACE)
    assert result.failed == 0, '%d of %d examples failed in %s' % (
        result.failed, result.attempted, name)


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
