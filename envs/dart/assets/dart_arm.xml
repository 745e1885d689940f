<!--
  Planar three-link dart-throwing arm (Lawrence 2009, section 3.2).

  World frame: x points from the shoulder towards the board, z is up, the arm
  moves in the x-z plane. Every hinge turns about -y, so a positive angle
  rotates a link from +x towards +z (counter-clockwise seen from -y, the
  camera's side). All angles are relative to the parent link; the zero
  posture is the arm stretched horizontally towards the board.

  Segment lengths and masses are human-like (upper arm 0.30 m / 2.1 kg,
  forearm 0.27 m / 1.2 kg, hand with dart 0.19 m / 0.45 kg); each segment is
  a uniform rod (centre of mass at mid-length, I = m L^2 / 12 about the
  hinge-parallel axis through it).

  Actuation (eq. 3.5 as two actuators per joint, see envs/_mujoco/pd_control.py):
    servo_*  : general, gain kp, bias [0, -kp, -kv]      force = kp ctrl - kp q - kv qdot
    mult_*   : general, affine gain [0, -kp, -kv]        force = ctrl (-kp q - kv qdot)
  The total torque on each joint is clamped by the joint's actuatorfrcrange.
  Nothing collides: the floor, the board and the dart are visual only.
-->
<mujoco model="dart_arm">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.001" integrator="Euler"/>
  <visual>
    <global offwidth="1280" offheight="960"/>
    <headlight ambient="0.35 0.35 0.35" diffuse="0.5 0.5 0.5"/>
  </visual>

  <default>
    <geom contype="0" conaffinity="0" rgba="0.85 0.65 0.5 1"/>
    <joint axis="0 -1 0" limited="true" armature="0" damping="0"/>
  </default>

  <asset>
    <texture name="sky" type="skybox" builtin="gradient" rgb1="0.75 0.82 0.9" rgb2="0.95 0.95 0.97" width="256" height="256"/>
    <texture name="grid" type="2d" builtin="checker" rgb1="0.55 0.58 0.62" rgb2="0.62 0.65 0.7" width="256" height="256"/>
    <material name="grid" texture="grid" texrepeat="8 8"/>
  </asset>

  <worldbody>
    <light pos="1.2 -2 4" dir="0 0.4 -1" directional="true"/>
    <geom name="floor" type="plane" size="4 2 0.05" pos="1.2 0 0" material="grid"/>
    <!-- torso, for orientation only -->
    <geom name="torso" type="box" size="0.1 0.12 0.3" pos="-0.05 0.2 1.15" rgba="0.4 0.45 0.6 1"/>
    <!-- board: centre 2.37 m ahead of the shoulder and 1.73 m above the floor -->
    <geom name="board" type="cylinder" size="0.225 0.01" pos="2.38 0 1.73" zaxis="1 0 0" rgba="0.15 0.15 0.15 1"/>
    <geom name="bull" type="box" size="0.011 0.3 0.012" pos="2.37 0 1.73" rgba="0.85 0.1 0.1 1"/>
    <geom name="stand" type="cylinder" size="0.03 0.755" pos="2.42 0 0.755" rgba="0.4 0.3 0.2 1"/>
    <camera name="side" pos="1.1 -2.9 1.6" xyaxes="1 0 0 0 0 1" fovy="45"/>

    <body name="upper_arm" pos="0 0 1.45">
      <joint name="shoulder" range="-1.5 3.0" actuatorfrcrange="-80 80"/>
      <inertial pos="0.15 0 0" mass="2.1" diaginertia="0.0016 0.01575 0.01575"/>
      <geom type="capsule" fromto="0 0 0 0.30 0 0" size="0.045"/>
      <body name="forearm" pos="0.30 0 0">
        <joint name="elbow" range="-0.1 2.8" actuatorfrcrange="-50 50"/>
        <inertial pos="0.135 0 0" mass="1.2" diaginertia="0.0006 0.00729 0.00729"/>
        <geom type="capsule" fromto="0 0 0 0.27 0 0" size="0.035"/>
        <body name="hand" pos="0.27 0 0">
          <joint name="wrist" range="-1.4 1.4" actuatorfrcrange="-10 10"/>
          <inertial pos="0.095 0 0" mass="0.45" diaginertia="0.0001 0.00135 0.00135"/>
          <geom type="capsule" fromto="0 0 0 0.17 0 0" size="0.025"/>
          <site name="tip" pos="0.19 0 0" size="0.01"/>
        </body>
      </body>
    </body>

    <!-- the dart in flight (rendering only, placed by the environment) -->
    <body name="dart" mocap="true" pos="-1 0 0.05">
      <geom type="capsule" fromto="-0.08 0 0 0.06 0 0" size="0.008" rgba="0.95 0.75 0.1 1"/>
    </body>
  </worldbody>

  <actuator>
    <general name="servo_shoulder" joint="shoulder" gainprm="2200" biastype="affine" biasprm="0 -2200 -40"/>
    <general name="servo_elbow" joint="elbow" gainprm="580" biastype="affine" biasprm="0 -580 -10"/>
    <general name="servo_wrist" joint="wrist" gainprm="35" biastype="affine" biasprm="0 -35 -0.6"/>
    <general name="mult_shoulder" joint="shoulder" gaintype="affine" gainprm="0 -2200 -40"/>
    <general name="mult_elbow" joint="elbow" gaintype="affine" gainprm="0 -580 -10"/>
    <general name="mult_wrist" joint="wrist" gaintype="affine" gainprm="0 -35 -0.6"/>
  </actuator>
</mujoco>
