"""Offscreen renders depend on the logged pose alone, not on what a scene's buffer held."""
import mujoco
import numpy as np

from dexlib.figures import plots
from dexlib.model import hand as hand_mod

FIELDS = ("type", "category", "objtype", "objid", "segid", "transparent", "dataid", "matid",
          "texid", "castshadow", "camdist", "size", "pos", "mat", "rgba", "emission",
          "specular", "shininess", "reflectance")


def _fill(geom, value):
    """Write ``value`` into every settable numeric field of a scene geom."""
    for f in FIELDS:
        v = getattr(geom, f)
        if isinstance(v, np.ndarray):
            v[...] = value
        else:
            setattr(geom, f, type(v)(value))


def test_a_ghost_geom_does_not_inherit_the_scene_buffer():
    h = hand_mod.load(hand_mod.PLANAR_HAND)
    d = h.reset()
    mujoco.mj_kinematics(h.model, d)
    scene = mujoco.MjvScene(h.model, maxgeom=100)
    opt, cam, pert = mujoco.MjvOption(), mujoco.MjvCamera(), mujoco.MjvPerturb()
    g = h.object_geoms[0]
    ghost = (int(h.model.geom_type[g]), h.model.geom_size[g], d.geom_xpos[g], d.geom_xmat[g])
    seen = []
    for junk in (0, 3, 211):
        mujoco.mjv_updateScene(h.model, d, opt, pert, cam, mujoco.mjtCatBit.mjCAT_ALL, scene)
        _fill(scene.geoms[scene.ngeom], junk)
        assert plots.add_ghost(scene, *ghost)
        new = scene.geoms[scene.ngeom - 1]
        seen.append({f: np.array(getattr(new, f)).tolist() for f in FIELDS})
    assert seen[0] == seen[1] == seen[2]
    assert seen[0]["transparent"] == 1 and seen[0]["category"] == mujoco.mjtCatBit.mjCAT_DECOR
    assert seen[0]["castshadow"] == 0


def test_a_full_scene_takes_no_ghost():
    h = hand_mod.load(hand_mod.PLANAR_HAND)
    h.reset()
    scene = mujoco.MjvScene(h.model, maxgeom=100)
    scene.ngeom = scene.maxgeom
    assert not plots.add_ghost(scene, mujoco.mjtGeom.mjGEOM_BOX, np.ones(3), np.zeros(3), np.eye(3).ravel())
    assert scene.ngeom == scene.maxgeom
