"""Figures: one function per paper figure, each drawing from data in ``figures/data``.

Figures are saved as PNG and PDF (:func:`save`); axes carry units (mm and degrees on plots,
SI everywhere else).
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from . import ROOT

import matplotlib.pyplot as plt

FIGURES = ROOT / "figures"
DATA = FIGURES / "data"
CHANNELS_2D = ("X", "Y", "RZ")
CHANNELS_3D = ("X", "Y", "Z", "RX", "RY", "RZ")


def save(fig, stem: str) -> Path:
    """Write ``figures/<stem>.png`` and ``.pdf``; returns the PNG path."""
    FIGURES.mkdir(parents=True, exist_ok=True)
    png = FIGURES / f"{stem}.png"
    fig.savefig(png, dpi=150, bbox_inches="tight")
    fig.savefig(FIGURES / f"{stem}.pdf", bbox_inches="tight", metadata={"CreationDate": None})
    return png


def save_data(df: pd.DataFrame, name: str) -> Path:
    """Write ``figures/data/<name>.csv`` atomically."""
    DATA.mkdir(parents=True, exist_ok=True)
    path = DATA / f"{name}.csv"
    tmp = path.with_suffix(".csv.tmp")
    df.to_csv(tmp, index=False)
    tmp.replace(path)
    return path


def fig08_d_lti(csv: str | Path = DATA / "fig08_d_lti.csv"):
    """Fig. 8: d_LTI of Eq. (20) along the reference motion, (a) in time, (b) its spectrum."""
    from .trajectory import spectrum
    df = pd.read_csv(csv)
    cols = [c for c in df.columns if c.startswith("d_LTI[")]
    labels = [("F_x", "N"), ("F_y", "N"), ("M_z", "N m")] if len(cols) == 3 else \
        [(c, "") for c in cols]
    fig, ax = plt.subplots(1, 2, figsize=(10, 3.6))
    for c, (lab, unit) in zip(cols, labels):
        ax[0].plot(df["t"], df[c], label=f"{lab} [{unit}]")
    ax[0].set_xlabel("time [s]")
    ax[0].set_ylabel("d_LTI [N, N m]")
    ax[0].set_title("(a) d_LTI along the reference motion")
    ax[0].legend()
    f, A = spectrum(df["t"].to_numpy(), df[cols].to_numpy())
    for k, (lab, _) in enumerate(labels):
        ax[1].semilogy(f[1:], A[1:, k] + 1e-16, label=lab)
    ax[1].axvline(12.0, color="k", ls="--", lw=0.8, label="12 Hz (paper)")
    ax[1].set_xlim(0, 50)
    ax[1].set_xlabel("frequency [Hz]")
    ax[1].set_ylabel("amplitude [N, N m]")
    ax[1].set_title("(b) spectrum of d_LTI")
    ax[1].legend()
    fig.tight_layout()
    return fig


def plot_weights(W: dict, ax=None, omega=None):
    """Magnitude of each channel of each weighting function (Eq. 18) against frequency."""
    omega = np.logspace(-4, 5, 400) if omega is None else omega
    if ax is None:
        _, ax = plt.subplots(1, len(W), figsize=(4 * len(W), 3.2), squeeze=False)
        ax = ax[0]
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
    """Pose response: translations in mm, rotations in degrees."""
    y, ref = np.asarray(y), np.broadcast_to(np.asarray(ref), np.shape(y))
    if ax is None:
        _, ax = plt.subplots(1, len(channels), figsize=(3.4 * len(channels), 2.8))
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
    """Bounds of mu against frequency (omega = 0 drawn at the left edge)."""
    omega = np.asarray(omega, float)
    w = np.where(omega > 0, omega, np.nan)
    if ax is None:
        _, ax = plt.subplots(figsize=(6, 3.4))
    ax.semilogx(w, upper, label=f"{label} upper bound")
    if lower is not None:
        ax.semilogx(w, lower, "--", label=f"{label} lower bound")
    ax.set_xlabel("frequency [rad/s]")
    ax.set_ylabel("mu [-]")
    ax.grid(True, which="both", lw=0.3)
    ax.legend()
    if title:
        ax.set_title(title)
    return ax


def plot_dscales(omega, dscales, fits, names, ax=None):
    """D-scales found by the mu upper bound (sqrt of the z^H D z scalings) and their fits."""
    from .robust import freqresp
    omega = np.asarray(omega, float)
    k = omega > 0
    if ax is None:
        _, ax = plt.subplots(figsize=(6, 3.4))
    for i, name in enumerate(names):
        line, = ax.loglog(omega[k], np.sqrt(dscales[k, i]), ".", ms=3, label=f"D {name} (data)")
        if fits:
            H = np.abs(freqresp(fits[i], omega[k])[:, 0, 0])
            ax.loglog(omega[k], H, "-", color=line.get_color(), label=f"D {name} (fit)")
    ax.set_xlabel("frequency [rad/s]")
    ax.set_ylabel("|D(j omega)| [-]")
    ax.grid(True, which="both", lw=0.3)
    ax.legend(fontsize=8)
    return ax
