<!--
Planar 2-finger, 4-DOF hand of Fig. 4 (right) holding a 0.5 kg box, for 2D manipulation.

Frame.  The world frame is the hand's base frame.  Gravity acts along -y; the object moves in
the x-y plane only (slide x, slide y, hinge z), so x_o = (x, y, theta) in the paper's
parameterization.  The grasp keyframe puts the object centre at (139 mm, 0 mm, 0 deg) as in
Sec. VI-D; the hand's mounting point (origin) lies 139 mm to its left.

Object.  A 50 x 50 x 20 mm box of 0.5 kg ("approximately 0.5 kg", Sec. VI-A).  Its inertia is
given explicitly, principal axes along the body axes, so that M_o = diag(m, m, I_zz) exactly:
I_zz = m (0.05^2 + 0.05^2) / 12 = 2.0833e-4 kg m^2.

Fingers.  Two identical mirrored fingers, joints J1 (proximal) and J2 (distal), both about z.
Finger 1 is mounted at (85, -65) mm, finger 2 at (193, -65) mm (mirror image about x = 139 mm).
Link lengths L1 = 95 mm, L2 = 85 mm, tip sphere radius 10 mm: with these the fingertips touch
the box's left/right faces at (114, 0) and (164, 0) mm with the elbow bent outwards, and
holding the box with a normal force of 5 N per tip (friction ratio 0.49, inside the
controller's conservative cone mu = 0.5774) takes |tau| ~ 0.25 N m at every joint, so the
0.5 N m actuator limit is twice the static torque, as Sec. VI-C states.  The links are light
(20 g each, tip 5 g) so that the finger's own gravity is a small part of that torque.
Joint damping 0.002 N m s/rad and armature 1e-5 kg m^2 stand for a small geared motor; they
keep the 2 ms integration of these light links well-conditioned without changing the
dynamics at the frequencies the controller works at (<= 100 Hz).
No joint springs.  The paper's hand has none, and with springs (an earlier version used
2 N m/rad resting at the grasp) holding the object at the paper's goal (150 mm, -10 mm, 5 deg)
needs at least 0.76 N m on one joint, above the 0.5 N m limit: the task becomes impossible.
Without them 0.32 N m suffices.  The price: two fingers squeezing an object under *constant*
torques form a chain of hinged links in compression, which buckles (the object leaves an
open-loop grasp after about 0.3-0.7 s).  That is physics, not a defect of the model; the grasp
is held in closed loop (dexlib.sim), where a 10 s hold drifts well under 0.5 mm.  The `grasp`
keyframe is a static equilibrium (its torques hold the object exactly at rest).

