"""
Lazy re-exports for the core packages' ``__init__`` (PEP 562), written once for all three.

A package lists its public API as {name: module}; ``from package import name`` then imports
that one module on first use, so importing the package (or one of its modules, which imports
the package first) does not pay for all the others (scipy, table writers...).
"""

import importlib
import sys

__all__ = ['lazy_exports']


def lazy_exports(package, exports):
    """
    Return (``__all__``, ``__getattr__``, ``__dir__``) for ``package`` re-exporting ``exports``.

    package: the package's ``__name__``; exports: {public name: module name in the package}.
    """
    def __getattr__(name):  # noqa: N807 - the module-level hook of PEP 562
        module = exports.get(name)
        if module is None:
            raise AttributeError(f'module {package!r} has no attribute {name!r}')
        value = getattr(importlib.import_module('.' + module, package), name)
        setattr(sys.modules[package], name, value)
        return value

    def __dir__():  # noqa: N807 - the module-level hook of PEP 562
        return sorted(set(vars(sys.modules[package])) | set(exports))
    return sorted(exports), __getattr__, __dir__
