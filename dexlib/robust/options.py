"""Options records: the settings of an entry point as one typed record, overridable by keyword.

An entry point with more settings than data takes them as a frozen dataclass, in the manner of
MATLAB's ``robOptions`` / ``musynOptions``, and also accepts any of its fields as a keyword,
so that ``robstab(M, blk, tol=1e-3)`` and ``robstab(M, blk, options=RobstabOptions(tol=1e-3))`` are
the same call.  A keyword that is not a field fails by name, as a misspelt keyword argument
does.
"""
from __future__ import annotations

import dataclasses
from typing import TypeVar

T = TypeVar("T")


def resolve_options(cls: type[T], options: T | None, overrides: dict, caller: str) -> T:
    """``options`` (``cls()`` when None) with the fields named in ``overrides`` replaced.

    Parameters
    ----------
    cls : type
        The options dataclass of ``caller``.
    options : cls or None
        The record passed in; None for the defaults.
    overrides : dict
        Field name to value, from the caller's keyword arguments.
    caller : str
        The entry point's name, for the error messages.

    Returns
    -------
    cls
        A new record, or ``options`` itself when there is nothing to override; the record's
        own checks (``__post_init__``) run on the result.

    Raises
    ------
    TypeError
        If ``options`` is not a ``cls``, or a keyword is not one of its fields.

    Examples
    --------
    >>> @dataclasses.dataclass(frozen=True)
    ... class Opts:
    ...     tol: float = 0.01
    ...     seed: int = 0
    >>> resolve_options(Opts, None, {"tol": 1e-3}, "f")
    Opts(tol=0.001, seed=0)
    >>> resolve_options(Opts, Opts(seed=2), {}, "f")
    Opts(tol=0.01, seed=2)
    >>> resolve_options(Opts, None, {"tool": 1e-3}, "f")
    Traceback (most recent call last):
    ...
    TypeError: f() got an unexpected keyword argument 'tool' (the settings of Opts are: tol, seed)
    """
    if options is None:
        options = cls()
    elif not isinstance(options, cls):
        raise TypeError(f"{caller}: options must be a {cls.__name__}, got {type(options).__name__}")
    names = [f.name for f in dataclasses.fields(cls)]
    unknown = [k for k in overrides if k not in names]
    if unknown:
        what = (f"an unexpected keyword argument {unknown[0]!r}" if len(unknown) == 1 else
                f"unexpected keyword arguments {', '.join(map(repr, unknown))}")
        raise TypeError(f"{caller}() got {what} (the settings of {cls.__name__} are: {', '.join(names)})")
    return dataclasses.replace(options, **overrides) if overrides else options
