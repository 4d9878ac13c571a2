"""The dual-stage grasp controller's first stage (Secs. III-B, IV): the robust controller K
and feedback linearization (13)."""
from __future__ import annotations

from functools import lru_cache
from pathlib import Path

import control as ct
import numpy as np

from dexlib.robust import load_controller
from dexlib.robust.lti import discretize

from . import registry
from .base import Measurement, Reference


def check_controller_size(K: ct.StateSpace, reference: Reference, who: str) -> None:
    """K maps the pose error to one input per pose coordinate: a controller of the other
    hand (K_3d on the planar hand, say) is refused by name.

    Raises
    ------
    ValueError
        When K's inputs or outputs differ from the reference's pose dimension.
    """
    n = len(reference(0.0)[0])
    if K.ninputs != n or K.noutputs != n:
        raise ValueError(f"{who}: K has {K.ninputs} inputs and {K.noutputs} outputs, but the hand's "
                         f"pose has {n} coordinates: a controller designed for the other hand?")


@lru_cache(maxsize=32)
def _sampled_design(path: str, mtime_ns: int, size: int, dt: float, method: str):
    """(K, K sampled) of a design file, read and sampled once per version of the file (its
    time stamp and size key it): an atlas runs thousands of runs on the same few files."""
    K = load_controller(path)["K"]
    Kd = discretize(K, dt, method)
    for M in (Kd.A, Kd.B, Kd.C, Kd.D):        # shared by every run that asks: read-only
        np.asarray(M).setflags(write=False)
    return K, Kd


def sampled_design(path: str | Path, dt: float, method: str = "tustin"):
    """The controller ``K`` of a design file and :func:`discretize`'s K sampled at ``dt``."""
    st = Path(path).stat()
    return _sampled_design(str(path), st.st_mtime_ns, st.st_size, float(dt), method)


class LinearController:
    """u = K e, K discrete-time, state kept between calls."""

    def __init__(self, Kd: ct.StateSpace):
        self.A, self.B = np.asarray(Kd.A, float), np.asarray(Kd.B, float)
        self.C, self.D = np.asarray(Kd.C, float), np.asarray(Kd.D, float)
        self.x = np.zeros(self.A.shape[0])

    def reset(self):
        self.x[:] = 0.0

    def __call__(self, e):
        u = self.C @ self.x + self.D @ e
        self.x = self.A @ self.x + self.B @ e
        return u


class DualStage:
    """u = K e with e = r - y (pose error only), then feedback linearization (13) with the
    nominal model: F = M_bar u + N_bar (u_0 = N_bar is the gravity compensation).

    Measures: the object pose (vision) and, through the nominal grasp terms, the joint
    encoders and fingertip contact points; no object or joint velocity.  The Coriolis term
    C_bar x_dot of (13) needs the velocity the controller does not have: it is dropped (as the
    paper does in 3D; at the speeds of these tasks it is below 1e-3 of N_bar).

    Parameters
    ----------
    K : control.StateSpace or path
        The robust controller, or its file (``models/controllers/K_2d.npz``).
    reference : Reference
        The object pose to track.
    dt : float
        The control period, s.
    method : {"tustin", "zoh"}
        How K is discretized.
    """

    #: whether the simulation hands it the object velocity (Measurement.xd_o)
    needs_velocity = False
    name = "dual_stage"

    def __init__(self, K, reference: Reference, dt: float = 0.002, method: str = "tustin"):
        if isinstance(K, (str, Path)):
            K, Kd = sampled_design(K, dt, method)
        else:
            Kd = discretize(K, dt, method)
        check_controller_size(K, reference, self.name)
        self.K_c = K
        self.K = LinearController(Kd)
        self.reference = reference
        self.u = np.zeros(K.noutputs)

    def reset(self, x_o0=None):
        self.K.reset()

    def step(self, t: float, meas: Measurement, terms) -> np.ndarray:
        r, _, _ = self.reference(t)
        self.u = self.K(r - meas.x_o)
        return terms.M @ self.u + terms.N


def design_factory(variant: str = ""):
    """The registry's factory of a dual-stage controller on the design ``K_<2d|3d>[_variant].npz``."""
    return lambda b: DualStage(b.design(variant), b.reference, b.dt)


registry.register("dual_stage", design_factory(), family="dual_stage", label="dual-stage")
registry.register("dual_stage_dksyn", design_factory("dksyn"), family="dual_stage", label="dual-stage, dksyn-defaults K",
                  change="the dksyn-defaults design instead of K_2d")
registry.register("dual_stage_printed", design_factory("printed"), family="dual_stage",
                  label="dual-stage, K on the weights as printed",
                  change="D-K on the weights as printed (not normalized by the nominal floor)", paper=False)
