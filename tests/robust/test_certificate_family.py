"""A certificate must never claim stability where there is none.

The family of :class:`dexlib.robust.examples.Sliver`: a thin sliver of instability
inside a face of the box, at a lightly damped resonance (curvature 1e2..1e4, apex anywhere
inside the face, damping 1e-4..1e-2, with and without a decoy block).  The branch and bound
of ``robstab`` proves sub-boxes stable one by one, each by a frequency cover of the
recentred loop; the boxes here are the hard ones it meets near the apex: a stable centre a
hair's breadth from the instability, so the recentred loop is lightly damped to 1e-4..1e-8.
The truth is exact (Hurwitz conditions, :meth:`Sliver.box_stable`), confirmed by
eigenvalues."""
import numpy as np
import pytest

from dexlib.robust import blocks as bl
from dexlib.robust import robstab, spectral_abscissa
from dexlib.robust.certify import certified_upper
from dexlib.robust.examples import Sliver
from dexlib.robust.robstab import recentre

N_MEMBERS = 200


def _member(rng):
    c = 10 ** rng.uniform(2, 4)
    t0 = rng.uniform(-0.9, 0.9)
    zeta = 10 ** rng.uniform(-4, -2)
    decoy = bool(rng.integers(2))
    sliver = Sliver(c=c, t0=t0, zeta=zeta, decoy=decoy)
    M, blk = sliver.loop()
    e1 = 10 ** rng.uniform(-4, -1.5)                  # the centre's distance to the apex in d1
    s = np.sqrt(e1 / c)                                # the sliver's half width there in d2
    n = len(bl.parse_blk(blk))
    centre, radius = np.zeros(n), np.full(n, 0.5)
    centre[0], radius[0] = 1 - e1, e1 * (1 + 10 ** rng.uniform(-3, 0))
    centre[1], radius[1] = t0 + rng.uniform(-1, 1) * s, s * 10 ** rng.uniform(-0.5, 0.5)
    return M, blk, sliver, centre, radius


def _points(M, blk, t0, centre, radius):
    """Is the worst point of the box (largest d1, d2 nearest t0, smallest decoy) unstable?"""
    lo, hi = centre - radius, centre + radius
    p = lo.copy()
    p[0], p[1] = hi[0], np.clip(t0, lo[1], hi[1])
    return spectral_abscissa(M, bl.assemble(bl.parse_blk(blk), p).real) >= 0


def test_truth_agrees_with_eigenvalues():
    """The Hurwitz truth against eigenvalues: its verdict at the box's worst point, and no
    unstable point on a sample of a box it calls stable."""
    rng = np.random.default_rng(1)
    for _ in range(60):
        M, blk, sliver, centre, radius = _member(rng)
        truth = sliver.box_stable(centre, radius)
        assert truth != _points(M, blk, sliver.t0, centre, radius)
        if truth:
            pts = centre + radius * rng.uniform(-1, 1, size=(200, len(centre)))
            blocks = bl.parse_blk(blk)
            assert all(spectral_abscissa(M, bl.assemble(blocks, q).real) < 0 for q in pts)


@pytest.mark.slow
def test_no_sub_box_certificate_claims_an_unstable_box():
    """200 members: every box that holds a destabilizing point is refused.  (Most boxes
    here hold one; the stable ones this close to the apex are not proven either, old code
    or new: the D-G bound of the squared d2 is loose there, issue 18 item 3.)"""
    rng = np.random.default_rng(0)
    wrong, unstable = [], 0
    for i in range(N_MEMBERS):
        M, blk, sliver, centre, radius = _member(rng)
        blocks = bl.parse_blk(blk)
        Cc = bl.assemble(blocks, centre).real
        assert spectral_abscissa(M, Cc) < 0
        if sliver.box_stable(centre, radius):
            continue
        unstable += 1
        cov = certified_upper(recentre(M, Cc, bl.assemble(blocks, radius).real),
                              [[-b.rows, 0] for b in blocks], beta=1.0)
        if cov.certified:
            wrong.append(i)
    assert wrong == []
    assert unstable >= 150


@pytest.mark.parametrize("seed", [0, 1])
def test_robstab_lower_bound_never_exceeds_the_true_margin(seed):
    """End to end, on two members with a small box budget: lower <= 1 <= upper."""
    rng = np.random.default_rng(100 + seed)
    M, blk = Sliver(c=10 ** rng.uniform(2, 3), t0=rng.uniform(-0.8, 0.8),
                    zeta=10 ** rng.uniform(-4, -2), decoy=bool(seed % 2)).loop()
    r = robstab(M, blk, max_boxes=20)
    assert r.certified
    assert r.lower <= 1.0 <= r.upper * (1 + 1e-6), str(r)


@pytest.mark.slow
def test_guardian_certificate_never_claims_an_unstable_box():
    """The second certificate (:mod:`dexlib.robust.hurwitz`, the guardians of the characteristic
    polynomial in the Bernstein basis) on the same 200 boxes: none that holds a destabilizing
    point is proven stable; and it proves some of the stable ones the frequency cover cannot."""
    from dexlib.robust import hurwitz
    rng = np.random.default_rng(0)
    wrong, proven, stable = [], 0, 0
    for i in range(N_MEMBERS):
        M, blk, sliver, centre, radius = _member(rng)
        blocks = bl.parse_blk(blk)
        assert hurwitz.applicable(M, blocks)
        f = hurwitz.fit(M, blocks, centre - radius, centre + radius)
        signs = np.sign(hurwitz.guardians(M, blocks, centre))
        ok = hurwitz.certify_box(f, centre - radius, centre + radius, signs, max_boxes=200).proved
        truth = sliver.box_stable(centre, radius)
        stable += truth
        if ok and not truth:
            wrong.append(i)
        proven += ok
    assert wrong == []
    assert stable >= proven >= 20          # 26 of 26 here; the frequency cover proves none of them


@pytest.mark.parametrize("case", ["mathworks", "disc", "ellipsoid3"])
def test_window_strictly_inside_the_box_is_certified_within_5_percent(case):
    """Issue 18 item 3: real mu jumps to 0 near the crossing frequency, so the frequency cover
    alone stalled (0.018 .. 0.2727 on the MathWorks loop, 200 boxes, before the guardian
    certificate); the exact margins come from the Hurwitz conditions."""
    from dexlib.robust.examples import mathworks_robstab_loop, window_loop, window_margin
    loop, truth = {"mathworks": (mathworks_robstab_loop, 3 / 11),
                   "disc": (lambda: window_loop((0.5, -0.3), (0.1, 0.1)), window_margin((0.5, -0.3), (0.1, 0.1))),
                   "ellipsoid3": (lambda: window_loop((0.45, -0.3, 0.2), (0.05, 0.1, 0.1)),
                                  window_margin((0.45, -0.3, 0.2), (0.05, 0.1, 0.1)))}[case]
    r = robstab(loop())
    assert r.certified and 0.95 * truth <= r.lower <= truth <= r.upper * (1 + 1e-9), str(r)
    # the guardians close the bracket to robstab's tol (1 %) without the direction search's
    # local refinement, so the upper bound is an actual Delta within 1 % of the truth
    assert r.upper <= truth * 1.01 and r.gap <= 1.01 + 1e-9, str(r)
