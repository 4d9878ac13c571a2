"""Plots: one function per paper figure, each drawing from data in ``figures/data``.

Figures are saved as PNG and PDF (:func:`save`); axes carry units (mm and degrees on plots,
SI everywhere else).
"""
from __future__ import annotations

import textwrap
from dataclasses import dataclass
from pathlib import Path

import matplotlib
import matplotlib.pyplot as plt
import mujoco
import numpy as np
import pandas as pd
from matplotlib import colormaps
from matplotlib import colors as mcolors
from matplotlib.cm import ScalarMappable
from matplotlib.collections import PatchCollection
from matplotlib.patches import Patch, Rectangle

from dexlib.control import registry
from dexlib.experiments.comparison import ROWS, row_order
from dexlib.io.atomic import atomic_write
from dexlib.model import hand as hand_mod
from dexlib.model.trajectory import spectrum
from dexlib.paths import DATA, MODELS, output, shown
from dexlib.robust import freqresp
from dexlib.sim import POSE_2D, POSE_3D
from dexlib.sim.metrics import SETTLING_THRESHOLD

from . import diagrams
from .style import MIN_PRINT_PT, PRINT_WIDTH_IN, apply_style, check_print_size

CHANNELS_2D = ("X", "Y", "RZ")
CHANNELS_3D = ("X", "Y", "Z", "RX", "RY", "RZ")


def save(fig, stem: str, directory: str | Path | None = None) -> Path:
    """Write ``<directory>/<stem>.png`` and ``.pdf``; returns the PNG path.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
        The figure.
    stem : str
        The file name without suffix, ``figNN_<what>`` for a paper figure.
    directory : str or Path, optional
        Where it goes; by default ``paths.output()`` (``figures/`` under ``make``).

    Returns
    -------
    Path
        The PNG.

    Raises
    ------
    ValueError
        When some text would print below 8 pt (:func:`check_print_size`); nothing is written.
    """
    check_print_size(fig, stem)
    directory = output() if directory is None else Path(directory)
    png = directory / f"{stem}.png"
    atomic_write(png, lambda p: fig.savefig(p, dpi=150, bbox_inches="tight"))
    atomic_write(directory / f"{stem}.pdf",
                 lambda p: fig.savefig(p, bbox_inches="tight", metadata={"CreationDate": None}))
    return png


def fig08_d_lti(csv: str | Path = DATA / "fig08_d_lti.csv"):
    """Fig. 8: d_LTI of Eq. (20) along the reference motion, (a) in time (forces in N on the
    left, moments in N mm dashed on the right: the moment is a thousand times smaller), (b)
    its spectrum with the mean removed and a Hann window (the constant the move ends with would
    otherwise fill the lowest bins, and the record's ends would leak into every bin).

    Parameters
    ----------
    csv : str or Path
        The table of d_LTI along the motion (notebook 01's ``fig08_d_lti.csv``).

    Returns
    -------
    matplotlib.figure.Figure
        The figure.
    """
    df = pd.read_csv(csv)
    cols = [c for c in df.columns if c.startswith("d_LTI[")]
    labels = [("F_x", "N"), ("F_y", "N"), ("M_z", "N m")] if len(cols) == 3 else [(c, "") for c in cols]
    fig, ax = plt.subplots(1, 2, figsize=(PRINT_WIDTH_IN, 2.9))
    axr = ax[0].twinx()
    for k, (c, (lab, unit)) in enumerate(zip(cols, labels)):
        if unit == "N m":
            axr.plot(df["t"], 1e3 * df[c], ls="--", color=f"C{k}", label=f"{lab} [N mm]")
        else:
            ax[0].plot(df["t"], df[c], color=f"C{k}", label=f"{lab} [{unit}]" if unit else lab)
    ax[0].set_xlabel("time [s]")
    ax[0].set_ylabel("force [N]")
    axr.set_ylabel("moment [N mm], dashed")
    ax[0].set_title("(a) d_LTI along the reference motion")
    h1, l1 = ax[0].get_legend_handles_labels()
    h2, l2 = axr.get_legend_handles_labels()
    ax[0].legend(h1 + h2, l1 + l2, fontsize=MIN_PRINT_PT)
    X = df[cols].to_numpy()
    X = (X - X.mean(axis=0)) * np.hanning(len(X))[:, None]
    f, A = spectrum(df["t"].to_numpy(), X)
    for k, (lab, unit) in enumerate(labels):
        peak = A[1:, k].max()
        ax[1].semilogy(f[1:], A[1:, k] / peak if peak > 0 else A[1:, k] + 1e-16, color=f"C{k}", label=lab)
    ax[1].axvline(12.0, color="k", ls="--", lw=0.8, label="12 Hz (paper)")
    ax[1].set_xlim(0, 50)
    ax[1].set_xlabel("frequency [Hz]")
    ax[1].set_ylabel("amplitude / its peak")
    ax[1].set_title("(b) spectrum (mean removed, Hann window)")
    ax[1].legend(fontsize=MIN_PRINT_PT)
    fig.tight_layout(w_pad=2.0)
    return fig


