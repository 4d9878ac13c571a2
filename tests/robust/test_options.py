"""The options records: a keyword is a field override, a misspelt one fails by name."""
import dataclasses

import pytest

from dexlib.robust import resolve_options


@dataclasses.dataclass(frozen=True)
class _Opts:
    tol: float = 0.01
    seed: int = 0

    def __post_init__(self):
        if self.tol < 0:
            raise ValueError(f"tol must be non-negative, got {self.tol}")


def test_overrides_replace_only_the_named_fields():
    base = _Opts(seed=3)
    got = resolve_options(_Opts, base, {"tol": 1e-4}, "f")
    assert got == _Opts(tol=1e-4, seed=3) and base == _Opts(seed=3)


def test_no_overrides_gives_the_record_itself_or_the_defaults():
    base = _Opts(seed=3)
    assert resolve_options(_Opts, base, {}, "f") is base
    assert resolve_options(_Opts, None, {}, "f") == _Opts()


def test_a_misspelt_keyword_fails_by_name_and_lists_the_fields():
    with pytest.raises(TypeError, match=r"f\(\) got an unexpected keyword argument 'sed'.*tol, seed"):
        resolve_options(_Opts, None, {"sed": 1}, "f")


def test_every_unknown_keyword_is_named():
    with pytest.raises(TypeError, match=r"f\(\) got unexpected keyword arguments 'sed', 'tool' \(the settings"):
        resolve_options(_Opts, None, {"sed": 1, "tool": 2, "tol": 3}, "f")


def test_options_of_another_type_fail():
    with pytest.raises(TypeError, match="options must be a _Opts, got dict"):
        resolve_options(_Opts, {"tol": 1.0}, {}, "f")


def test_the_records_own_checks_run_on_the_result():
    with pytest.raises(ValueError, match="tol must be non-negative"):
        resolve_options(_Opts, None, {"tol": -1.0}, "f")
