"""Benchmarks (``make bench``): wall-clock times of the expensive steps, on this machine.

Run ``python -m dexlib.tools.bench``; it prints each line and writes ``figures/data/bench.csv``
(``name, median_s, n``).  Targets: the planar D-K iteration under 60 s; mussv of the planar
closed loop over 200 frequencies under 5 s with the bounds within 5% at the peak; the
certified robstab of K_2d.npz and K_3d.npz under 30 s each; the fast QP
(19) under 0.1 ms per planar solve; one full control step (nominal terms, K, feedback
linearization, QP, torque) under 0.2 ms; a 5 s planar closed-loop run, simulation and logging
included, under 2 s; a 6 s one under 0.5 s, and the planar atlas under 20 min on 2 cores
(:func:`atlas_benchmarks`; rows ``atlas_runs_per_min_*`` hold seconds per run).  Rows
``machine_reference_start`` and ``_end`` time a fixed workload (:func:`machine_reference`) at
both ends: the host is shared, and every wall-clock row moves with its load.
"""
from __future__ import annotations

import json
import os
import platform
import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import mujoco
import numpy as np
import pandas as pd

from dexlib import sim
from dexlib.control import Measurement
from dexlib.control.forceopt import ForceOptimizer, QPSettings, per_channel_weight
from dexlib.experiments import atlas, tuning
from dexlib.experiments.atlas import plan
from dexlib.io.artifacts import save_data
from dexlib.io.atomic import atomic_write
from dexlib.model import hand, lft, reference
from dexlib.model.dynamics import NominalModel
from dexlib.paths import MODELS
from dexlib.robust import dksyn, load_controller, mussv, robstab
from dexlib.robust.examples import distillation_column, mass_spring_damper, two_mass_spring
from dexlib.robust.io import Sizes
from dexlib.robust.mu import default_omega
from dexlib.robust.uncertain import as_m_delta
from dexlib.synthesis import plant as pl
from dexlib.synthesis.design import nominal_floor, scale_performance, uncertainty_loop
from dexlib.tools.dkpy_peer import RANDOM_BLK, random_matrices


def _timed(f, repeat: int = 1):
    best, out = np.inf, None
    for _ in range(repeat):
        t = time.perf_counter()
        out = f()
        best = min(best, time.perf_counter() - t)
    return best, out


def _median(f, n: int):
    """Median wall time (s) of ``n`` calls of ``f``."""
    ts = []
    for _ in range(n):
        t = time.perf_counter()
        f()
        ts.append(time.perf_counter() - t)
    return float(np.median(ts))


def machine_reference() -> float:
    """Seconds, best of 3, of a fixed workload of the closed loop's kind: 3000 steps, each one
    MuJoCo step of the planar hand holding the object and numpy's per-call work on 2x2..4x4
    arrays (a solve, four products, a ``tolist``).  Not a target: it says how fast this
    machine is now, for reading the wall-clock rows, which move with it when the host is
    loaded (``make bench`` measures it first and last)."""
    h = hand.load(hand.PLANAR_HAND)
    rng = np.random.default_rng(0)
    A, B, F = rng.normal(size=(4, 4)) + 4 * np.eye(4), rng.normal(size=(4, 3)), rng.normal(size=(2, 2))

    def work():
        d = h.reset()
        for _ in range(3000):
            mujoco.mj_step(h.model, d)
            X = np.linalg.solve(A, B)
            M = X.T @ A @ X
            (F.T @ B[:2]).tolist()
            (M @ B[0]).tolist()
    return _timed(work, repeat=3)[0]


