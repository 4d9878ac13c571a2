"""Files: atomic writes (:mod:`.atomic`) and the package's artifacts (:mod:`.artifacts`).

:mod:`.atomic` needs only the standard library, and :mod:`dexlib.robust` writes through it, so
importing this package must not import :mod:`.artifacts` (pandas, and :mod:`dexlib.paths`,
whose platformdirs only the ``sim`` extra installs): the names of :mod:`.artifacts` are
re-exported lazily, imported on first use (a module ``__getattr__``, PEP 562).
"""
from dexlib._lazy import exports

from . import atomic
from .atomic import atomic_write

__all__ = ["atomic", "artifacts", "atomic_write", "save_data", "recompute_requested", "must_compute",
           "stored_table", "load_run", "retuned_gains"]

# what is imported from .artifacts on first use
_ARTIFACTS = ("save_data", "recompute_requested", "must_compute", "stored_table", "load_run", "retuned_gains")
__getattr__, __dir__ = exports(__name__, {"artifacts": "artifacts", **dict.fromkeys(_ARTIFACTS, "artifacts")}, __all__)