def plot_weights(W: dict, ax=None, omega=None):
    """Magnitude of each channel of each weighting function (Eq. 18) against frequency.

    Parameters
    ----------
    W : dict
        Name -> weighting function (a python-control system).
    ax : sequence of matplotlib.axes.Axes, optional
        One per weighting function (default: a new figure).
    omega : numpy.ndarray, optional
        Frequencies, rad/s.

    Returns
    -------
    sequence of matplotlib.axes.Axes
        The axes drawn on, one per weighting function.
    """
    omega = np.logspace(-4, 5, 400) if omega is None else omega
    if ax is None:
        ncols = min(len(W), 2)
        _, ax = plt.subplots(-(-len(W) // ncols), ncols, figsize=(PRINT_WIDTH_IN, 2.3 * -(-len(W) // ncols)),
                             squeeze=False)
        ax = ax.ravel()
    for a, (name, Wk) in zip(ax, W.items()):
        H = np.array([np.abs(np.diag(np.atleast_2d(Wk(1j * w)))) for w in omega])
        for i in range(H.shape[1]):
            a.loglog(omega, H[:, i], label=f"channel {i + 1}")
        a.set_title(name)
        a.set_xlabel("frequency [rad/s]")
        a.set_ylabel("magnitude [-]")
        a.grid(True, which="both", lw=0.3)
    ax[0].legend()
    return ax


def plot_pose_response(t, y, ref, ax=None, title: str = "", channels=CHANNELS_2D):
    """Pose response: translations in mm, rotations in degrees.

    Parameters
    ----------
    t : numpy.ndarray
        Time, s.
    y, ref : numpy.ndarray
        The pose and its reference per time (m, rad), one column per channel.
    ax : sequence of matplotlib.axes.Axes, optional
        One per channel (default: a new figure).
    title : str
        The axes' title.
    channels : sequence of str
        The channels' names (a name starting with R is a rotation).

    Returns
    -------
    sequence of matplotlib.axes.Axes
        The axes drawn on, one per channel.
    """
    y, ref = np.asarray(y), np.broadcast_to(np.asarray(ref), np.shape(y))
    if ax is None:
        _, ax = plt.subplots(1, len(channels), figsize=(PRINT_WIDTH_IN, 2.3))
    for k, (a, ch) in enumerate(zip(ax, channels)):
        rot = ch.startswith("R")
        s = np.rad2deg(1.0) if rot else 1e3
        a.plot(t, y[:, k] * s)
        a.plot(t, ref[:, k] * s, "k--", lw=0.8)
        a.set_xlabel("time [s]")
        a.set_ylabel(f"{ch} [{'deg' if rot else 'mm'}]")
    if title:
        ax[0].set_title(title, loc="left")
    return ax


def plot_mu(omega, upper, lower=None, ax=None, label: str = "mu", title: str = ""):
    """Bounds of mu against frequency (omega = 0 drawn at the left edge).

    Parameters
    ----------
    omega : numpy.ndarray
        Frequencies, rad/s.
    upper : numpy.ndarray
        The upper bound per frequency.
    lower : numpy.ndarray, optional
        The lower bound per frequency.
    ax : matplotlib.axes.Axes, optional
        Where to draw (default: a new figure).
    label : str
        The legend's name of the bound.
    title : str
        The axes' title.

    Returns
    -------
    matplotlib.axes.Axes
        The axes drawn on.
    """
    omega = np.asarray(omega, float)
    w = np.where(omega > 0, omega, np.nan)
    if ax is None:
        _, ax = plt.subplots(figsize=(6, 3.4))
    ax.semilogx(w, upper, label=f"{label} upper bound")
    if lower is not None:
        ax.semilogx(w, lower, "--", label=f"{label} lower bound")
    return _frequency_axes(ax, "mu [-]", title)


def plot_dscales(omega, dscales, fits, names, ax=None, title: str = ""):
    """D-scales found by the mu upper bound (sqrt of the z^H D z scalings) and their fits.

    Parameters
    ----------
    omega : numpy.ndarray
        Frequencies, rad/s.
    dscales : numpy.ndarray
        The scalings per frequency and block.
    fits : list of control.StateSpace
        The fitted D_i(s).
    names : list of str
        The blocks' names.
    ax : matplotlib.axes.Axes, optional
        Where to draw (default: a new figure).
    title : str
        The axes' title.

    Returns
    -------
    matplotlib.axes.Axes
        The axes drawn on.
    """
    omega = np.asarray(omega, float)
    k = omega > 0
    if ax is None:
        _, ax = plt.subplots(figsize=(6, 3.4))
    for i, name in enumerate(names):
        line, = ax.loglog(omega[k], np.sqrt(dscales[k, i]), ".", ms=3, label=f"D {name} (data)")
        if fits:
            H = np.abs(freqresp(fits[i], omega[k])[:, 0, 0])
            ax.loglog(omega[k], H, "-", color=line.get_color(), label=f"D {name} (fit)")
    return _frequency_axes(ax, "|D(j omega)| [-]", title)


def _frequency_axes(ax, ylabel: str, title: str):
    """A frequency plot's labels, grid, legend below and title."""
    ax.set_xlabel("frequency [rad/s]")
    ax.set_ylabel(ylabel)
    ax.grid(True, which="both", lw=0.3)
    legend_below(ax, *ax.get_legend_handles_labels(), ncol=2)
    if title:
        ax.set_title(title)
    return ax


def fig_dk_iterate(dk, names, title: str = "this run's best D-K iterate"):
    """A D-K iterate: (a) its robust-performance mu over frequency, (b) its D-scales and their
    fits.

    Parameters
    ----------
    dk : dexlib.robust.DKResult
        The iteration's result (``omega``, ``mu_upper``, ``dscales``, ``fits``).
    names : list of str
        The uncertainty blocks' names, one per D-scale.
    title : str
        What the iterate is.

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig, ax = plt.subplots(2, 1, figsize=(PRINT_WIDTH_IN, 5.6))
    plot_mu(dk.omega, dk.mu_upper, ax=ax[0], label="robust performance mu (complex D-scales)",
            title=f"(a) {title}: robust performance mu")
    plot_dscales(dk.omega, dk.dscales, dk.fits, names, ax=ax[1], title="(b) its D-scales and their 2nd-order fits")
    fig.tight_layout()
    return fig


def fig_robstab_mu(mu, complex_mu, margin, title: str):
    """Real mu on the grid beside the complex upper bound, and robstab's crossing between grid
    points (real mu jumps in frequency: a grid alone misses its peak).

    Parameters
    ----------
    mu : dexlib.robust.MuResult
        ``mussv`` of the loop with its real blocks.
    complex_mu : dexlib.robust.MuResult
        The same loop with the blocks complex (upper bound).
    margin : dexlib.robust.RobstabResult
        ``robstab`` of the loop.
    title : str
        The figure's title.

    Returns
    -------
    matplotlib.figure.Figure
    """
    ax = plot_mu(mu.omega, mu.upper, mu.lower, label="real mu on the grid:")
    ax.semilogx(np.where(mu.omega > 0, mu.omega, np.nan), complex_mu.upper, ":", label="complex mu upper bound")
    ax.plot([margin.critical_frequency], [1 / margin.upper], "r*", ms=10,
            label=f"real mu at the crossing between grid points (robstab: 1 / {margin.upper:.3f})")
    legend_below(ax, *ax.get_legend_handles_labels(), ncol=2)
    ax.set_title(title)
    return ax.figure


def fig_tuning_sweeps(designs: dict):
    """Notebook 02's sweeps (:func:`dexlib.experiments.tuning.sweep_table`'s designs): per swept parameter
    a row, the X channel of the nominal step response (mm) and the control signal u_X.

    Parameters
    ----------
    designs : dict
        Swept parameter -> its designs, as :func:`dexlib.experiments.tuning.sweep_table` gives them.

    Returns
    -------
    matplotlib.figure.Figure
        The figure.
    """
    fig, ax = plt.subplots(len(designs), 2, figsize=(PRINT_WIDTH_IN, 1.75 * len(designs) + 0.3), squeeze=False,
                           sharex=True)
    for k, ((wname, field), pairs) in enumerate(designs.items()):
        for v, des in pairs:
            ax[k, 0].plot(des.t, des.y[:, 0] * 1e3)
            ax[k, 1].plot(des.t, des.u[:, 0], label=f"{field} = {v:.3g}")
        ax[k, 0].set_ylabel("X [mm]")
        ax[k, 1].set_ylabel("u_X [m/s^2]")
        ax[k, 0].set_title(f"{wname}, {field}: X response", loc="left")
        ax[k, 1].set_title(f"{wname}, {field}: control signal", loc="left")
        ax[k, 1].legend(loc="center left", bbox_to_anchor=(1.02, 0.5), frameon=False)    # off the data
    for a in ax[-1]:
        a.set_xlabel("time [s]")
    fig.tight_layout()
    return fig


def align_zeros(a, b) -> None:
    """Set the y-limits of two twin axes so that their zeros sit at the same height: each axis
    is scaled by its largest extent, and both take the largest negative and the largest positive
    share, so that neither spans more than twice its data.

    Parameters
    ----------
    a, b : matplotlib.axes.Axes
        The twin axes.
    """
    ext, norm = [], []
    for x in (a, b):
        lo, hi = x.get_ylim()
        lo, hi = min(lo, 0.0), max(hi, 0.0)
        m = max(-lo, hi) or 1.0
        ext.append(m)
        norm.append((lo / m, hi / m))
    L, H = min(n[0] for n in norm), max(n[1] for n in norm)
    for x, m in zip((a, b), ext):
        x.set_ylim(L * m, H * m)


def legend_below(a, handles, labels, ncol: int = 3) -> None:
    """A legend under the axes, off the data.

    Parameters
    ----------
    a : matplotlib.axes.Axes
        The axes.
    handles, labels : list
        What the legend shows.
    ncol : int
        Its columns.
    """
    a.legend(handles, labels, fontsize=MIN_PRINT_PT, loc="upper center", bbox_to_anchor=(0.5, -0.34), ncol=ncol,
             frameon=False, handlelength=1.5, columnspacing=0.8)


def fig_run(df: pd.DataFrame, title: str = "", t_max: float | None = None):
    """The paper's panel layout for one run (Figs. 6, 7, 9-12): (a) pose errors, (b) desired
    wrench on the object, with the true composite gravity dashed, (c) the measured wrench on
    the object (analysis sensor).  Positions in mm and forces in N on the left axes,
    orientations in degrees and moments in N mm on the right.  Planar or 3D, from the
    columns present.

    Parameters
    ----------
    df : pandas.DataFrame
        A run (:func:`dexlib.sim.run`'s ``df``).
    title : str
        The figure's title.
    t_max : float, optional
        The end of the time axis, s (default: the run's).

    Returns
    -------
    matplotlib.figure.Figure
        The figure.
    """
    planar = "theta" in df.columns
    t = df["t"].to_numpy()
    fig, ax = plt.subplots(1, 3, figsize=(PRINT_WIDTH_IN, 3.4))
    twins = [_pose_error_panel(ax[0], df, planar)]
    for a, measured, name in ((ax[1], False, "(b) desired wrench"), (ax[2], True, "(c) measured wrench")):
        twins.append(_wrench_panel(a, df, planar, measured, name))
    for a in ax:
        a.set_xlabel("time [s]")
        a.grid(True, lw=0.3)
        if t_max is not None:
            a.set_xlim(0, t_max)
    for a, b in twins:
        align_zeros(a, b)
    if t_max is not None and t[-1] < t_max - 1e-9:
        title = f"{title} (the run ends at {t[-1]:.2f} s)"
    if title:
        fig.suptitle(title)
    # room between the panels for each twin axis's label and the next panel's
    fig.tight_layout(w_pad=2.5)
    return fig


def _twin(a):
    """A twin y axis of ``a``, drawn under it: ``a``'s lines (the forces, the translations)
    stay on top of the twin's (the moments, the rotations)."""
    ar = a.twinx()
    a.set_zorder(ar.get_zorder() + 1)
    a.patch.set_visible(False)
    return ar


def _twin_legend(a, ar) -> None:
    """One legend below ``a`` for the lines of ``a`` and of its twin ``ar``."""
    h1, l1 = a.get_legend_handles_labels()
    h2, l2 = ar.get_legend_handles_labels()
    legend_below(a, h1 + h2, l1 + l2, ncol=2)


def _pose_error_panel(a, df: pd.DataFrame, planar: bool) -> tuple:
    """Panel (a) of :func:`fig_run`: position errors (mm) on ``a``, orientation errors (deg,
    dashed) on its twin, with the settling bands; returns the two axes."""
    trans = ["x", "y"] if planar else ["x", "y", "z"]
    rots = ["theta"] if planar else ["rx", "ry", "rz"]
    t = df["t"].to_numpy()
    ar = _twin(a)
    for i, p in enumerate(trans):
        a.plot(t, 1e3 * (df[p] - df[f"{p}_ref"]), color=f"C{i}", label=f"{p.upper()} [mm]")
    for i, p in enumerate(rots):
        name = "RZ" if p == "theta" else p.upper()
        ar.plot(t, np.rad2deg(df[p] - df[f"{p}_ref"]), ls="--", color=f"C{i + 3}", label=f"{name} [deg]")
    _settling_bands(a, df, trans, 1e3, 0)
    _settling_bands(ar, df, rots, np.rad2deg(1.0), 3)
    a.set_ylabel("position error [mm]")
    ar.set_ylabel("orient. error [deg], dashed")
    a.set_title("(a) pose error")
    _twin_legend(a, ar)
    return a, ar


def _wrench_panel(a, df: pd.DataFrame, planar: bool, measured: bool, name: str) -> tuple:
    """Panel (b) (desired, with the true composite gravity dotted) or (c) (``measured``) of
    :func:`fig_run`: forces (N) on ``a``, moments (N mm, dashed) on its twin; returns the two
    axes."""
    forces = ["F_x", "F_y"] if planar else ["F_x", "F_y", "F_z"]
    moments = ["M_z"] if planar else ["M_x", "M_y", "M_z"]
    g = "y" if planar else "z"
    t = df["t"].to_numpy()
    ar = _twin(a)
    for i, c in enumerate(forces):
        a.plot(t, df[c.replace("_", "m_", 1) if measured else c], color=f"C{i}", label=c)
    if not measured:
        a.plot(t, df[f"N_true_{g}"], ":", color="k", lw=1.5, label=f"true composite gravity ({g})")
    for i, c in enumerate(moments):
        ar.plot(t, 1e3 * df[c.replace("_", "m_", 1) if measured else c], ls="--", lw=0.7, alpha=0.7,
                color=f"C{i + 3}", label=c)
    ar.set_ylabel("moment [N mm], dashed")
    a.set_ylabel("force [N]")
    a.set_title(name)
    _twin_legend(a, ar)
    return a, ar


def _settling_bands(ax, df: pd.DataFrame, names, scale: float, color0: int) -> None:
    """Footnote 1's band about zero error, 5% of each channel's step (reference at the end
    minus the pose at the start), drawn dotted in the channel's colour, so that a settling
    time can be read off the figure; channels that do not move get none."""
    for i, p in enumerate(names):
        step = abs(float(df[f"{p}_ref"].iloc[-1]) - float(df[p].iloc[0]))
        if step > 0:
            for sign in (-1, 1):
                ax.axhline(sign * SETTLING_THRESHOLD * step * scale, color=f"C{i + color0}", ls=":", lw=0.6)


def _crop(img, crop):
    """The (top, bottom, left, right) fractions ``crop`` of an image, as a copy."""
    H, W = img.shape[:2]
    return img[int(crop[0] * H):int(crop[1] * H), int(crop[2] * W):int(crop[3] * W)].copy()


#: The goal pose's ghost: translucent green.
GHOST_RGBA = np.array([0.1, 0.9, 0.2, 0.35], dtype=np.float32)


def add_ghost(scene: mujoco.MjvScene, gtype: int, size, pos, mat) -> bool:
    """Append a translucent decoration geom to ``scene`` (False when the scene is full).

    ``mjv_initGeom`` leaves ``category``, ``objtype``, ``objid``, ``segid``, ``transparent``
    and ``camdist`` as the scene's buffer held them, and the buffer is not cleared between
    renders or at allocation; those fields decide the transparent pass and its order, so each
    is set here and the frame depends on the pose alone.

    Parameters
    ----------
    scene : mujoco.MjvScene
        The scene, after ``update_scene``.
    gtype : int
        The geom's ``mjtGeom`` type.
    size, pos, mat : array_like
        Its size (3), position (3, m) and rotation matrix (9).

    Returns
    -------
    bool
        Whether the geom was added.
    """
    if scene.ngeom >= scene.maxgeom:
        return False
    g = scene.geoms[scene.ngeom]
    mujoco.mjv_initGeom(g, gtype, size, pos, mat, GHOST_RGBA)
    g.category = mujoco.mjtCatBit.mjCAT_DECOR
    g.objtype = mujoco.mjtObj.mjOBJ_UNKNOWN
    g.objid = -1
    g.segid = -1
    g.transparent = 1
    g.camdist = 0.0
    g.castshadow = 0  # a goal marker, not a body: it shades nothing
    scene.ngeom += 1
    return True


@dataclass(frozen=True)
class View:
    """What an offscreen render shows.

    Attributes
    ----------
    model : str
        The hand's MuJoCo model, a file in ``models/``.
    camera : str
        The model's camera.
    size : tuple of int
        (height, width) of the image, pixels.
    crop : tuple of float
        (top, bottom, left, right) fractions of the image kept.
    """

    model: str = "planar_hand.xml"
    camera: str = "front"
    size: tuple[int, int] = (480, 640)
    crop: tuple[float, float, float, float] = (0.28, 0.78, 0.22, 0.78)


#: An animation's view: the planar hand at half the frames' resolution.
ANIMATION = View(size=(240, 320))


def _goal_ghosts(h: hand_mod.Hand, df: pd.DataFrame, pose: list[str]) -> list[tuple]:
    """The object's geoms at the goal pose (the reference's last value), as
    (type, size, position, rotation) for :func:`add_ghost`."""
    dg = h.reset(data=mujoco.MjData(h.model))
    h.set_object_pose(df[[f"{p}_ref" for p in pose]].iloc[-1].to_numpy(), dg)
    mujoco.mj_kinematics(h.model, dg)
    return [(int(h.model.geom_type[g]), h.model.geom_size[g].copy(), dg.geom_xpos[g].copy(),
             dg.geom_xmat[g].copy()) for g in h.object_geoms]


def render_frames(df: pd.DataFrame, times, view: View = View(), goal: bool = True) -> list[np.ndarray]:
    """Offscreen MuJoCo renders of a run's configurations at ``times`` (s), from the joint
    angles and object pose logged in its CSV (kinematics only, no simulation).  Needs
    ``MUJOCO_GL=egl`` (or osmesa) without a screen.  With ``goal`` the object at the goal pose
    (the reference's last value) is drawn as a translucent green ghost.

    Parameters
    ----------
    df : pandas.DataFrame
        A run with its logged configuration (``q_*`` and the pose).
    times : sequence of float
        When, s.
    view : View
        The model, camera, image size and crop.
    goal : bool
        Draw the goal pose as a ghost.

    Returns
    -------
    list of numpy.ndarray
        One RGB image per time.
    """
    h = hand_mod.load(MODELS / view.model)
    d = h.reset()
    q_cols = [c for c in df.columns if c.startswith("q_")]
    pose = list(POSE_2D if h.planar else POSE_3D)
    ghosts = _goal_ghosts(h, df, pose) if goal else []
    r = mujoco.Renderer(h.model, *view.size)
    frames = []
    tt = df["t"].to_numpy()
    for t in times:
        k = int(np.argmin(np.abs(tt - t)))
        d.qpos[h.hand_qpos] = df[q_cols].iloc[k].to_numpy()
        h.set_object_pose(df[pose].iloc[k].to_numpy(), d)
        mujoco.mj_forward(h.model, d)
        r.update_scene(d, camera=view.camera)
        for ghost in ghosts:
            add_ghost(r.scene, *ghost)
        frames.append(_crop(r.render(), view.crop))
    r.close()
    return frames


def fig_strip(frames, times, title: str = ""):
    """A strip of rendered frames, each labelled with its time (Fig. 5).

    Parameters
    ----------
    frames : list of numpy.ndarray
        The images (:func:`render_frames`).
    times : sequence of float
        Their times, s.
    title : str
        The figure's title.

    Returns
    -------
    matplotlib.figure.Figure
        The figure.
    """
    w = min(PRINT_WIDTH_IN, 1.6 * len(frames))
    h0, w0 = frames[0].shape[:2]
    fig, ax = plt.subplots(1, len(frames), figsize=(w, w / len(frames) * h0 / w0 + 0.6))
    for a, img, t in zip(np.atleast_1d(ax), frames, times):
        a.imshow(img)
        a.set_title(f"t = {t:g} s", fontsize=MIN_PRINT_PT)
        a.axis("off")
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    return fig


def fig04_hands():
    """Fig. 4: offscreen renders of the 3D hand (left) and the planar hand (right) holding the
    object in their ``grasp`` keyframes.

    Returns
    -------
    matplotlib.figure.Figure
        The figure.
    """
    imgs = []
    for path, cam, crop in ((hand_mod.HAND_3D, "oblique", (0.05, 0.95, 0.1, 0.9)),
                            (hand_mod.PLANAR_HAND, "front", (0.2, 0.8, 0.12, 0.88))):
        h = hand_mod.load(path)
        d = h.reset()
        r = mujoco.Renderer(h.model, 480, 640)
        r.update_scene(d, camera=cam)
        imgs.append(_crop(r.render(), crop))
        r.close()
    fig, ax = plt.subplots(1, 2, figsize=(PRINT_WIDTH_IN, 2.9))
    for a, img, title in zip(ax, imgs, ("(a) 3D hand: 4 fingers, 12 DOF\n(J1, J2, J3 each)",
                                        "(b) planar hand: 2 fingers, 4 DOF\n(J1, J2 each)")):
        a.imshow(img)
        a.set_title(title)
        a.axis("off")
    fig.suptitle("Fig. 4: the two hand models (MuJoCo), holding the 0.5 kg object")
    fig.tight_layout()
    return fig


def save_animation(df: pd.DataFrame, stem: str, view: View = ANIMATION, t_end: float = 2.0,
                   fps: int = 20, directory: str | Path | None = None) -> Path:
    """A GIF of a run (``<directory>/<stem>.gif``, ``paths.output()`` by default) from its logged
    configurations, rendered offscreen at ``fps`` frames per second of simulated time up to
    ``t_end``, looping.

    Parameters
    ----------
    df : pandas.DataFrame
        A run with its logged configuration.
    stem : str
        The file's name without ``.gif``.
    view : View
        The model, camera, image size and crop (:data:`ANIMATION` by default).
    t_end : float
        The last simulated time shown, s.
    fps : int
        Frames per second of simulated time.
    directory : str or Path, optional
        Where to write (default: ``paths.output()``).

    Returns
    -------
    pathlib.Path
        The GIF written.
    """
    import imageio.v3 as iio  # optional: only animations need imageio
    frames = render_frames(df, np.arange(0.0, t_end + 1e-9, 1.0 / fps), view)
    directory = output() if directory is None else Path(directory)
    return atomic_write(directory / f"{stem}.gif",
                        lambda p: iio.imwrite(p, np.stack(frames), duration=1000.0 / fps, loop=0))


def main() -> None:
    """``python -m dexlib.figures``: the figures drawn from code and models alone (Figs. 1-4)."""
    matplotlib.use("Agg")
    apply_style()
    for spec, stem in ((diagrams.FIG1, "fig01_framework"), (diagrams.FIG2, "fig02_generalized_plant"),
                       (diagrams.FIG3, "fig03_closed_loop_lft")):
        print(shown(save(diagrams.draw(spec), stem)))
    print(shown(save(fig04_hands(), "fig04_hands")))


def _wrap(title: str, width: int = 30) -> str:
    """A panel title in lines that fit a third of the print width at 8 pt."""
    return "\n".join(textwrap.wrap(title, width))


#: colours of the failure statuses in the heat maps (settled runs: the viridis scale)
STATUS_STYLE = {"not settled": ("0.85", ""), "hit_palm": ("#d62728", "//"), "dropped": ("#ff7f0e", "\\\\"),
                "saturated": ("#9467bd", "xx"), "qp_failed": ("#8c564b", ".."), "nan": ("k", ""),
                "singular": ("#e377c2", "++")}


def fig_robustness(grids: dict, column: str = "settling_time_s", vmax: float = 6.0, ncols: int = 3):
    """Robustness grids as mass x MoI heat maps, one panel per controller row, ``ncols`` panels
    a row, one block of rows per grid (``grids``: title -> summary DataFrame of
    :func:`dexlib.experiments.comparison.run_many`). The colour is ``column`` (s); failed runs are filled
    with their status's colour and hatch, runs that never settle light grey (legend: only the
    statuses present).

    Parameters
    ----------
    grids : dict
        Title -> summary DataFrame.
    column : str
        The settling-time column shown (s).
    vmax : float
        The top of the colour scale, s.
    ncols : int
        Panels per row.

    Returns
    -------
    matplotlib.figure.Figure
        The figure.
    """
    rows = row_order(k for g in grids.values() for k in g["row"])
    per = -(-len(rows) // ncols)
    fig, axes = plt.subplots(per * len(grids), ncols, figsize=(PRINT_WIDTH_IN, 1.9 * per * len(grids) + 1.4),
                             squeeze=False)
    im, seen = None, set()
    for gi, (title, g) in enumerate(grids.items()):
        masses, mois = sorted(set(g["mass_scale"])), sorted(set(g["moi_scale"]))
        by = g.set_index(["row", "mass_scale", "moi_scale"])
        for ri in range(per * ncols):
            ax = axes[gi * per + ri // ncols, ri % ncols]
            if ri >= len(rows):
                ax.axis("off")
                continue
            k = rows[ri]
            Z = np.full((len(mois), len(masses)), np.nan)
            for a, m in enumerate(masses):
                for b, i in enumerate(mois):
                    if (k, m, i) not in by.index:
                        continue
                    r = by.loc[(k, m, i)]
                    st = r["status"] if r["status"] != "ok" else ("ok" if np.isfinite(r[column]) else "not settled")
                    if st == "ok":
                        Z[b, a] = r[column]
                        ax.text(a, b, f"{r[column]:.2f}", ha="center", va="center", fontsize=MIN_PRINT_PT,
                                color="k" if r[column] > 0.5 * vmax else "w")
                    else:
                        seen.add(st)
                        c, h = STATUS_STYLE.get(st, ("0.5", ""))
                        ax.add_patch(Rectangle((a - 0.5, b - 0.5), 1, 1, facecolor=c, hatch=h, edgecolor="w", lw=0.5))
            im = ax.imshow(Z, cmap="viridis", vmin=0, vmax=vmax, origin="lower", aspect="auto")
            ax.set_xticks(range(len(masses)), [f"{100 * (m - 1):+.0f}" for m in masses], fontsize=8)
            ax.set_yticks(range(len(mois)), [f"{100 * (i - 1):+.0f}" for i in mois], fontsize=8)
            ax.set_title(_wrap(ROWS[k][0] if k in ROWS else k), fontsize=8)
            ax.set_xlabel("mass change [%]", fontsize=8)
            if ri % ncols == 0:
                ax.set_ylabel(f"{title}\nMoI change [%]", fontsize=8)
    handles = [Patch(facecolor=c, hatch=h, edgecolor="w", label=s.replace("_", " "))
               for s, (c, h) in STATUS_STYLE.items() if s in seen]
    fig.legend(handles=handles, loc="lower center", ncol=max(1, len(handles)), fontsize=8, frameon=False)
    what = "maximum settling time over x, y, theta" if column == "settling_time_s" else \
        f"{column.removeprefix('settling_').removesuffix('_s')} settling time"
    fig.suptitle(f"Robustness grid: {what} (6 s runs)", fontsize=10)
    fig.tight_layout(rect=(0, 0.04, 0.9, 0.98))
    cax = fig.add_axes((0.92, 0.25, 0.015, 0.5))
    fig.colorbar(im, cax=cax).set_label(f"{what} [s]", fontsize=8)
    return fig


def fig_disturbance(panels: dict, title: str = "", band=None):
    """Deviation of the held object from its pose under the external wrench: y (mm) and theta
    (deg) against time, one row of panels per kind of wrench (``panels``: its title -> {label:
    run DataFrame}), one line per run; ``band`` (y in m, theta in rad): the recovery band,
    dotted.

    Parameters
    ----------
    panels : dict
        Title -> {label: run DataFrame}.
    title : str
        The figure's title.
    band : tuple, optional
        The recovery band (y in m, theta in rad).

    Returns
    -------
    matplotlib.figure.Figure
        The figure.
    """
    fig, ax = plt.subplots(len(panels), 2, figsize=(PRINT_WIDTH_IN, 2.4 * len(panels) + 0.6), squeeze=False)
    styles = ["-", "--", "-.", ":", (0, (5, 1))]
    for r, (kind, runs) in enumerate(panels.items()):
        for j, (label, df) in enumerate(runs.items()):
            kw = dict(color=f"C{j}", ls=styles[j % len(styles)], lw=1.6 if j == 0 else 1.2, label=label)
            ax[r, 0].plot(df["t"], 1e3 * (df["y"] - df["y_ref"]), **kw)
            ax[r, 1].plot(df["t"], np.rad2deg(df["theta"] - df["theta_ref"]), **kw)
        if band is not None:
            for a, v in ((ax[r, 0], 1e3 * band[0]), (ax[r, 1], np.rad2deg(band[1]))):
                for sign in (-1, 1):
                    a.axhline(sign * v, color="k", ls=":", lw=0.7)
        ax[r, 0].set_ylabel("y deviation [mm]")
        ax[r, 1].set_ylabel("theta deviation [deg]")
        for a in ax[r]:
            a.set_title(kind, fontsize=9)
    for a in ax.ravel():
        a.set_xlabel("time [s]")
        a.grid(True, lw=0.3)
    h, l = ax[0, 0].get_legend_handles_labels()
    fig.legend(h, l, loc="lower center", ncol=min(len(l), 3), fontsize=8, frameon=False)
    if title:
        fig.suptitle(title)
    fig.tight_layout(rect=(0, 0.1, 1, 1))
    return fig


#: what the atlas's heat maps can show: column -> (title, unit label, factor, colour map)
ATLAS_COLUMNS = {"settling_time_s": ("maximum settling time over the channels", "s", 1.0, "viridis"),
                 "settling_theta_s": ("theta settling time", "s", 1.0, "viridis"),
                 "slip_max_m": ("largest accumulated fingertip slip", "mm", 1e3, "magma"),
                 "peak_tau_Nm": ("peak joint torque", "N m", 1.0, "cividis")}


def fig_atlas(rows: pd.DataFrame, column: str = "settling_time_s", title: str = "", boxes: dict | None = None,
              ncols: int = 3, vmax: float | None = None):
    """The atlas's mass x MoI heat maps, one panel per controller (its registry label), the axes
    read from the data.  ``column`` of :data:`ATLAS_COLUMNS` colours the runs that finished
    (settling times: those that settled; finished runs that never settle light grey), or
    ``"status"``: every run by how it ended.  Failed runs get their status's colour
    (:data:`STATUS_STYLE`).  ``boxes``: label -> (mass_lo, mass_hi, moi_lo, moi_hi) in scales,
    drawn as outlines (the first solid white, the others dashed black).  Each panel is one
    RGBA image (no patch per cell), so a 13 x 9 map of ten controllers draws in a second.

    Parameters
    ----------
    rows : pandas.DataFrame
        The atlas's rows (:func:`dexlib.experiments.atlas.sweep`).
    column : str
        What colours the cells (above).
    title : str
        The figure's title.
    boxes : dict, optional
        Outlines to draw (above).
    ncols : int
        Panels per row.
    vmax : float, optional
        The top of the colour scale (default: the largest value shown).

    Returns
    -------
    matplotlib.figure.Figure
        The figure.
    """
    ctrls = [c for c in registry.names() if c in set(rows["controller"])]
    nrows = -(-len(ctrls) // ncols)
    fig, axes = plt.subplots(nrows, ncols, figsize=(PRINT_WIDTH_IN, 2.0 * nrows + 1.0), squeeze=False)
    grid, colour = _AtlasGrid.of(rows), _AtlasColour.of(rows, column, vmax)
    seen = set()
    for k in range(nrows * ncols):
        ax = axes[k // ncols, k % ncols]
        if k >= len(ctrls):
            ax.axis("off")
            continue
        c = ctrls[k]
        _atlas_cells(ax, rows[rows["controller"] == c], grid, colour, seen)
        _atlas_boxes(ax, boxes)
        ax.set_xlim(*grid.extent[:2])
        ax.set_ylim(*grid.extent[2:])
        ax.set_title(_wrap(registry.get(c).label), fontsize=8)
        ax.set_xlabel("mass change [%]", fontsize=8)
        if k % ncols == 0:
            ax.set_ylabel("MoI change [%]", fontsize=8)
    _atlas_legend(fig, seen, boxes)
    fig.suptitle(title or f"Robustness atlas: {colour.name}", fontsize=10)
    fig.tight_layout(rect=(0, 0.06, 0.86 if column != "status" else 1.0, 0.97))
    if column != "status":     # inside the print width, with its label
        cax = fig.add_axes((0.87, 0.25, 0.012, 0.5))
        fig.colorbar(ScalarMappable(colour.norm, colour.cmap), cax=cax).set_label(
            f"{colour.name} [{colour.unit}]", fontsize=8)
    return fig


#: The colour of each way a run ended in the atlas's maps: settled, or a status of
#: :data:`STATUS_STYLE`.
ATLAS_STYLE = {"settled": "#2ca02c", **{k: v[0] for k, v in STATUS_STYLE.items()}}


@dataclass(frozen=True, eq=False)       # no ==: the fields are arrays
class _AtlasGrid:
    """The mass x MoI grid of the atlas's maps, read from the rows: the scales, the cell
    centres in % change (``xs``, ``ys``) and the cells' width and height (``dx``, ``dy``)."""

    masses: list
    mois: list
    xs: np.ndarray
    ys: np.ndarray
    dx: float
    dy: float

    @classmethod
    def of(cls, rows: pd.DataFrame) -> _AtlasGrid:
        masses, mois = sorted(set(rows["mass_scale"])), sorted(set(rows["moi_scale"]))
        xs, ys = 100 * (np.array(masses) - 1), 100 * (np.array(mois) - 1)
        dx = np.diff(xs).min() if len(xs) > 1 else 10.0
        dy = np.diff(ys).min() if len(ys) > 1 else 10.0
        return cls(masses, mois, xs, ys, dx, dy)

    @property
    def extent(self) -> tuple:
        """(left, right, bottom, top) of the map, cell edges included."""
        return (self.xs[0] - self.dx / 2, self.xs[-1] + self.dx / 2, self.ys[0] - self.dy / 2,
                self.ys[-1] + self.dy / 2)


@dataclass(frozen=True)
class _AtlasColour:
    """How the atlas's cells are coloured: by ``column`` (its title, unit and factor of
    :data:`ATLAS_COLUMNS`, on ``cmap`` over ``norm``) or, for ``"status"``, by how each run ended."""

    column: str
    name: str
    unit: str
    f: float
    cmap: object
    norm: object

    @classmethod
    def of(cls, rows: pd.DataFrame, column: str, vmax: float | None) -> _AtlasColour:
        name, unit, f, cmap_name = ATLAS_COLUMNS.get(column, ("end status", "", 1.0, "viridis"))
        vals = rows[column].astype(float) * f if column != "status" else pd.Series(dtype=float)
        fin = vals[np.isfinite(vals)] if len(vals) else vals
        top = vmax if vmax is not None else (float(fin.max()) if len(fin) else 1.0)
        return cls(column, name, unit, f, colormaps[cmap_name], mcolors.Normalize(0.0, top))

    def cell(self, r) -> tuple:
        """A run's (status shown, RGBA): the status None for a run coloured by its value."""
        column, st = self.column, r["status"]
        settle = column.startswith("settling_")
        if st == "ok" and (column == "status" or settle) and not np.isfinite(r["settling_time_s"] if column == "status"
                                                                          else r[column]):
            st = "not settled"
        if st == "ok" and column != "status":
            return None, self.cmap(self.norm(float(r[column]) * self.f))
        st = "settled" if st == "ok" else st
        return st, mcolors.to_rgba(ATLAS_STYLE.get(st, "0.5"))


def _atlas_cells(ax, rows: pd.DataFrame, grid: _AtlasGrid, colour: _AtlasColour, seen: set) -> None:
    """One controller's map: its runs as one RGBA image (no patch per cell), failed runs
    hatched by status (one collection per status, as :func:`fig_robustness`); the statuses
    shown are added to ``seen``."""
    mi, ii = {m: a for a, m in enumerate(grid.masses)}, {i: b for b, i in enumerate(grid.mois)}
    img = np.ones((len(grid.mois), len(grid.masses), 4))
    hatched = {}          # status -> cell centres
    for _, r in rows.iterrows():
        st, rgba = colour.cell(r)
        if st is not None:
            seen.add(st)
            if STATUS_STYLE.get(st, ("", ""))[1]:
                hatched.setdefault(st, []).append((100 * (r["mass_scale"] - 1), 100 * (r["moi_scale"] - 1)))
        img[ii[r["moi_scale"]], mi[r["mass_scale"]]] = rgba
    ax.imshow(img, origin="lower", aspect="auto", interpolation="nearest", extent=grid.extent)
    dx, dy = grid.dx, grid.dy
    for st, cells in hatched.items():
        ax.add_collection(PatchCollection([Rectangle((x - dx / 2, y - dy / 2), dx, dy) for x, y in cells],
                                          facecolor="none", edgecolor="w", lw=0.0, hatch=STATUS_STYLE[st][1]))


def _atlas_boxes(ax, boxes: dict | None) -> None:
    """The boxes' outlines: the first solid white, the others dashed black on a white line."""
    for j, (label, (m0, m1, i0, i1)) in enumerate((boxes or {}).items()):
        xy, w, h = (100 * (m0 - 1), 100 * (i0 - 1)), 100 * (m1 - m0), 100 * (i1 - i0)
        if j:      # dashed black on a white line: visible on dark and light cells alike
            ax.add_patch(Rectangle(xy, w, h, fill=False, edgecolor="w", lw=2.2))
        ax.add_patch(Rectangle(xy, w, h, fill=False, edgecolor="w" if j == 0 else "k",
                               ls="-" if j == 0 else "--", lw=1.2))


def _atlas_legend(fig, seen: set, boxes: dict | None) -> None:
    """The legend below the maps: the statuses shown, then the boxes."""
    style = ATLAS_STYLE
    handles = [Patch(facecolor=style[s], edgecolor="w", hatch=STATUS_STYLE.get(s, ("", ""))[1], label=s.replace("_", " "))
               for s in ["settled", *STATUS_STYLE] if s in seen]
    handles += [Patch(facecolor="none", edgecolor="0.3" if j == 0 else "k", ls="-" if j == 0 else "--", label=b)
                for j, b in enumerate(boxes or {})]
    fig.legend(handles=handles, loc="lower center", ncol=max(1, min(len(handles), 3)), fontsize=8, frameon=False)
