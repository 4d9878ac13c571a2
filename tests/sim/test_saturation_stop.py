"""The harness's saturation stop is the harness's, not the paper's: the DOB as printed on the
paper's case runs to the end of its record without it, and with it ends ``saturated``."""
import pytest

from dexlib import sim
from dexlib.experiments import comparison as cmp
from dexlib.sim.loop import SATURATED_S


def test_dob_as_printed_runs_on_without_the_stop():
    stopped = sim.run(cmp.scenario("dob", 0.8, 1.5))
    free = sim.run(cmp.scenario("dob", 0.8, 1.5, saturation_stop=False))
    assert stopped.status == "saturated"
    # the stop comes once a torque has sat at its limit for SATURATED_S in a row
    assert stopped.df["saturated"].iloc[-int(SATURATED_S / 0.002):].all()
    assert free.status == "ok" and free.df["t"].iloc[-1] == pytest.approx(6.0)
    # the same run up to the stop: the stop only ends the record
    n = len(stopped.df)
    assert (free.df["x"].iloc[:n].to_numpy() == stopped.df["x"].to_numpy()).all()
    m = sim.summarize(free)
    assert 3.3 < m["settling_x_s"] < 3.6 and 3.5 < m["settling_y_s"] < 3.8   # x, y settle after the stop


def test_the_field_keeps_every_stored_run_id():
    sc = cmp.scenario("dob", 0.8, 1.5)
    assert sc.run_id == "dob_m-20_I+50_a53e7a23"           # the id stored before the field existed
    free = cmp.scenario("dob", 0.8, 1.5, saturation_stop=False)
    assert "nostop" in free.run_id and free.run_id != sc.run_id


@pytest.mark.parametrize("bad", [0, 1, "no", None])
def test_saturation_stop_must_be_a_bool(bad):
    with pytest.raises(ValueError, match="saturation_stop must be True or False"):
        sim.Scenario(saturation_stop=bad)


def test_late_swing_of_a_known_sinusoid():
    import numpy as np

    from dexlib.sim.metrics import LATE_S, late_swing
    t = np.arange(0.0, 6.0, 0.002)
    amp, per = late_swing(t, 0.06 * np.sin(2 * np.pi * t / 0.21 + 0.3))
    assert amp == pytest.approx(0.06, rel=1e-3) and per == pytest.approx(0.21, rel=1e-2)
    amp, per = late_swing(t, np.exp(-t))                   # decayed, no swing
    assert amp == pytest.approx(np.exp(-(6.0 - 0.002 - LATE_S)), rel=1e-2) and np.isnan(per)