def closed_loop_benchmarks() -> list[tuple[str, float, int]]:
    """QP (19) (fast and reference), one control step, and a 5 s run, on the planar hand."""
    h = hand.load(hand.PLANAR_HAND)
    d = h.reset()
    nom = NominalModel(h)
    contacts = h.contacts(d)
    q, x = d.qpos[h.hand_qpos].copy(), h.object_pose(d)
    terms = nom.terms(q, x, contacts)
    opt = ForceOptimizer(3, 2, 4, QPSettings(W=per_channel_weight(3)))
    F = terms.N * 1.3 + np.array([2.0, -1.0, 0.02])
    out = [("qp_fast_planar", _median(lambda: opt.solve(F, terms.G, terms.J_h), 2000), 2000),
           ("qp_cvxpy_reference_planar", _median(lambda: opt.solve_reference(F, terms.G, terms.J_h), 30), 30)]
    sc = sim.Scenario()
    ctrl = sim.make_controller(sc, nom, terms, 0.002)
    f_prev = np.zeros(4)

    def step():
        tr = nom.terms(q, x, contacts)
        Fd = ctrl.step(0.1, Measurement(0.1, x, q, contacts), tr)
        res = opt.solve(Fd, tr.G, tr.J_h, f_prev)
        d.ctrl[:] = res.tau
    out.append(("control_step_planar", _median(step, 2000), 2000))
    out.append(("closed_loop_run_5s_planar", _median(lambda: sim.run(sim.Scenario(duration=5.0)), 3), 3))
    return out


def atlas_benchmarks() -> list[tuple[str, float, int]]:
    """The atlas's speed: a 6 s planar run (target 0.5 s wall), and runs per minute
    of full-length 6 s runs (the dual-stage controller on 8 mass changes, all of which settle)
    serial and on a pool of 2 processes, into a temporary store."""
    out = [("closed_loop_run_6s_planar", _median(lambda: sim.run(sim.Scenario(duration=6.0)), 3), 3)]
    scs = [sim.Scenario(mass_scale=m) for m in np.linspace(0.7, 1.3, 8)]
    for name, workers, sample in (("atlas_runs_per_min_serial", 1, scs[:4]), ("atlas_runs_per_min_pool2", 2, scs)):
        with tempfile.TemporaryDirectory() as tmp:
            t, _ = _timed(lambda: atlas.sweep(sample, "bench", store=tmp, workers=workers, progress=False))
        out.append((name, t / len(sample), len(sample)))        # seconds per run; per minute below
    return out


def tuning_benchmarks() -> list[tuple[str, float, int]]:
    """What one slider change of notebook 02's panel costs: a nominal H-infinity design and its
    step response (target: under 1 s on 2 cores)."""
    G = lft.load_plant(MODELS / "controllers" / "plant_2d.npz")
    step = reference.PLANAR_GOAL - reference.PLANAR_START
    return [("nominal_design_planar", _median(lambda: tuning.nominal_design(G, step=step), 3), 3)]


#: Where ``make peer-env`` builds dkpy's own venv; ``DKPY_PYTHON`` names another.
PEER_VENV = Path(__file__).resolve().parents[2] / ".venv-dkpy"
PEER_SCRIPT = Path(__file__).with_name("dkpy_peer.py")


def peer_python() -> Path | None:
    """The interpreter that has dkpy: ``$DKPY_PYTHON``, else ``.venv-dkpy``'s; None when
    neither exists (the peer's rows are then left out)."""
    env = os.environ.get("DKPY_PYTHON")
    cand = Path(env) if env else PEER_VENV / "bin" / "python"
    return cand if cand.exists() else None


def _peer(python: Path, *args) -> dict:
    """One workload of :mod:`dexlib.tools.dkpy_peer` in dkpy's venv; its JSON line."""
    out = subprocess.run([str(python), str(PEER_SCRIPT), *map(str, args)], capture_output=True,
                         text=True, timeout=1800, check=False)
    if out.returncode:
        raise RuntimeError(f"dkpy peer {args[0]} failed ({out.returncode}): {out.stderr.strip()[-2000:]}")
    return json.loads(out.stdout.strip().splitlines()[-1])


def _save_ss(path: Path, sys, **extra) -> None:
    np.savez(path, A=sys.A, B=sys.B, C=sys.C, D=sys.D, **extra)


