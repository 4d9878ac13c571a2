"""Loops whose real stability margin is known exactly (Routh-Hurwitz, confirmed by
eigenvalues), built to defeat grids and direction scans: shared by the certificate tests."""
import control as ct
import numpy as np


def _window():
    """One real delta; s^3 + (a - d) s^2 + (a - d) s + k (6.9 - d): its Hurwitz determinant is
    (d - 1)(d - 1.1), so the loop is unstable only for d in (1, 1.1) (poles at +-j sqrt(a - 1)),
    and again past d = 6.9 (at w = 0).  True margin 1."""
    a = 6.9 + np.sqrt(34.22)
    k = 2 * a - 2.1
    return ct.ss(ct.tf([1, 1, k], [1, a, a, 6.9 * k])), [[-1, 0]], 1.0


def _sliver(c: float = 50.0):
    """Four real parameters, s^2 + a1 s + a0 with a1 = 1 - d1 + c (d2 - 0.3)^2 + c (d3 + 0.2)^2
    and a0 = 1 - 0.93 d4: the worst point (1, 0.3, -0.2, any d4) lies inside a face of the
    box in a sliver of width ~1/sqrt(c); the decoy a0 = 0 at |d4| = 1.075 is broad.
    d2 and d3 enter squared, as repeated scalars.  True margin 1."""
    A = np.array([[0.0, 1.0], [-1.0, -(1 + 0.13 * c)]])
    B = np.zeros((2, 6))
    B[1] = [1.0, 0.6 * c, -c, -0.4 * c, -c, 0.93]
    C = np.zeros((6, 2))
    C[0, 1] = C[1, 1] = C[3, 1] = 1.0
    C[5, 0] = 1.0
    D = np.zeros((6, 6))
    D[2, 1] = D[4, 3] = 1.0        # z3 = w2 (d2^2), z5 = w4 (d3^2)
    return ct.ss(A, B, C, D), [[-1, 0], [-2, 0], [-2, 0], [-1, 0]], 1.0


def _resonance():
    """M = 0.2 + 2 (2 z w0 s) / (s^2 + 2 z w0 s + w0^2), z = 1e-5: M is real at w0 = 7.77 only,
    where it is 2.2, in a peak 1e-5 wide that any grid steps over.  True margin 1 / 2.2."""
    z, w0 = 1e-5, 7.77
    return (ct.ss(ct.tf([4 * z * w0, 0], [1, 2 * z * w0, w0 ** 2])) + ct.ss([], [], [], [[0.2]]),
            [[-1, 0]], 1 / 2.2)


def _infinity():
    """M = 2 - 1.5 / (s + 1): real only at 0 (0.5) and infinity (2); 1 - d M loses
    well-posedness at d = 1/2, where the pole runs off to infinity.  True margin 0.5."""
    return ct.ss(ct.tf([2, 0.5], [1, 1])), [[-1, 0]], 0.5


def _repeated():
    """s^2 + (1 - 0.64 d^2) s + (2 + d), with d as a 3-times repeated scalar (d^2 needs it):
    a1 = 0 at |d| = 1.25, a0 = 0 at d = -2.  True margin 1.25."""
    A = np.array([[0.0, 1.0], [-2.0, -1.0]])
    B = np.array([[0.0, 0.0, 0.0], [-1.0, 0.0, 0.64]])
    C = np.array([[1.0, 0.0], [0.0, 1.0], [0.0, 0.0]])
    D = np.zeros((3, 3))
    D[2, 1] = 1.0
    return ct.ss(A, B, C, D), [[-3, 0]], 1.25


CASES = dict(window=_window, sliver=_sliver, resonance=_resonance, infinity=_infinity,
             repeated=_repeated)
