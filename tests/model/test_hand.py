"""The two hand models: structure, keyframes as static equilibria, contacts."""
import mujoco
import numpy as np
import pytest

from dexlib.model import hand
from dexlib.model.hand import Q_euler, euler_zyx_to_quat, euler_zyx_to_R, quat_to_euler_zyx


def test_model_structure(any_hand):
    h = any_hand
    m = h.model
    assert m.opt.timestep == 0.002
    assert m.nu == h.n_q == (4 if h.planar else 12)
    assert np.allclose(m.actuator_ctrlrange, [-0.5, 0.5])
    assert abs(m.body_mass[h.object_body] - 0.5) < 1e-12
    assert m.opt.cone == mujoco.mjtCone.mjCONE_ELLIPTIC
    # tip-object friction is 1 in the simulation (the controller assumes 0.5774)
    for p in range(m.npair):
        assert m.pair_friction[p][0] == 1.0


def test_planar_keyframe_pose():
    h = hand.load(hand.PLANAR_HAND)
    h.reset()
    assert np.allclose(h.object_pose(), [0.139, 0.0, 0.0], atol=1e-12)


def test_static_torques_half_the_limit(any_hand):
    """Sec. VI-C: 0.5 N m is twice the static joint torque (flexion joints ~0.25 N m)."""
    h = any_hand
    d = h.reset()
    tau = np.abs(d.ctrl)
    assert tau.max() < 0.5
    assert 0.2 < tau.max() < 0.35


def test_keyframe_is_a_static_equilibrium(any_hand):
    """The keyframe's torques hold the object at rest: open loop it moves by microns over
    0.1 s (without joint springs a constant-torque squeeze buckles later; the long hold is the
    closed loop's, tests/test_sim.py)."""
    res = hand.hold_test(any_hand, 0.1)
    assert res["min_contacts"] == len(any_hand.fingers)
    assert res["drift"] < 2e-5
    assert res["slip"] < 2e-5


def test_no_joint_springs(any_hand):
    """The paper's hands have no joint springs (with 2 N m/rad the planar goal needs 0.76 N m,
    above the 0.5 N m limit)."""
    m = any_hand.model
    assert np.all(m.jnt_stiffness == 0.0)


def test_euler_roundtrip_and_Q_E(rng):
    for _ in range(20):
        E = rng.uniform([-1, -1.2, -3], [1, 1.2, 3])
        assert np.allclose(quat_to_euler_zyx(euler_zyx_to_quat(E)), E)
        Ed = rng.normal(size=3)
        eps = 1e-6
        dR = (euler_zyx_to_R(E + eps * Ed) - euler_zyx_to_R(E - eps * Ed)) / (2 * eps)
        W = euler_zyx_to_R(E).T @ dR                    # body-frame omega^
        omega_b = np.array([W[2, 1], W[0, 2], W[1, 0]])
        assert np.allclose(omega_b, Q_euler(E) @ Ed, atol=1e-7)


def _xml(body_object=True, tips=True):
    obj = ('<body name="object" pos="0 0 0.1"><freejoint/><geom type="box" size=".02 .02 .02" '
           'mass="0.5"/></body>' if body_object else
           '<body name="thing" pos="0 0 0.1"><freejoint/><geom type="box" size=".02 .02 .02"/></body>')
    tipname = "tip_a" if tips else "fingertip"
    return (f'<mujoco><worldbody><body name="f"><joint name="j" type="hinge"/>'
            f'<geom name="{tipname}" type="sphere" size="0.01" pos="0.03 0 0.1"/></body>'
            f'{obj}</worldbody></mujoco>')


def test_bad_models_name_the_problem():
    with pytest.raises(ValueError, match="no body named 'object'"):
        hand.from_model(mujoco.MjModel.from_xml_string(_xml(body_object=False)))
    with pytest.raises(ValueError, match="tip_"):
        hand.from_model(mujoco.MjModel.from_xml_string(_xml(tips=False)))


def test_missing_contact_is_named(any_hand):
    h = any_hand
    d = h.reset()
    # Swing the first finger's proximal flexion joint away from the object.
    if h.planar:
        d.qpos[h.hand_qpos[0]] += 0.3
    else:
        d.qpos[h.hand_qpos[1]] -= 0.3
    mujoco.mj_forward(h.model, d)
    with pytest.raises(ValueError, match="no contact between the object and tip"):
        h.contacts(d)


def test_settling_time_metric():
    from dexlib.sim.metrics import settling_time
    t = np.linspace(0, 10, 10001)
    y = 1 - np.exp(-t)             # first order: enters the 5% band at t = ln 20
    assert settling_time(t, y, y_final=1.0, y_start=0.0) == pytest.approx(np.log(20), abs=2e-3)
    assert settling_time(t, np.column_stack([y, 1 - np.exp(-2 * t)]), y_final=[1, 1], y_start=[0, 0]) \
        == pytest.approx(np.log(20), abs=2e-3)
    assert settling_time(t, np.sin(t), y_final=0.0, y_start=1.0) == np.inf


def test_force_sensor_reads_the_weight_in_the_grasp(any_hand):
    """At rest the contacts carry exactly the object's weight: the analysis sensor reads
    m g upwards and no net torque."""
    h = any_hand
    d = h.reset()
    sid = mujoco.mj_name2id(h.model, mujoco.mjtObj.mjOBJ_SENSOR, "object_wrench")
    a = h.model.sensor_adr[sid]
    F, T = d.sensordata[a:a + 3], d.sensordata[a + 3:a + 6]
    weight = -h.model.body_mass[h.object_body] * h.model.opt.gravity
    assert np.allclose(F, weight, atol=0.02 * np.linalg.norm(weight))
    assert np.abs(T).max() < 1e-3
