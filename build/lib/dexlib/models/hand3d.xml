<!--
3D 4-finger, 12-DOF hand of Fig. 4 (left) holding a free 0.5 kg cube, for 3D manipulation.

Frame.  The world frame is the hand's base frame, z up, gravity along -z.  The object's pose is
its position and Z-Y-X Euler angles E = (RX, RY, RZ); the grasp keyframe puts it at
(0, 0, 100 mm) with E = 0.

Object.  A 50 mm cube of 0.5 kg with explicit inertia m (0.05^2 + 0.05^2) / 12 = 2.0833e-4
kg m^2 about each body axis (principal axes along the body axes, frame at the centre of mass).

Fingers.  Four identical fingers, one per vertical face (+x, +y, -x, -y), each with three
revolute joints: J1 abduction about the finger's radial axis, J2 and J3 flexion in the
finger's radial-vertical plane.  Each finger, in its own frame (x radial outwards, y up), is
the planar hand's finger: mounted 54 mm out from the object's axis and 65 mm under its centre,
L1 = 95 mm, L2 = 85 mm, tip sphere 10 mm, elbow bent outwards, touching the face centre.  With a
5 N squeeze per tip (friction ratio m g / 4 / 5 N = 0.25, well inside mu = 0.5774) the flexion
joints hold the cube with 0.30 N m (J2) and 0.15 N m (J3), about half the 0.5 N m limit as in
Sec. VI-C.  The
abduction joints J1 carry no static torque (the contact force lies in the finger's plane);
they exist so that each fingertip can push in all three directions (J_h is 12 x 12 and
invertible).

Damping, armature, palm and contact settings as in planar_hand.xml and for the same reasons
(elliptic cone, impratio 20, solref 0.004 1, solimp 0.99 0.999 0.001).  No joint springs, as in
planar_hand.xml: with 2 N m/rad springs the 5 N squeeze at the paper's 3D goal needs 0.50 N m
(the limit); without them a constant-torque grasp buckles open loop, and is held in closed
loop instead.
The palm's top face lies 30 mm under the cube.
-->
<mujoco model="hand3d">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.002" gravity="0 0 -9.81" cone="elliptic" impratio="20" integrator="implicitfast"/>

  <default>
    <joint type="hinge" damping="0.002" armature="1e-5"/>
    <geom contype="0" conaffinity="0" rgba="0.7 0.7 0.75 1"/>
    <motor ctrlrange="-0.5 0.5" ctrllimited="true" gear="1"/>
  </default>

  <worldbody>
    <light pos="0 0 1" dir="0 0 -1"/>
    <camera name="oblique" pos="0.35 -0.35 0.35" xyaxes="1 1 0 -0.4 0.4 1"/>
    <body name="palm" pos="0 0 0.035">
      <geom name="palm" type="box" size="0.07 0.07 0.01" rgba="0.4 0.4 0.45 1"/>
    </body>

    <body name="f1_link1" pos="0.054 0 0.035" xyaxes="1 0 0 0 0 1">
      <joint name="f1_J1" axis="1 0 0"/>
      <joint name="f1_J2" axis="0 0 1"/>
      <geom type="capsule" fromto="0 0 0 0.095 0 0" size="0.006" mass="0.02"/>
      <body name="f1_link2" pos="0.095 0 0">
        <joint name="f1_J3" axis="0 0 1"/>
        <geom type="capsule" fromto="0 0 0 0.085 0 0" size="0.005" mass="0.02"/>
        <body name="f1_tip" pos="0.085 0 0">
          <geom name="tip_f1" type="sphere" size="0.01" mass="0.005" friction="1 0.005 0.0001" rgba="0.9 0.4 0.3 1"/>
          <site name="tip_f1" size="0.011" rgba="0 0 0 0"/>
        </body>
      </body>
    </body>
    <body name="f2_link1" pos="0 0.054 0.035" xyaxes="0 1 0 0 0 1">
      <joint name="f2_J1" axis="1 0 0"/>
      <joint name="f2_J2" axis="0 0 1"/>
      <geom type="capsule" fromto="0 0 0 0.095 0 0" size="0.006" mass="0.02"/>
      <body name="f2_link2" pos="0.095 0 0">
        <joint name="f2_J3" axis="0 0 1"/>
        <geom type="capsule" fromto="0 0 0 0.085 0 0" size="0.005" mass="0.02"/>
        <body name="f2_tip" pos="0.085 0 0">
          <geom name="tip_f2" type="sphere" size="0.01" mass="0.005" friction="1 0.005 0.0001" rgba="0.9 0.4 0.3 1"/>
          <site name="tip_f2" size="0.011" rgba="0 0 0 0"/>
        </body>
      </body>
    </body>
    <body name="f3_link1" pos="-0.054 0 0.035" xyaxes="-1 0 0 0 0 1">
      <joint name="f3_J1" axis="1 0 0"/>
      <joint name="f3_J2" axis="0 0 1"/>
      <geom type="capsule" fromto="0 0 0 0.095 0 0" size="0.006" mass="0.02"/>
      <body name="f3_link2" pos="0.095 0 0">
        <joint name="f3_J3" axis="0 0 1"/>
        <geom type="capsule" fromto="0 0 0 0.085 0 0" size="0.005" mass="0.02"/>
        <body name="f3_tip" pos="0.085 0 0">
          <geom name="tip_f3" type="sphere" size="0.01" mass="0.005" friction="1 0.005 0.0001" rgba="0.9 0.4 0.3 1"/>
          <site name="tip_f3" size="0.011" rgba="0 0 0 0"/>
        </body>
      </body>
    </body>
    <body name="f4_link1" pos="0 -0.054 0.035" xyaxes="0 -1 0 0 0 1">
      <joint name="f4_J1" axis="1 0 0"/>
      <joint name="f4_J2" axis="0 0 1"/>
      <geom type="capsule" fromto="0 0 0 0.095 0 0" size="0.006" mass="0.02"/>
      <body name="f4_link2" pos="0.095 0 0">
        <joint name="f4_J3" axis="0 0 1"/>
        <geom type="capsule" fromto="0 0 0 0.085 0 0" size="0.005" mass="0.02"/>
        <body name="f4_tip" pos="0.085 0 0">
          <geom name="tip_f4" type="sphere" size="0.01" mass="0.005" friction="1 0.005 0.0001" rgba="0.9 0.4 0.3 1"/>
          <site name="tip_f4" size="0.011" rgba="0 0 0 0"/>
        </body>
      </body>
    </body>

    <body name="object" pos="0 0 0.1">
      <freejoint name="obj"/>
      <inertial pos="0 0 0" mass="0.5" diaginertia="2.0833e-4 2.0833e-4 2.0833e-4"/>
      <geom name="object" type="box" size="0.025 0.025 0.025" mass="0" rgba="0.3 0.6 0.9 1"/>
      <site name="object" size="0.003"/>
    </body>
  </worldbody>

  <contact>
    <pair geom1="tip_f1" geom2="object" condim="3" friction="1 1" solref="0.004 1" solimp="0.99 0.999 0.001"/>
    <pair geom1="tip_f2" geom2="object" condim="3" friction="1 1" solref="0.004 1" solimp="0.99 0.999 0.001"/>
    <pair geom1="tip_f3" geom2="object" condim="3" friction="1 1" solref="0.004 1" solimp="0.99 0.999 0.001"/>
    <pair geom1="tip_f4" geom2="object" condim="3" friction="1 1" solref="0.004 1" solimp="0.99 0.999 0.001"/>
    <pair geom1="palm" geom2="object" condim="3" friction="1 1" solref="0.004 1" solimp="0.99 0.999 0.001"/>
  </contact>

  <actuator>
    <motor name="f1_J1" joint="f1_J1"/>
    <motor name="f1_J2" joint="f1_J2"/>
    <motor name="f1_J3" joint="f1_J3"/>
    <motor name="f2_J1" joint="f2_J1"/>
    <motor name="f2_J2" joint="f2_J2"/>
    <motor name="f2_J3" joint="f2_J3"/>
    <motor name="f3_J1" joint="f3_J1"/>
    <motor name="f3_J2" joint="f3_J2"/>
    <motor name="f3_J3" joint="f3_J3"/>
    <motor name="f4_J1" joint="f4_J1"/>
    <motor name="f4_J2" joint="f4_J2"/>
    <motor name="f4_J3" joint="f4_J3"/>
  </actuator>

  <sensor>
    <jointpos name="q_f1_J1" joint="f1_J1"/>
    <jointpos name="q_f1_J2" joint="f1_J2"/>
    <jointpos name="q_f1_J3" joint="f1_J3"/>
    <jointpos name="q_f2_J1" joint="f2_J1"/>
    <jointpos name="q_f2_J2" joint="f2_J2"/>
    <jointpos name="q_f2_J3" joint="f2_J3"/>
    <jointpos name="q_f3_J1" joint="f3_J1"/>
    <jointpos name="q_f3_J2" joint="f3_J2"/>
    <jointpos name="q_f3_J3" joint="f3_J3"/>
    <jointpos name="q_f4_J1" joint="f4_J1"/>
    <jointpos name="q_f4_J2" joint="f4_J2"/>
    <jointpos name="q_f4_J3" joint="f4_J3"/>
    <actuatorfrc name="tau_f1_J1" actuator="f1_J1"/>
    <actuatorfrc name="tau_f1_J2" actuator="f1_J2"/>
    <actuatorfrc name="tau_f1_J3" actuator="f1_J3"/>
    <actuatorfrc name="tau_f2_J1" actuator="f2_J1"/>
    <actuatorfrc name="tau_f2_J2" actuator="f2_J2"/>
    <actuatorfrc name="tau_f2_J3" actuator="f2_J3"/>
    <actuatorfrc name="tau_f3_J1" actuator="f3_J1"/>
    <actuatorfrc name="tau_f3_J2" actuator="f3_J2"/>
    <actuatorfrc name="tau_f3_J3" actuator="f3_J3"/>
    <actuatorfrc name="tau_f4_J1" actuator="f4_J1"/>
    <actuatorfrc name="tau_f4_J2" actuator="f4_J2"/>
    <actuatorfrc name="tau_f4_J3" actuator="f4_J3"/>
    <touch name="touch_f1" site="tip_f1"/>
    <touch name="touch_f2" site="tip_f2"/>
    <touch name="touch_f3" site="tip_f3"/>
    <touch name="touch_f4" site="tip_f4"/>
    <!-- Force/torque on the object from everything it touches, for analysis only: net force
         (N) and torque (N m) on the object in the world frame. -->
    <contact name="object_wrench" body2="object" data="force torque" reduce="netforce"/>
  </sensor>

  <!-- KEYFRAMES: written by `python -m dexlib.keyframes`; do not edit by hand. -->
  <keyframe>
    <key name="grasp" qpos="2.977855373e-16 0.8040666122 2.377709207 1.463471188e-16 0.8040666122 2.377709207 3.577247761e-16 0.8040666122 2.377709207 1.403765205e-16 0.8040666122 2.377709207 0 0 0.1 1 0 0 0"
         ctrl="-2.896877517e-17 0.2995640119 -0.1459747831 -3.196803905e-17 0.2995640119 -0.1459747831 -2.878219344e-17 0.2995640119 -0.1459747831 -3.196803905e-17 0.2995640119 -0.1459747831"/>
  </keyframe>
</mujoco>