def peer_benchmarks(python: Path | None, rounds: int = 2) -> list[tuple[str, float, int]]:
    """dexlib beside dkpy 0.1.9, alternating workload by workload in one run:

    - ``mussv`` on the 60 random 7x7 matrices of :func:`dexlib.tools.dkpy_peer.random_matrices`
      (seconds per matrix): dexlib with both bounds, dexlib's upper bound alone, dkpy's
      ``SsvLmiBisection`` (one process), ``rounds`` times each;
    - D-K on the distillation column: ``dksyn`` at its defaults, dkpy's documented
      ``DkIterFixedOrder`` (3 iterations, 4th-order fits);
    - case A (:func:`~dexlib.robust.examples.mass_spring_damper`): the certified ``robstab``,
      and dkpy's grid mu of the same loop over 200 frequencies (dkpy 0.1.9 has no real blocks,
      so its bound is the complex one).

    Without ``python`` (no dkpy) only dexlib's rows are measured.  The printed lines give the
    numbers each call returned, so that speed is read beside the answer."""
    rows = []
    Ms = random_matrices(7, 60)
    up_d, lo_d = [], []
    for _ in range(rounds):
        for name, lower in (("mussv_random_7x7", True), ("mussv_random_7x7_upper_only", False)):
            t, rs = _timed(lambda: [mussv(M, RANDOM_BLK, lower=lower) for M in Ms])
            rows.append((name, t / len(Ms), len(Ms)))
            if lower:
                up_d, lo_d = np.array([r.peak_upper for r in rs]), np.array([r.peak_lower for r in rs])
        if python is not None:
            pk = _peer(python, "mussv_random", 7, len(Ms))
            rows.append(("dkpy_mussv_random_7x7", pk["seconds"] / len(Ms), len(Ms)))
    gap = (up_d - lo_d) / up_d
    line = (f"mussv, 60 random 7x7 matrices, blk {RANDOM_BLK}: both bounds {_mean(rows, 'mussv_random_7x7') * 1e3:.1f} ms "
            f"a matrix, upper alone {_mean(rows, 'mussv_random_7x7_upper_only') * 1e3:.1f} ms; bracket "
            f"median {100 * np.median(gap):.2g}%, max {100 * gap.max():.2g}%")
    if python is not None:
        rel = (np.array(pk["upper"]) - up_d) / up_d
        line += (f"; dkpy upper alone {_mean(rows, 'dkpy_mussv_random_7x7') * 1e3:.1f} ms, its bound minus "
                 f"dexlib's: median {np.median(rel):+.1e}, min {rel.min():+.1e}, max {rel.max():+.1e} (relative)")
    print(line)
    Pd = distillation_column()
    t_dd, rd = _timed(lambda: dksyn(Pd, 2, 2, [[1, 0], [1, 0]], progress=False, verbose=False))
    rows.append(("dk_defaults_distillation", t_dd, 1))
    line = (f"D-K at its defaults, distillation column: {t_dd:.1f} s; peak mu {rd.mu_peak:.4f} "
            f"(iteration {rd.best_iteration} of {len(rd.history)}), K order {rd.K.nstates}   "
            f"target <= 1.00, faster than dkpy")
    with tempfile.TemporaryDirectory() as tmp:
        if python is not None:
            _save_ss(Path(tmp) / "P.npz", Pd, nmeas=2, ncon=2)
            pk = _peer(python, "dksyn", Path(tmp) / "P.npz")
            rows.append(("dkpy_dk_documented_distillation", pk["seconds"], 1))
            line += f"; dkpy's documented D-K: {pk['seconds']:.1f} s, mu {pk['mu']:.4f}, K order {pk['K_order']}"
        print(line)
        loop = mass_spring_damper()
        t_a, ra = _timed(lambda: robstab(loop))
        rows.append(("robstab_case_a", t_a, 1))
        line = f"case A, certified robstab: {t_a:.2f} s; {ra.lower:.4f} <= k <= {ra.upper:.4f} (exact 5)   target < 10 s, gap < 1%"
        if python is not None:
            M, blk = as_m_delta(loop, None, "bench")     # the loop that Delta sees
            _save_ss(Path(tmp) / "M.npz", M, blk=np.asarray(blk), omega=default_omega(M, 200))
            pk = _peer(python, "mu_grid", Path(tmp) / "M.npz")
            rows.append(("dkpy_mu_grid_case_a", pk["seconds"], 1))
            line += f"; dkpy, complex mu on 200 frequencies: {pk['seconds']:.2f} s, margin {1 / pk['peak']:.4f}"
        print(line)
    return _by_name(rows)


def _by_name(rows):
    """One row per benchmark: the median over its rounds, the runs added up."""
    names = list(dict.fromkeys(r[0] for r in rows))
    return [(k, float(np.median([r[1] for r in rows if r[0] == k])), sum(r[2] for r in rows if r[0] == k))
            for k in names]


def _mean(rows, name):
    return float(np.mean([r[1] for r in rows if r[0] == name]))


