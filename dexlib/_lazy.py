"""Lazy re-exports for a package's ``__init__`` (a module ``__getattr__``, PEP 562): the package
names its public API, and a name's module is imported on the name's first use, not with the
package."""
from __future__ import annotations

import importlib


def exports(package: str, homes: dict, public: list) -> tuple:
    """The ``__getattr__`` and ``__dir__`` of a package whose names live in its modules.

    Parameters
    ----------
    package : str
        The package's ``__name__``.
    homes : dict
        Name -> the module (relative to the package) that defines it; a name that is its own
        module's name stands for the module.
    public : list of str
        The package's ``__all__``.

    Returns
    -------
    tuple
        ``(__getattr__, __dir__)`` for the package's namespace.
    """
    def __getattr__(name: str):
        if name not in homes:
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        module = importlib.import_module(f".{homes[name]}", package)
        return module if homes[name] == name else getattr(module, name)

    def __dir__():
        return sorted(set(public) | set(homes))
    return __getattr__, __dir__
