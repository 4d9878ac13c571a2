"""One exact comparison of two results (a record, a system, a table, arrays, nested), for the
tests that two ways of making the same call give the same answer bit for bit."""
import dataclasses

import control as ct
import numpy as np
import pandas as pd

#: Fields that hold wall time, not a result.
WALL_TIME = {"seconds"}


def assert_same(a, b, path: str = "result") -> None:
    """Assert ``a`` and ``b`` equal bit for bit (NaN equal to NaN), field by field for
    dataclasses, matrix by matrix for state-space systems; the failure names the path."""
    if dataclasses.is_dataclass(a) and not isinstance(a, type):
        assert type(a) is type(b), f"{path}: {type(a).__name__} vs {type(b).__name__}"
        for f in dataclasses.fields(a):
            if f.name not in WALL_TIME:
                assert_same(getattr(a, f.name), getattr(b, f.name), f"{path}.{f.name}")
    elif isinstance(a, ct.StateSpace):
        for m in "ABCD":
            assert np.array_equal(getattr(a, m), getattr(b, m)), f"{path}.{m}"
    elif isinstance(a, ct.TransferFunction):
        assert_same(ct.ss(a), ct.ss(b), path)
    elif isinstance(a, pd.DataFrame):
        assert a.equals(b), path
    elif isinstance(a, (list, tuple)):
        assert len(a) == len(b), f"{path}: lengths {len(a)} vs {len(b)}"
        for i, (x, y) in enumerate(zip(a, b)):
            assert_same(x, y, f"{path}[{i}]")
    elif isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        assert np.array_equal(a, b, equal_nan=True), path
    else:
        assert a == b or (a != a and b != b), f"{path}: {a!r} vs {b!r}"