def main():
    """Run every benchmark, print each line, write ``bench.csv`` (and with ``--page PAGE`` the
    table into PAGE)."""
    print(f"machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cores, "
          f"python {platform.python_version()}")
    ref_start = machine_reference()
    print(f"machine reference (a fixed workload of the closed loop's kind, not a target): {ref_start * 1e3:.1f} ms")
    G = lft.load_plant(MODELS / "controllers" / "plant_2d.npz")
    P = pl.generalized_plant(G)
    P = scale_performance(P, 1.0 / nominal_floor(P))   # as dexlib.synthesis.design.design does
    rows = [("machine_reference_start", ref_start, 3)] + _paper_dk_rows(G, P) + _mussv_rows()
    python = peer_python()
    print("dkpy beside dexlib: " + (f"{python}" if python else "not installed (make peer-env), its rows left out"))
    rows += peer_benchmarks(python)
    rows += _dk_defaults_rows(G, P) + _robstab_rows() + _closed_loop_rows()
    ref_end = machine_reference()
    rows.append(("machine_reference_end", ref_end, 3))
    six = dict((r[0], r[1]) for r in rows)["closed_loop_run_6s_planar"]
    print(f"machine reference, again: {ref_end * 1e3:.1f} ms (first {ref_start * 1e3:.1f} ms); a 6 s planar run is "
          f"{six / (0.5 * (ref_start + ref_end)):.2f} machine references")
    path = save_data(pd.DataFrame(rows, columns=["name", "median_s", "n"]), "bench")
    print(f"written {path}")
    if len(sys.argv) > 1 and sys.argv[1] == "--page":
        write_page(path, Path(sys.argv[2]))


def _paper_dk_rows(G, P) -> list[tuple[str, float, int]]:
    """The planar D-K iteration with the paper's settings, on P_general ``P`` of plant ``G``."""
    s = pl.sizes(P)
    t_dk, res = _timed(lambda: dksyn(P, s.ny, s.nu, G.blk, omega=default_omega(P, 120),
                                     max_iter=4, fit_order=2, auto_order=False, tol=0.005, window=1, lower=True, verify=False,
                                     progress=False, verbose=False))
    print(f"D-K iteration, planar hand, the paper's settings (as dexlib.synthesis.design): {t_dk:.1f} s ({len(res.history)} K-steps, peak mu "
          f"{res.mu_peak:.4g}, K order {res.K.nstates})   target < 60 s")
    return [("dk_iteration_planar", t_dk, 1)]


def _mussv_rows() -> list[tuple[str, float, int]]:
    """mussv of the planar closed loop (both bounds, upper alone) and of a 7x7 constant matrix."""
    f = load_controller(MODELS / "controllers" / "K_2d.npz")
    M = uncertainty_loop(f["P"], f["K"], Sizes.of(f))
    om = default_omega(M, 200)
    t_mu, r = _timed(lambda: mussv(M, f["blk"], om), repeat=2)
    gap = (r.peak_upper - r.peak_lower) / r.peak_upper
    print(f"mussv, planar closed loop, {len(om)} frequencies: {t_mu:.2f} s; peak upper {r.peak_upper:.4f}, "
          f"lower {r.peak_lower:.4f} (gap {100 * gap:.2f}%) on the grid and at w = inf   targets < 5 s, gap < 5%")
    rows = [("mussv_planar_200_freq", t_mu, 2)]
    t_mu_u, ru = _timed(lambda: mussv(M, f["blk"], om, lower=False), repeat=2)
    print(f"mussv, planar closed loop, {len(om)} frequencies, upper bound only: {t_mu_u:.2f} s "
          f"(peak {ru.peak_upper:.4f})")
    rows.append(("mussv_planar_200_freq_upper_only", t_mu_u, 2))
    rng = np.random.default_rng(7)
    M7 = rng.normal(size=(7, 7)) + 1j * rng.normal(size=(7, 7))
    blk7 = [[-2, 0], [1, 1], [2, 2], [2, 0]]
    for name, lower in (("mussv_7x7_constant", True), ("mussv_7x7_constant_upper_only", False)):
        t7, r7 = _timed(lambda: mussv(M7, blk7, lower=lower), repeat=5)
        print(f"mussv, 7x7 complex constant matrix, blk {blk7}{'' if lower else ', upper bound only'}: "
              f"{t7 * 1e3:.1f} ms (upper {r7.peak_upper:.4f}, lower {r7.peak_lower:.4f})")
        rows.append((name, t7, 5))
    return rows


