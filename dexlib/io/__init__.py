"""Files: atomic writes (:mod:`.atomic`) and the package's artifacts (:mod:`.artifacts`).

:mod:`.atomic` needs only the standard library, and :mod:`dexlib.robust` writes through it, so
importing this package must not import :mod:`.artifacts` (pandas, and :mod:`dexlib.paths`,
whose platformdirs only the ``sim`` extra installs): the names of :mod:`.artifacts` are
re-exported lazily, imported on first use (a module ``__getattr__``, PEP 562).
"""
from dexlib._lazy import exports

from . import atomic
from .atomic import atomic_write

_LAZY, __getattr__, _ = exports(__name__, {"artifacts": ["save_data", "recompute_requested", "must_compute",
                                                        "stored_table", "load_run", "retuned_gains"]})
__all__ = ["atomic", "atomic_write", *_LAZY]


def __dir__():
    return sorted(__all__)
