"""Files: atomic writes (:mod:`.atomic`) and the package's artifacts (:mod:`.artifacts`).

:mod:`.atomic` needs only the standard library, and :mod:`dexlib.robust` writes through it, so
importing this package must not import :mod:`.artifacts` (pandas, and :mod:`dexlib.paths`,
whose platformdirs only the ``sim`` extra installs): the names of :mod:`.artifacts` are
re-exported lazily, imported on first use (a module ``__getattr__``, PEP 562).
"""
import importlib

from . import atomic
from .atomic import atomic_write

__all__ = ["atomic", "artifacts", "atomic_write", "save_data", "recompute_requested", "stored_table",
           "load_run", "retuned_gains"]

# what __getattr__ takes from .artifacts on first use
_ARTIFACTS = {"save_data", "recompute_requested", "stored_table", "load_run", "retuned_gains"}


def __getattr__(name: str):
    if name == "artifacts" or name in _ARTIFACTS:
        artifacts = importlib.import_module(".artifacts", __name__)
        return artifacts if name == "artifacts" else getattr(artifacts, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__():
    return sorted(set(globals()) | set(__all__))