def _dk_defaults_rows(G, P) -> list[tuple[str, float, int]]:
    """D-K and D-G-K at dksyn's defaults: on the planar P_general ``P`` and the two-mass spring."""
    s = pl.sizes(P)
    t_dp, rp = _timed(lambda: dksyn(P, s.ny, s.nu, G.blk, progress=False, verbose=False))
    print(f"D-K at its defaults, planar hand: {t_dp:.1f} s; peak mu {rp.mu_peak:.4g}, "
          f"K order {rp.K.nstates}")
    rows = [("dk_defaults_planar", t_dp, 1)]
    t_dg, rg = _timed(lambda: dksyn(P, s.ny, s.nu, G.blk, mixed=True, progress=False,
                                    verbose=False))
    print(f"D-G-K (mixed=True) at its defaults, planar hand: {t_dg:.1f} s; peak mixed mu "
          f"{rg.mu_peak:.4g}, K order {rg.K.nstates}")
    rows.append(("dgk_defaults_planar", t_dg, 1))
    Pt = two_mass_spring()
    t_dt, rt = _timed(lambda: dksyn(Pt, 1, 1, [[-1, 0]], mixed=True, progress=False, verbose=False))
    print(f"D-G-K at its defaults, two-mass spring: {t_dt:.1f} s; peak mixed mu {rt.mu_peak:.4f}, "
          f"K order {rt.K.nstates}")
    rows.append(("dgk_defaults_two_mass", t_dt, 1))
    return rows


def _robstab_rows() -> list[tuple[str, float, int]]:
    """The certified robstab of the saved K_2d.npz and K_3d.npz."""
    rows = []
    for name in ("K_2d", "K_3d"):
        f = load_controller(MODELS / "controllers" / f"{name}.npz")
        M = uncertainty_loop(f["P"], f["K"], Sizes.of(f))
        t_rs, r = _timed(lambda: robstab(M, f["blk"]))
        print(f"certified robstab, {name}: {t_rs:.1f} s; {r.lower:.4f} <= k <= {r.upper:.4f} "
              f"(gap {r.gap:.4f}, {r.intervals} intervals, {r.boxes} boxes)   target < 30 s")
        rows.append((f"robstab_certified_{name}", t_rs, 1))
    return rows


def _closed_loop_rows() -> list[tuple[str, float, int]]:
    """The closed loop's, the tuning panel's and the atlas's benchmarks, printed against their
    targets."""
    targets = dict(qp_fast_planar=1e-4, control_step_planar=2e-4, closed_loop_run_5s_planar=2.0,
                   nominal_design_planar=1.0)
    targets["closed_loop_run_6s_planar"] = 0.5
    sections = plan()
    n_planar = len(sections["main"]) + len(sections["slices"])
    rows = []
    for name, med, n in closed_loop_benchmarks() + tuning_benchmarks() + atlas_benchmarks():
        tgt = f"   target < {targets[name] * 1e3:g} ms" if name in targets else ""
        if name.startswith("atlas_runs_per_min"):
            print(f"{name}: {60 / med:.1f} runs/min of 6 s runs ({n} runs); the planar atlas ({n_planar} runs) "
                  f"would take at most {n_planar * med / 60:.0f} min at this rate (failing runs end early)"
                  + ("   target < 20 min" if name.endswith("pool2") else ""))
        else:
            print(f"{name}: median {med * 1e3:.3f} ms over {n}{tgt}")
        rows.append((name, med, n))
    return rows