Palm.  A box whose top face lies at y = -55 mm, 30 mm under the object's bottom face, between
the two finger mounts.  It only collides with the object: a controller that lets the object
sag (the paper's MIC run) hits it.

Contacts.  Only tip-object and palm-object pairs collide (explicit <pair>s; all geoms have
contype = conaffinity = 0).  Friction 1 (Sec. VI-C: "the actual friction coefficient in
Mujoco simulation is set to be 1"; the controller assumes 0.5774).
  cone="elliptic"  the exact Coulomb cone instead of MuJoCo's default pyramid.
  impratio="20"    makes the frictional dimensions 20x stiffer than the normal one, which removes
                   most of the creep of MuJoCo's soft friction under a constant tangential load.
  solref="0.004 1" the contact time constant at 2x the 2 ms time step (the smallest MuJoCo
                   integrates stably), critically damped: a stiff, non-bouncing contact.
  solimp="0.99 0.999 0.001"  impedance close to 1 (a nearly hard contact), so that the
                   instantaneous contact acceleration leaks little: Eq. (2) (contacts held)
                   then holds closely, which is what the composite model assumes.
-->
<mujoco model="planar_hand">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.002" gravity="0 -9.81 0" cone="elliptic" impratio="20" integrator="implicitfast"/>

  <default>
    <joint type="hinge" axis="0 0 1" damping="0.002" armature="1e-5"/>
    <geom contype="0" conaffinity="0" rgba="0.7 0.7 0.75 1"/>
    <motor ctrlrange="-0.5 0.5" ctrllimited="true" gear="1"/>
  </default>

  <worldbody>
    <light pos="0.139 0 1" dir="0 0 -1"/>
    <camera name="front" pos="0.139 -0.01 0.6" xyaxes="1 0 0 0 1 0"/>
    <body name="palm" pos="0.139 -0.07 0">
      <geom name="palm" type="box" size="0.064 0.015 0.015" rgba="0.4 0.4 0.45 1"/>
    </body>

    <body name="f1_link1" pos="0.085 -0.065 0">
      <joint name="f1_J1"/>
      <geom type="capsule" fromto="0 0 0 0.095 0 0" size="0.006" mass="0.02"/>
      <body name="f1_link2" pos="0.095 0 0">
        <joint name="f1_J2"/>
        <geom type="capsule" fromto="0 0 0 0.085 0 0" size="0.005" mass="0.02"/>
        <body name="f1_tip" pos="0.085 0 0">
          <geom name="tip_f1" type="sphere" size="0.01" mass="0.005" friction="1 0.005 0.0001" rgba="0.9 0.4 0.3 1"/>
          <site name="tip_f1" size="0.011" rgba="0 0 0 0"/>
        </body>
      </body>
    </body>

    <body name="f2_link1" pos="0.193 -0.065 0">
      <joint name="f2_J1"/>
      <geom type="capsule" fromto="0 0 0 0.095 0 0" size="0.006" mass="0.02"/>
      <body name="f2_link2" pos="0.095 0 0">
        <joint name="f2_J2"/>
        <geom type="capsule" fromto="0 0 0 0.085 0 0" size="0.005" mass="0.02"/>
        <body name="f2_tip" pos="0.085 0 0">
          <geom name="tip_f2" type="sphere" size="0.01" mass="0.005" friction="1 0.005 0.0001" rgba="0.9 0.4 0.3 1"/>
          <site name="tip_f2" size="0.011" rgba="0 0 0 0"/>
        </body>
      </body>
    </body>

    <body name="object" pos="0 0 0">
      <joint name="obj_x" type="slide" axis="1 0 0" damping="0" armature="0"/>
      <joint name="obj_y" type="slide" axis="0 1 0" damping="0" armature="0"/>
      <joint name="obj_rz" type="hinge" axis="0 0 1" damping="0" armature="0"/>
      <inertial pos="0 0 0" mass="0.5" diaginertia="1.2083e-4 1.2083e-4 2.0833e-4"/>
      <geom name="object" type="box" size="0.025 0.025 0.01" mass="0" rgba="0.3 0.6 0.9 1"/>
      <site name="object" size="0.003"/>
    </body>
  </worldbody>

  <contact>
    <pair geom1="tip_f1" geom2="object" condim="3" friction="1 1" solref="0.004 1" solimp="0.99 0.999 0.001"/>
    <pair geom1="tip_f2" geom2="object" condim="3" friction="1 1" solref="0.004 1" solimp="0.99 0.999 0.001"/>
    <pair geom1="palm" geom2="object" condim="3" friction="1 1" solref="0.004 1" solimp="0.99 0.999 0.001"/>
  </contact>

  <actuator>
    <motor name="f1_J1" joint="f1_J1"/>
    <motor name="f1_J2" joint="f1_J2"/>
    <motor name="f2_J1" joint="f2_J1"/>
    <motor name="f2_J2" joint="f2_J2"/>
  </actuator>

  <sensor>
    <jointpos name="q_f1_J1" joint="f1_J1"/>
    <jointpos name="q_f1_J2" joint="f1_J2"/>
    <jointpos name="q_f2_J1" joint="f2_J1"/>
    <jointpos name="q_f2_J2" joint="f2_J2"/>
    <actuatorfrc name="tau_f1_J1" actuator="f1_J1"/>
    <actuatorfrc name="tau_f1_J2" actuator="f1_J2"/>
    <actuatorfrc name="tau_f2_J1" actuator="f2_J1"/>
    <actuatorfrc name="tau_f2_J2" actuator="f2_J2"/>
    <touch name="touch_f1" site="tip_f1"/>
    <touch name="touch_f2" site="tip_f2"/>
    <!-- Force/torque on the object from everything it touches (fingertips, palm), for analysis
         only (Fig. 6c): the controller never reads it.  Net force (N) and torque (N m) on the
         object, in the world frame (at rest in the grasp: the object's weight, upwards). -->
    <contact name="object_wrench" body2="object" data="force torque" reduce="netforce"/>
  </sensor>

  <!-- KEYFRAMES: written by `python -m dexlib.keyframes`; do not edit by hand. -->
  <keyframe>
    <key name="grasp" qpos="2.337538712 -2.377626598 0.8040539414 2.377626598 0.139 0 0"
         ctrl="-0.2640194658 0.2623390892 0.2640194658 -0.2623390892"/>
  </keyframe>
</mujoco>
