"""The peer's side of ``make bench``: dkpy 0.1.9 timed on the workloads that
:mod:`dexlib.tools.bench` times for dexlib.

dkpy is not a dependency of this package: it lives in a venv of its own (``make peer-env``
builds ``.venv-dkpy``), and :mod:`dexlib.tools.bench` runs this file there, by path, once per
workload, alternating with dexlib's own timing of the same workload.  So this file imports
neither dexlib nor anything outside numpy, python-control and dkpy, and it reads its systems
from the ``.npz`` files that the bench writes.  Each workload prints one JSON line: the wall
time inside the call (not the interpreter's start) and the numbers the call returned.

Usage::

    python dexlib/tools/dkpy_peer.py mussv_random SEED COUNT
    python dexlib/tools/dkpy_peer.py dksyn PLANT.npz
    python dexlib/tools/dkpy_peer.py mu_grid SYSTEM.npz
"""
from __future__ import annotations

import json
import sys
import time

import control as ct
import numpy as np

#: The structure of the random constant matrices: five complex full blocks.
RANDOM_BLK = [[1, 1], [2, 2], [2, 2], [1, 1], [1, 1]]


def random_matrices(seed: int, count: int) -> list[np.ndarray]:
    """``count`` 7x7 complex matrices, normal real part + 1j normal imaginary part, drawn one
    after another from ``numpy.random.default_rng(seed)`` (the bench draws the same ones)."""
    rng = np.random.default_rng(seed)
    return [rng.normal(size=(7, 7)) + 1j * rng.normal(size=(7, 7)) for _ in range(count)]


def _ss(path: str):
    f = np.load(path)
    return ct.ss(f["A"], f["B"], f["C"], f["D"]), f


def mussv_random(seed: int, count: int) -> dict:
    """dkpy's ``SsvLmiBisection`` (one process, its default tolerances) on the random
    matrices, all in one call (each matrix one "frequency")."""
    import dkpy  # optional: it lives in its own venv (make peer-env), not in environment.txt
    N = np.stack(random_matrices(seed, count), axis=-1)
    t = time.perf_counter()
    mu = dkpy.SsvLmiBisection(n_jobs=None).compute_ssv(N, RANDOM_BLK)[0]
    return dict(seconds=time.perf_counter() - t, upper=[float(m) for m in mu])


def dksyn(path: str) -> dict:
    """dkpy's documented D-K iteration (``DkIterFixedOrder``: 3 iterations, 4th-order fits,
    61 frequencies from 1e-3 to 1e3 rad/s, the column's complex blocks) on the plant in
    ``path`` (A, B, C, D, nmeas, ncon)."""
    import dkpy  # optional, as above
    P, f = _ss(path)
    it = dkpy.DkIterFixedOrder(controller_synthesis=dkpy.HinfSynSlicot(),
                               structured_singular_value=dkpy.SsvLmiBisection(),
                               d_scale_fit=dkpy.DScaleFitSlicot(), n_iterations=3, fit_order=4)
    blocks = [dkpy.ComplexFullBlock(1, 1), dkpy.ComplexFullBlock(1, 1), dkpy.ComplexFullBlock(2, 2)]
    t = time.perf_counter()
    K, _, mu, _, _ = it.synthesize(P, int(f["nmeas"]), int(f["ncon"]), np.logspace(-3, 3, 61), blocks)
    return dict(seconds=time.perf_counter() - t, mu=float(mu), K_order=int(K.nstates))


def mu_grid(path: str) -> dict:
    """dkpy's ``SsvLmiBisection`` over the system's grid (``omega``) with the structure
    ``blk``: dkpy 0.1.9 has no real blocks, so a real scalar is bounded as a complex one."""
    import dkpy  # optional, as above
    M, f = _ss(path)
    blk = [[abs(int(r[0])), int(r[1])] for r in f["blk"]]
    t = time.perf_counter()
    mu = dkpy.SsvLmiBisection(n_jobs=None).compute_ssv(M(1j * f["omega"]), blk)[0]
    return dict(seconds=time.perf_counter() - t, peak=float(np.max(mu)))


def main(argv: list[str]) -> None:
    tasks = dict(mussv_random=lambda a: mussv_random(int(a[0]), int(a[1])), dksyn=lambda a: dksyn(a[0]),
                 mu_grid=lambda a: mu_grid(a[0]))
    if not argv or argv[0] not in tasks:
        raise SystemExit(f"usage: dkpy_peer.py {{{','.join(tasks)}}} ARGS (got {argv!r})")
    print(json.dumps(tasks[argv[0]](argv[1:])))


if __name__ == "__main__":
    main(sys.argv[1:])
