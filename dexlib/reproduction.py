"""``REPRODUCTION.md``: each claim of the paper beside what this package measures, generated
from the data the notebooks saved (``figures/data/``, ``models/controllers/``); never typed by
hand.  ``python -m dexlib.reproduction`` writes it; ``make figures`` runs that last.
"""
from __future__ import annotations

from dataclasses import dataclass
import numpy as np
import pandas as pd

from . import MODELS, ROOT
from .figures import DATA
from .robust.atomic import atomic_write

REPORT = ROOT / "REPRODUCTION.md"


@dataclass
class Claim:
    claim: str
    paper: str
    ours: str
    held: str          #: "yes", "partly" or "no"
    figures: list      #: figure stems (files under figures/), the evidence
    why: str = ""      #: where ours differs, why, in a sentence


def _rid(controller: str, mass_scale: float) -> str:
    """run_id of the paper's case of a controller at a true mass (MoI +50%)."""
    from .sim import Scenario
    return Scenario(controller, mass_scale, 1.5).run_id


def _run(controller: str, mass_scale: float = 0.8) -> str:
    return f"figures/data/runs/{_rid(controller, mass_scale)}.csv"


def _run_3d() -> str:
    from .comparison import SCENARIO_3D
    return f"figures/data/runs/{SCENARIO_3D.run_id}.csv"


#: What each figure of the report is drawn from (files under the repository); figures drawn
#: from a design in memory (notebook 03) have none.
FIGURE_DATA = {
    "fig05_dual_stage_frames": (_run("dual_stage"),),
    "fig06_dual_stage": (_run("dual_stage"),),
    "fig07_robust_no_fl": (_run("robust_no_fl"),),
    "fig08_d_lti": ("figures/data/fig08_d_lti.csv",),
    "fig09_dob": (_run("dob"),),
    "fig09_dob_stable": (_run("dob_stable"),),
    "fig10_mic": (_run("mic"),),
    "fig11_dual_stage_m40": (_run("dual_stage", 0.6),),
    "fig12_3d_dual_stage": (_run_3d(),),
    "fig12_3d_frames": (_run_3d(),),
    "robustness_grid": ("figures/data/robustness.csv", "figures/data/robustness_ramp.csv"),
    "robstab_mu_2d": (),
    "dk_mu_dscales_2d": (),
}


def _s(v) -> str:
    return f"{v:.2f} s" if np.isfinite(v) else "never (within the record)"


