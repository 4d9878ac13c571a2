"""The ``grasp`` keyframe of each hand: a static grasp and the torques that hold it.

Run ``python -m dexlib.tools.keyframes`` to recompute both keyframes and write them into the model
files.  The procedure:

1. inverse kinematics puts each fingertip sphere 0.1 mm into its contact face;
2. the contact forces f = G^+ N_o + f_n n (gravity shared by least squares, plus an internal
   squeeze f_n along each contact normal) are mapped to torques tau = J_h^T f + N_h (Eq. 1 at
   rest);
3. with the object held at its pose, the fingers settle under these constant torques until
   MuJoCo's soft contacts carry exactly f (their penetration is found, not guessed); steps 2-3
   repeat until the joint angles stop changing.
"""
from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

import mujoco
import numpy as np

from dexlib.io.atomic import atomic_write
from dexlib.model import hand as hand_mod
from dexlib.model.dynamics import composite_dynamics


@dataclass(frozen=True)
class GraspSpec:
    """What a hand's ``grasp`` keyframe is computed from: the object pose ``x_o``, the
    tip-centre target of each finger ``tips`` (m), the IK starting angles ``q_init`` and the
    squeeze force ``f_n`` along each contact normal (N)."""

    x_o: list
    tips: dict
    q_init: list
    f_n: float


#: Per model, its grasp.
SPECS = {
    "planar_hand.xml": GraspSpec(
        x_o=[0.139, 0.0, 0.0],
        tips={"f1": [0.1041, 0.0, 0.0], "f2": [0.1739, 0.0, 0.0]},  # 0.1 mm inside the faces
        q_init=[2.0, -2.4, 1.14, 2.4],
        f_n=5.0),
    "hand3d.xml": GraspSpec(
        x_o=[0.0, 0.0, 0.1, 0.0, 0.0, 0.0],
        # face at 25 mm from the centre + 10 mm tip radius - 0.1 mm
        tips={f"f{i + 1}": [0.0349 * c, 0.0349 * s, 0.1]
              for i, (c, s) in enumerate([(1, 0), (0, 1), (-1, 0), (0, -1)])},
        q_init=[0.0, 0.804, 2.378] * 4,
        f_n=5.0),
}


def solve_ik(hand: hand_mod.Hand, targets: dict, q_init, iters: int = 200, tol: float = 1e-10):
    """Joint angles that put each tip geom's centre at ``targets[finger]`` (damped least
    squares, at most ``iters`` iterations).

    Raises
    ------
    RuntimeError
        When the targets are not reached (out of reach of the fingers).
    """
    m = hand.model
    d = hand.scratch()
    d.qpos[:] = m.qpos0
    d.qpos[hand.hand_qpos] = q_init
    jacp = np.zeros((3, m.nv))
    for _ in range(iters):
        mujoco.mj_kinematics(m, d)
        mujoco.mj_comPos(m, d)
        err, rows = [], []
        for k, f in enumerate(hand.fingers):
            g = hand.tip_geoms[k]
            p = d.geom_xpos[g]
            mujoco.mj_jac(m, d, jacp, None, p, hand.tip_bodies[k])
            err.append(np.asarray(targets[f]) - p)
            rows.append(jacp[:, hand.hand_dofs].copy())
        e, J = np.concatenate(err), np.vstack(rows)
        if e @ e < tol ** 2:
            return d.qpos[hand.hand_qpos].copy()
        dq = J.T @ np.linalg.solve(J @ J.T + 1e-8 * np.eye(len(e)), e)
        d.qpos[hand.hand_qpos] += dq
    raise RuntimeError(f"IK did not reach the fingertip targets (residual {np.linalg.norm(e):.2e} m)")


def holding_forces(hand: hand_mod.Hand, comp, f_n: float) -> np.ndarray:
    """Contact forces that hold the object: G^+ N_o plus f_n along every contact normal."""
    f = np.linalg.pinv(comp.G) @ comp.N_o
    f[0::hand.d_c] += f_n
    return f


def grasp_equilibrium(hand: hand_mod.Hand, spec: GraspSpec, rounds: int = 6, settle_s: float = 0.05):
    """Static grasp (qpos) and holding torques (ctrl) for the object at pose ``spec.x_o``.

    Returns
    -------
    qpos, ctrl : np.ndarray
    """
    m = hand.model
    d = mujoco.MjData(m)
    q = solve_ik(hand, spec.tips, spec.q_init)
    d.qpos[:] = m.qpos0
    d.qpos[hand.hand_qpos] = q
    hand.set_object_pose(spec.x_o, d)
    obj_q = d.qpos[hand.object_qpos].copy()
    for _ in range(rounds):
        mujoco.mj_forward(m, d)
        comp = composite_dynamics(hand, d)
        f = holding_forces(hand, comp, spec.f_n)
        tau = comp.J_h.T @ f + comp.N_h
        q_before = d.qpos[hand.hand_qpos].copy()
        d.ctrl[:] = tau
        for _ in range(int(settle_s / m.opt.timestep)):
            mujoco.mj_step(m, d)
            d.qpos[hand.object_qpos] = obj_q
            d.qvel[hand.object_dofs] = 0.0
        d.qvel[:] = 0.0
        if np.max(np.abs(d.qpos[hand.hand_qpos] - q_before)) < 1e-6:
            break
    mujoco.mj_forward(m, d)
    return d.qpos.copy(), d.ctrl.copy()


def write_keyframe(path: Path, qpos, ctrl, name: str = "grasp") -> None:
    """Replace the body of the model file's ``<keyframe>`` element with one key."""
    text = Path(path).read_text()
    fmt = lambda v: " ".join(f"{x:.10g}" for x in v)  # noqa: E731
    key = f'  <keyframe>\n    <key name="{name}" qpos="{fmt(qpos)}"\n         ctrl="{fmt(ctrl)}"/>\n  </keyframe>'
    new, n = re.subn(r"  <keyframe>.*?</keyframe>", key, text, flags=re.S)
    if n != 1:
        raise ValueError(f"{path} has no single <keyframe> element to replace")
    atomic_write(path, lambda p: p.write_text(new))


def main():
    for fname, spec in SPECS.items():
        path = hand_mod.MODELS / fname
        h = hand_mod.load(path)
        qpos, ctrl = grasp_equilibrium(h, spec)
        write_keyframe(path, qpos, ctrl)
        print(f"{fname}: qpos = {np.round(qpos, 6)}\n  holding torques (N m) = {np.round(ctrl, 4)}")


if __name__ == "__main__":
    main()