#: What each row of ``bench.csv`` times, and its target where it has one.
ROWS = {
    "machine_reference_start": "a fixed workload of the closed loop's kind (3000 MuJoCo steps + numpy's per-call work), first",
    "dk_iteration_planar": "planar D-K iteration with the paper's settings (target < 60 s)",
    "mussv_planar_200_freq": "mussv of the planar closed loop, 200 frequencies, both bounds (target < 5 s)",
    "mussv_planar_200_freq_upper_only": "the same, upper bound only",
    "mussv_7x7_constant": "mussv of a 7x7 complex constant matrix, mixed blocks, both bounds",
    "mussv_7x7_constant_upper_only": "the same, upper bound only",
    "mussv_random_7x7": "mussv, both bounds, one of 60 random 7x7 matrices, five complex full blocks (seconds a matrix)",
    "mussv_random_7x7_upper_only": "the same, upper bound only",
    "dkpy_mussv_random_7x7": "dkpy 0.1.9's SsvLmiBisection (upper bound only, one process) on the same matrices",
    "dk_defaults_distillation": "dksyn at its defaults, distillation column (target <= 1.00, faster than dkpy)",
    "dkpy_dk_documented_distillation": "dkpy 0.1.9's documented DkIterFixedOrder (3 iterations, 4th-order fits), same plant",
    "robstab_case_a": "certified robstab of case A, the mass-spring-damper under a PID (target < 10 s, within 1%)",
    "dkpy_mu_grid_case_a": "dkpy 0.1.9: complex mu of case A's loop on 200 frequencies (no real blocks in dkpy)",
    "dk_defaults_planar": "dksyn at its defaults, planar plant",
    "dgk_defaults_planar": "D-G-K (mixed=True) at its defaults, planar plant",
    "dgk_defaults_two_mass": "D-G-K at its defaults, two-mass spring",
    "robstab_certified_K_2d": "certified robstab of K_2d.npz (target < 30 s)",
    "robstab_certified_K_3d": "certified robstab of K_3d.npz (target < 30 s)",
    "qp_fast_planar": "QP (19), fast path (DAQP), one planar solve (target < 0.1 ms)",
    "qp_cvxpy_reference_planar": "QP (19), cvxpy + Clarabel reference, one planar solve",
    "control_step_planar": "one full control step: nominal terms, K, feedback linearization, QP, torque (target < 0.2 ms)",
    "closed_loop_run_5s_planar": "a 5 s planar closed-loop run, simulation and logging included (target < 2 s)",
    "nominal_design_planar": "a nominal H-infinity design of the tuning panel",
    "closed_loop_run_6s_planar": "a 6 s planar closed-loop run (target < 0.5 s)",
    "atlas_runs_per_min_serial": "seconds per atlas run, serial",
    "atlas_runs_per_min_pool2": "seconds per atlas run, pool of two processes (planar atlas target < 20 min)",
    "machine_reference_end": "the fixed workload again, last",
}
PAGE_MARKS = ("<!-- bench:start (generated by python -m dexlib.tools.bench from figures/data/bench.csv) -->",
              "<!-- bench:end -->")


def table(csv: str | Path) -> str:
    """The last benchmark as a Markdown table, from its ``bench.csv``.

    Parameters
    ----------
    csv : str or Path
        A ``bench.csv`` (``name, median_s, n``).

    Returns
    -------
    str
        One row per benchmark: what it times, the median wall time, the repetitions.
    """
    df = pd.read_csv(csv)
    lines = ["| benchmark | what it times | median | runs |", "|---|---|---|---|"]
    for r in df.itertuples():
        med = f"{r.median_s:.3g} s" if r.median_s >= 0.1 else f"{r.median_s * 1e3:.3g} ms"
        lines.append(f"| `{r.name}` | {ROWS.get(r.name, '')} | {med} | {r.n} |")
    return "\n".join(lines)


def write_page(csv: str | Path, page: str | Path) -> None:
    """Bring the generated block of ``page`` (BENCHMARKS.md) up to date with ``csv``.

    Parameters
    ----------
    csv : str or Path
        The ``bench.csv`` to show.
    page : str or Path
        A Markdown file holding the :data:`PAGE_MARKS` block.

    Raises
    ------
    ValueError
        When the page has no generated block.
    """
    page = Path(page)
    text = page.read_text()
    pat = re.compile(re.escape(PAGE_MARKS[0]) + ".*?" + re.escape(PAGE_MARKS[1]), re.S)
    if not pat.search(text):
        raise ValueError(f"{page} has no block between {PAGE_MARKS[0]!r} and {PAGE_MARKS[1]!r}")
    new = pat.sub(lambda _: PAGE_MARKS[0] + "\n\n" + table(csv) + "\n\n" + PAGE_MARKS[1], text)
    atomic_write(page, lambda p: p.write_text(new))


if __name__ == "__main__":
    main()