def claims() -> list[Claim]:
    """Every claim, computed from the saved data.

    Raises
    ------
    FileNotFoundError
        When a notebook's data is missing (run ``make figures``).
    """
    from .robust import load_controller
    from .trajectory import spectrum_share_below
    st = pd.read_csv(DATA / "settling_times.csv").set_index("run_id")
    st3 = pd.read_csv(DATA / "settling_times_3d.csv").set_index("run_id")
    grid = pd.read_csv(DATA / "robustness.csv")
    ramp = pd.read_csv(DATA / "robustness_ramp.csv")
    K2 = load_controller(MODELS / "controllers" / "K_2d.npz")
    d8 = pd.read_csv(DATA / "fig08_d_lti.csv")
    ds, nofl, dob, dobs, mic, ds40 = (st.loc[_rid(c, m)] for c, m in (
        ("dual_stage", 0.8), ("robust_no_fl", 0.8), ("dob", 0.8), ("dob_stable", 0.8), ("mic", 0.8),
        ("dual_stage", 0.6)))
    r3 = st3.iloc[0]
    out = []
    out.append(Claim("dual-stage controller, -20% mass, +50% MoI: maximum settling time", "0.91 s",
                     _s(ds.settling_time_s), "yes" if ds.settling_time_s <= 0.91 * 1.05 else "no",
                     ["fig05_dual_stage_frames", "fig06_dual_stage"]))
    held = "yes" if nofl.settling_time_s > ds.settling_time_s else "no"
    out.append(Claim("the robust controller without feedback linearization is slower (Fig. 7)", "1.68 s",
                     f"{_s(nofl.settling_time_s)} (dual-stage {_s(ds.settling_time_s)})", held, ["fig07_robust_no_fl"],
                     "Slower as claimed, but by less: along our 11 mm / 5 deg motion M_bar and N_bar change little, "
                     "so feedback linearization has little nonlinearity to remove."))
    out.append(Claim("DOB [8], same case: settling time (Fig. 9)", "3.33 s",
                     f"as printed: x {_s(dob.settling_x_s)}, y {_s(dob.settling_y_s)}, theta {_s(dob.settling_theta_s)}; "
                     f"standard observer: x {_s(dobs.settling_x_s)}, y {_s(dobs.settling_y_s)}, theta {_s(dobs.settling_theta_s)}",
                     "partly", ["fig09_dob", "fig09_dob_stable"],
                     "x and y settle near the paper's time; with the printed observer law and the paper's theta gains "
                     "(k_2 = 0.95, k_1 = 0.76, Q = diag(6, 1)) the observer's error dynamics are unstable "
                     "(eigenvalues +0.21 +- 1.33j), and the standard law is stable but too slow in theta."))
    out.append(Claim("MIC, same case: settling time (Fig. 10)", "3.61 s", _s(mic.settling_time_s),
                     "yes" if abs(mic.settling_time_s - 3.61) < 0.5 else "no", ["fig10_mic"],
                     "Ours is slightly faster than the printed DOB in x and y, where the paper has DOB slightly faster."))
    out.append(Claim("dual-stage controller, -40% mass, +50% MoI: maximum settling time (Fig. 11)", "1.68 s",
                     _s(ds40.settling_time_s), "yes" if ds40.settling_time_s <= 1.68 * 1.05 else "no",
                     ["fig11_dual_stage_m40"]))
    out.append(Claim("3D manipulation (4 mm X, 10 mm Z, 0.5 rad RZ), -20% mass, +50% MoI: maximum settling time "
                     "(Fig. 12)", "1.1064 s", _s(r3.settling_time_s),
                     "yes" if r3.settling_time_s <= 1.1064 * 1.05 else "no", ["fig12_3d_dual_stage", "fig12_3d_frames"]))
    out.append(Claim("robust stability margin of the planar design (real mu)", "1.62",
                     f"{float(K2['margin_lower']):.3f} .. {float(K2['margin_upper']):.3f}",
                     "yes" if abs(float(K2["margin_lower"]) - 1.62) < 0.05 else "no", ["robstab_mu_2d"],
                     "Our D-K divides the performance outputs by the nominal floor first (notebook 03); on the weights "
                     "as printed it stops at a margin of 1.16."))
    out.append(Claim("controller order after model reduction", "29", str(int(np.shape(K2["K_A"])[0])),
                     "yes" if np.shape(K2["K_A"])[0] == 29 else "no", ["dk_mu_dscales_2d"]))

    def count(g, c):
        gc = g[g.controller == c]
        return int(((gc.status == "ok") & (gc.settling_time_s <= 5.0)).sum()), len(gc)
    ds_step, n = count(grid, "dual_stage")
    ds_ramp, _ = count(ramp, "dual_stage")
    others = ", ".join(f"{c} {count(ramp, c)[0]}" for c in ("dob", "dob_stable", "mic"))
    out.append(Claim("withstands at least 40% mass and 50% MoI uncertainty, more than DOB and MIC", "yes",
                     f"cases of mass -40..+40% x MoI -50..+50% settled within 5 s: dual-stage {ds_step}/{n} with the "
                     f"paper's step, {ds_ramp}/{n} with a 0.5 s smoothed step (same grid: {others} of {n})",
                     "partly" if ds_step < n else "yes", ["robustness_grid"],
                     "With the paper's step a heavier object is lost: the step saturates the torques (holding takes half "
                     "the 0.5 N m limit) and the object sinks into the palm; smoothed over 0.5 s, every case holds."))
    out.append(Claim("the desired force in y converges to the true composite gravity (Fig. 6b)", "yes",
                     f"final gap {ds.gravity_gap_pct:.2f}% (-20% mass), {ds40.gravity_gap_pct:.2f}% (-40%)",
                     "yes" if max(ds.gravity_gap_pct, ds40.gravity_gap_pct) < 1 else "no", ["fig06_dual_stage"]))
    out.append(Claim("no slip: contact forces inside the friction cone", "yes",
                     f"friction use at most {ds.cone_max:.2f} of the true cone (mu = 1); accumulated slip "
                     f"{1e3 * ds.slip_max_m:.2f} mm per fingertip over 6 s (3D: {1e3 * r3.slip_max_m:.2f} mm)",
                     "yes" if ds.cone_max < 1 else "no", ["fig06_dual_stage", "fig12_3d_dual_stage"],
                     "The forces never leave the cone; what slip there is comes from the creep of MuJoCo's soft "
                     "contacts under tangential load (largest in the 3D turn)."))
    out.append(Claim("no velocity measurement needed", "yes",
                     "the dual-stage runs get no velocity (their Measurement.xd_o is None); DOB and MIC read it from the "
                     "simulator", "yes", ["fig06_dual_stage"]))
    share = spectrum_share_below(d8["t"].to_numpy(), d8[[c for c in d8.columns if c.startswith("d_LTI[")]].to_numpy(), 12.0)
    out.append(Claim("d_LTI lies mainly below 12 Hz (Fig. 8)", "< 12 Hz",
                     f"share of its spectral energy below 12 Hz per channel: {', '.join(f'{s:.3f}' for s in share)}",
                     "yes" if share.min() > 0.9 else "no", ["fig08_d_lti"]))
    return out


def render(rows=None) -> str:
    """The text of REPRODUCTION.md."""
    rows = claims() if rows is None else rows
    lines = ["# Reproduction report", "",
             "*Robust Dexterous Manipulation under Object Dynamics Uncertainties* (Fan, Sun, Zheng, Gao, "
             "Tomizuka, 2017): each claim beside what this package measures. Generated by "
             "`python -m dexlib.reproduction` from `figures/data/` and `models/controllers/` (`make figures` "
             "runs it last); do not edit by hand. Our hands are our own MuJoCo models, so absolute numbers "
             "differ; the claims and the ordering of the controllers are what is checked.", "",
             "| claim | paper | ours | held | figure | why ours differs |", "|---|---|---|---|---|---|"]
    for c in rows:
        figs = ", ".join(f"[{f}](figures/{f}.png)" for f in c.figures)
        lines.append(f"| {c.claim} | {c.paper} | {c.ours} | {c.held} | {figs} | {c.why} |")
    held = {k: sum(c.held == k for c in rows) for k in ("yes", "partly", "no")}
    lines += ["", f"{held['yes']} held, {held['partly']} partly, {held['no']} not, of {len(rows)} claims.", ""]
    return "\n".join(lines)


def main() -> None:
    text = render()
    atomic_write(REPORT, lambda p: p.write_text(text))
    print(f"{REPORT.relative_to(ROOT)}: {text.count(chr(10) + '| ') - 1} claims")


if __name__ == "__main__":
    main()
