"""mussv's and hinfsyn's settings records: a keyword is the field of the same name, a record and
its keywords give the same result, a misspelt keyword fails by name; upper_lmi's bracket is
(lower end, upper end)."""
import control as ct
import numpy as np
import pytest
from same_result import assert_same

from dexlib.robust import blocks as bl
from dexlib.robust import hinfsyn, mussv
from dexlib.robust.hinf import HinfsynOptions
from dexlib.robust.mu import MussvOptions, upper_lmi

M = np.array([[0.5, 0.2j], [0.1, 0.25]])
BLK = [[1, 0], [1, 0]]


def _plant():
    """x' = -x + w + u, z = [x; 0.1 u], y = x + w (a standard two-block problem)."""
    return ct.ss([[-1.0]], [[1.0, 1.0]], [[1.0], [0.0], [1.0]], [[0.0, 0.0], [0.0, 0.1], [1.0, 0.0]])


def test_mussv_keyword_and_record_agree():
    assert_same(mussv(M, BLK, seed=3, refine=False), mussv(M, BLK, options=MussvOptions(seed=3, refine=False)))
    sys = ct.tf([2.0], [1.0, 1.0])
    assert_same(mussv(sys, [[-1, 0]], [0.0, 1.0], lower="peak"),
             mussv(sys, [[-1, 0]], [0.0, 1.0], options=MussvOptions(lower="peak")))


def test_mussv_keyword_overrides_the_record():
    assert_same(mussv(M, BLK, options=MussvOptions(seed=5, lower=True), lower=False), mussv(M, BLK, seed=5, lower=False))
    assert mussv(M, BLK, options=MussvOptions(lower=True), lower=False).peak_lower == 0.0


def test_mussv_misspelt_keyword_fails_by_name():
    with pytest.raises(TypeError, match=r"mussv\(\) got an unexpected keyword argument 'lowr'"):
        mussv(M, BLK, lowr=False)


def test_mussv_old_positional_setting_fails():
    """A setting passed positionally after omega (the old signature) is refused, and a record
    of another type by keyword too."""
    with pytest.raises(TypeError, match="positional argument"):
        mussv(M, BLK, None, False)
    with pytest.raises(TypeError, match="mussv: options must be a MussvOptions, got bool"):
        mussv(M, BLK, options=False)


def test_hinfsyn_keyword_and_record_agree():
    a = hinfsyn(_plant(), 1, 1, gtol=1e-4, verify=False)
    b = hinfsyn(_plant(), 1, 1, options=HinfsynOptions(gtol=1e-4, verify=False))
    assert_same(a, b)


def test_hinfsyn_misspelt_keyword_fails_by_name():
    with pytest.raises(TypeError, match=r"hinfsyn\(\) got an unexpected keyword argument 'gamma_tri'"):
        hinfsyn(_plant(), 1, 1, gamma_tri=1.0)
    with pytest.raises(TypeError, match="positional argument"):
        hinfsyn(_plant(), 1, 1, 5.0)                   # the old gamma0, by position
    with pytest.raises(TypeError, match="hinfsyn: options must be a HinfsynOptions, got float"):
        hinfsyn(_plant(), 1, 1, options=5.0)


def test_hinfsyn_record_validation_is_the_function_s():
    """A record's gamma0 is checked where the keyword's is, with the same message."""
    with pytest.raises(ValueError, match="hinfsyn: gamma0 must be a positive number or None, got -1.0"):
        hinfsyn(_plant(), 1, 1, options=HinfsynOptions(gamma0=-1.0))


def test_upper_lmi_bracket_is_lower_then_upper():
    """A bracket already narrower than rtol returns its upper end with no bisection step: 0.5,
    not 0.4999, so the first entry is the lower end."""
    blocks = bl.parse_blk(BLK)
    assert upper_lmi(0.5 * np.eye(2), blocks, (0.4999, 0.5)) == 0.5


def test_upper_lmi_refuses_a_bracket_that_is_not_a_pair():
    with pytest.raises(TypeError, match=r"upper_lmi: bracket must be a pair \(beta_lo, beta_hi\), got 1.0"):
        upper_lmi(np.eye(2), bl.parse_blk([[1, 1], [1, 1]]), 1.0)
