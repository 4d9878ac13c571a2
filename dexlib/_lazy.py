"""Lazy re-exports for a package's ``__init__`` (a module ``__getattr__``, PEP 562): the package
names its public API, and a name's module is imported on the name's first use, not with the
package."""
from __future__ import annotations

import importlib


def exports(package: str, names: dict) -> tuple:
    """The ``__all__``, ``__getattr__`` and ``__dir__`` of a package whose names live in its
    modules.

    Parameters
    ----------
    package : str
        The package's ``__name__``.
    names : dict
        Module (relative to the package) -> the public names it defines; each module is public
        too, under its own name.

    Returns
    -------
    tuple
        ``(__all__, __getattr__, __dir__)`` for the package's namespace: the modules, then
        their names, in the order given.
    """
    homes = {**{m: m for m in names}, **{n: m for m, ns in names.items() for n in ns}}
    public = list(homes)

    def __getattr__(name: str):
        if name not in homes:
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        module = importlib.import_module(f".{homes[name]}", package)
        return module if homes[name] == name else getattr(module, name)

    def __dir__():
        return sorted(public)
    return public, __getattr__, __dir__
