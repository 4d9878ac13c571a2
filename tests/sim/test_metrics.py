"""The settling time against python-control's step_info, on a step from 0 where the two
definitions coincide, and where they differ by design (a step from a pose)."""
import control as ct
import numpy as np

from dexlib.sim.metrics import settling_time


def test_settling_time_is_step_info_for_a_step_from_zero():
    sys = ct.tf([4.0], [1.0, 1.2, 4.0])
    t = np.linspace(0.0, 12.0, 2401)
    _, y = ct.step_response(sys, t)
    ref = ct.step_info(y, t, yfinal=y[-1], SettlingTimeThreshold=0.05)["SettlingTime"]
    assert settling_time(t, y) == ref


def test_a_step_from_a_pose_is_measured_on_the_step_size():
    t = np.linspace(0.0, 12.0, 2401)
    _, y = ct.step_response(ct.tf([4.0], [1.0, 1.2, 4.0]), t)
    # the same response from a start of 10 towards 11: a band of 5% of the step (0.05), not
    # of the final value (0.55), so the same time as from 0
    assert settling_time(t, 10.0 + y) == settling_time(t, y)
    loose = ct.step_info(10.0 + y, t, yfinal=10.0 + y[-1], SettlingTimeThreshold=0.05)["SettlingTime"]
    assert loose < settling_time(t, y)
