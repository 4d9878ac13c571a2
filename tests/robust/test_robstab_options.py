"""The settings of robstab, certified_upper, margin_lower and certify_local: a keyword and the
equivalent options record are the same call, and a misspelt keyword fails by name."""
import dataclasses
import importlib

import control as ct
import numpy as np
import pytest
from same_result import assert_same

from dexlib.robust import blocks as bl
from dexlib.robust import hurwitz, mu, robstab
from dexlib.robust.certify import CertifiedUpperOptions, certified_upper
from dexlib.robust.hurwitz import CertifyLocalOptions, MarginLowerOptions
from dexlib.robust.robstab import RobstabOptions

#: the module (the package's ``robstab`` is the function)
robstab_mod = importlib.import_module("dexlib.robust.robstab")

#: 1 - d 2 / (s + 1) = 0 puts the pole at -1 + 2 d: the margin is 0.5.
M1, BLK1 = ct.tf([2.0], [1.0, 1.0]), [[-1, 0]]


def test_robstab_keyword_and_record_are_the_same_call():
    a = robstab(M1, BLK1, tol=1e-3, directions=5)
    b = robstab(M1, BLK1, options=RobstabOptions(tol=1e-3, directions=5))
    c = robstab(M1, BLK1, options=RobstabOptions(directions=5), tol=1e-3)
    assert_same(a, b)
    assert_same(a, c)
    assert a.certified and a.lower <= 0.5 <= a.upper


def test_robstab_passes_mussvs_settings_to_its_grid(monkeypatch):
    """refine, peak_search, pointwise and lower reach the grid's mussv as given, and lower
    defaults to "peak" for a real structure; the result is the one of the keyword call."""
    seen = []
    real_mussv = robstab_mod.mussv

    def spy(*a, **kw):
        seen.append({k: kw[k] for k in ("refine", "peak_search", "pointwise", "lower")})
        return real_mussv(*a, **kw)
    monkeypatch.setattr(robstab_mod, "mussv", spy)
    a = robstab(M1, BLK1, certify=False, refine=False)
    b = robstab(M1, BLK1, options=RobstabOptions(certify=False, refine=False))
    robstab(M1, BLK1, certify=False, lower=True, pointwise=True)
    assert_same(a, b)
    assert seen == [dict(refine=False, peak_search=True, pointwise=False, lower="peak")] * 2 + [
        dict(refine=True, peak_search=True, pointwise=True, lower=True)]


def test_robstab_misspelt_keyword_fails_by_name():
    with pytest.raises(TypeError, match=r"robstab\(\) got an unexpected keyword argument 'tool'"):
        robstab(M1, BLK1, tool=1e-3)
    with pytest.raises(TypeError, match="positional argument"):
        robstab(M1, BLK1, np.logspace(-1, 1, 5))       # a grid goes by keyword: omega=...
    with pytest.raises(TypeError, match="options must be a RobstabOptions, got ndarray"):
        robstab(M1, BLK1, options=np.logspace(-1, 1, 5))


def test_robstabs_grid_settings_are_mussvs():
    """The grid settings robstab takes are mussv's settings, with mussv's defaults (lower
    aside, which robstab chooses by the structure)."""
    mine = {f.name: f.default for f in dataclasses.fields(RobstabOptions)}
    theirs = {f.name: f.default for f in dataclasses.fields(mu.MussvOptions)}
    for name in ("refine", "peak_search", "pointwise"):
        assert mine[name] == theirs[name], name
    assert "lower" in theirs and mine["lower"] is None


def test_certified_upper_keyword_and_record_are_the_same_call():
    a = certified_upper(M1, BLK1, beta0=1.0, max_intervals=3, slack=0.05)
    b = certified_upper(M1, BLK1, beta0=1.0, options=CertifiedUpperOptions(max_intervals=3, slack=0.05))
    assert_same(a, b)
    with pytest.raises(TypeError, match="unexpected keyword argument 'max_interval'"):
        certified_upper(M1, BLK1, beta=2.05, max_interval=3)


def _guardian_case():
    M = ct.ss(M1)
    blocks = bl.parse_blk(BLK1)
    return M, blocks, np.sign(hurwitz.guardians(M, blocks, np.zeros(1)))


def test_margin_lower_keyword_and_record_are_the_same_call():
    M, blocks, _ = _guardian_case()
    a = hurwitz.margin_lower(M, blocks, (0.0, 1.0), tol=1e-3, max_fits=0)
    b = hurwitz.margin_lower(M, blocks, (0.0, 1.0), options=MarginLowerOptions(tol=1e-3, max_fits=0))
    assert_same(a, b)
    assert a.lower <= 0.5 <= a.witness_norm
    with pytest.raises(TypeError, match="unexpected keyword argument 'max_box'"):
        hurwitz.margin_lower(M, blocks, (0.0, 1.0), max_box=10)


def test_certify_local_keyword_and_record_are_the_same_call():
    M, blocks, signs = _guardian_case()
    box = (np.full(1, -0.45), np.full(1, 0.45))
    a = hurwitz.certify_local(M, blocks, box, signs, max_boxes=50)
    b = hurwitz.certify_local(M, blocks, box, signs, options=CertifyLocalOptions(max_boxes=50))
    assert_same(a, b)
    assert a.proved
    with pytest.raises(TypeError, match="unexpected keyword argument 'max_fit'"):
        hurwitz.certify_local(M, blocks, box, signs, max_fit=1)
