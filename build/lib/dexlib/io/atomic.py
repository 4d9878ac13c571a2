"""Atomic file writes: the one helper every writer of the package uses.

A write that is killed half-way must leave the old file intact, never a truncated one: the
file is written under a temporary name in the same folder (same file system), flushed to
disk, and only then renamed over the target, which POSIX makes atomic.
"""
from __future__ import annotations

import os
import tempfile
from pathlib import Path
from typing import Callable


def atomic_write(path: str | Path, write: Callable[[Path], object]) -> Path:
    """Write ``path`` through ``write(tmp)``, then rename ``tmp`` onto ``path``.

    Parameters
    ----------
    path : str or Path
        The target.  Its folder is created if needed.
    write : callable
        Writes the whole file to the path it is given (which has the target's suffix, so
        that writers choosing a format by suffix -- matplotlib, imageio, numpy -- choose the
        same one).

    Returns
    -------
    Path
        ``path``.

    Raises
    ------
    Exception
        Whatever ``write`` raises; the target is then untouched and the temporary removed.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> p = pathlib.Path(tempfile.mkdtemp()) / "a.txt"
    >>> _ = atomic_write(p, lambda t: t.write_text("hello"))
    >>> p.read_text()
    'hello'
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, name = tempfile.mkstemp(dir=path.parent, prefix=f".{path.stem}.", suffix=f".tmp{path.suffix}")
    os.close(fd)
    tmp = Path(name)
    tmp.unlink()        # the name is ours; the writer creates the file (or fails to)
    try:
        write(tmp)
        if not tmp.exists():
            raise FileNotFoundError(f"the writer of {path.name} wrote nothing to {tmp.name} (a writer "
                                    f"that adds its own suffix needs a target with that suffix)")
        with open(tmp, "rb+") as f:
            os.fsync(f.fileno())
        # the permissions an ordinary open() would have given, or the old file's
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, path.stat().st_mode & 0o7777 if path.exists() else 0o666 & ~umask)
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    try:   # make the rename itself durable
        dfd = os.open(path.parent, os.O_RDONLY)
        try:
            os.fsync(dfd)
        finally:
            os.close(dfd)
    except OSError:  # pragma: no cover - some file systems do not fsync folders
        pass
    return path
