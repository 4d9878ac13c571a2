"""The true world's axes come from one table, ``WORLD_FIELDS``: each one reaches the MuJoCo
model exactly as the explicit edits of :mod:`dexlib.sim.world` do, is validated, tagged in the
run id and usable as a grid axis."""
import dataclasses

import numpy as np
import pytest

from dexlib import sim
from dexlib.model import hand as H
from dexlib.paths import MODELS
from dexlib.sim import world


def _arrays(m):
    out = {k: getattr(m, k).copy() for k in dir(m) if not k.startswith("_")
           and isinstance(getattr(m, k, None), np.ndarray)}
    out["opt.impratio"] = np.array(m.opt.impratio)
    return out


@pytest.mark.parametrize("model", ["planar_hand.xml", "hand3d.xml"])
@pytest.mark.parametrize("kw", [dict(), dict(mass_scale=1.3, moi_scale=0.6, friction=0.5),
                                dict(impratio=5.0, contact_timeconst=0.01, friction=0.7)])
def test_apply_world_is_the_explicit_edits(model, kw):
    """Every array of the MuJoCo model, after the table's edits, equals the model after
    set_true_object, set_true_friction and set_contact_softness (bit for bit)."""
    sc = dataclasses.replace(sim.Scenario(), **kw)
    h1, h2 = H.load(MODELS / model), H.load(MODELS / model)
    world.set_true_object(h1, sc.mass_scale, sc.moi_scale)
    if sc.friction != 1.0:
        world.set_true_friction(h1, sc.friction)
    world.set_contact_softness(h1, sc.impratio, sc.contact_timeconst)
    sim.apply_world(h2, sc)
    a, b = _arrays(h1.model), _arrays(h2.model)
    assert a.keys() == b.keys()
    assert [k for k in a if not np.array_equal(a[k], b[k], equal_nan=True)] == []
    # and the edits did something where asked
    base = H.load(MODELS / model)
    assert h2.model.body_mass[h2.object_body] == base.model.body_mass[base.object_body] * sc.mass_scale


def test_every_world_field_is_a_validated_tagged_grid_axis():
    names = {f.name for f in dataclasses.fields(sim.Scenario)}
    value = dict(mass_scale=1.1, moi_scale=0.9, friction=0.6, delay=2, impratio=4.0, contact_timeconst=0.008)
    for w in sim.WORLD_FIELDS:
        assert w.name in names
        with pytest.raises(ValueError, match=f"Scenario.{w.name}"):
            sim.Scenario(**{w.name: -1})
        sc = sim.Scenario(**{w.name: value[w.name]})
        tag = w.tag(value[w.name])
        assert tag in sc.run_id and sc.run_id != sim.Scenario().run_id
        assert [getattr(s, w.name) for s in sim.grid(sim.Scenario(), {w.name: [value[w.name]]})] == [value[w.name]]


def test_a_contact_time_constant_below_two_steps_is_refused_before_any_step():
    with pytest.raises(ValueError, match="below two time steps"):
        sim.run(sim.Scenario(contact_timeconst=0.001, duration=0.01))
