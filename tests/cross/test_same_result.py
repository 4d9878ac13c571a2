"""The exact comparison the options tests rest on fails where the results differ (a test of
the test helper)."""
import control as ct
import numpy as np
import pandas as pd
import pytest
from same_result import assert_same

from dexlib.robust import RobstabResult


def _result(**kw):
    base = dict(lower=0.5, upper=0.5, critical_frequency=np.nan, delta=np.eye(1), mu=None, seconds=1.0)
    return RobstabResult(**{**base, **kw})


def test_equal_results_pass_and_wall_time_is_ignored():
    assert_same(_result(), _result(seconds=9.0))
    assert_same([ct.ss(ct.tf([1.0], [1.0, 1.0])), pd.DataFrame({"a": [1.0]})],
                [ct.ss(ct.tf([1.0], [1.0, 1.0])), pd.DataFrame({"a": [1.0]})])


@pytest.mark.parametrize("a, b, where", [
    (_result(), _result(upper=0.5 + 1e-16 * 4), "result.upper"),
    (_result(), _result(delta=np.eye(1) * -1), "result.delta"),
    (ct.ss(-1.0, 1.0, 1.0, 0.0), ct.ss(-1.0, 1.0, 1.0, 1e-300), "result.D"),
    (pd.DataFrame({"a": [1.0]}), pd.DataFrame({"a": [1.0 + 2e-16]}), "result"),
    ([1, 2], [1, 2, 3], "lengths"),
])
def test_any_difference_fails_and_names_its_place(a, b, where):
    with pytest.raises(AssertionError, match=where.replace(".", r"\.").replace("[", r"\[")):
        assert_same(a, b)
