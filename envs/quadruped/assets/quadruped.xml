<mujoco model="quadruped">
<!--
  Quadruped of Lawrence (2009), section 3.3, for MuJoCo.

  Torso (0.5 x 0.24 x 0.08 m box) on a free joint; four legs, each with three hinges at the hip/shoulder
  (abduction about the body's x axis, flexion about y, rotation about the thigh's z axis) and one knee/elbow hinge
  (16 actuated joints). Right-side abduction and rotation axes are mirrored, so equal joint angles give mirror-image
  postures on both sides and the gait's "right = left half a period later" rule is a pure time shift.
  Thigh and shin are 0.14 m; only the feet (spheres, r = 0.03 m) and the torso collide, and only with the floor.
  Total mass 12.25 kg (torso 9.6 kg).

  Simulation settings (chosen for stable, fast contact simulation; see envs/quadruped/model.py):
  * timestep 5 ms: a 3-s trial is 600 steps; scores agree within a few percent with 1 ms (converged);
  * implicitfast integrator: the PD servos' derivative gains and joint damping are integrated implicitly,
    so the stiff eq. 3.5 controller stays stable at this step;
  * Newton solver, pyramidal friction cones, at most 20 iterations (typically 1-5 are used);
  * default soft contacts (solref 0.02 1), friction 1.0; the touch sites around the feet measure the
    normal (upward, on flat ground) contact force.
  Actuators follow envs/_mujoco/pd_control.py: servo_<joint> for all 16 joints, then mult_<joint>, so the
  noisy PD law of eq. 3.5 runs inside mj_step; torque limits are the joints' actuatorfrcrange.
-->
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.005" integrator="implicitfast" solver="Newton" iterations="20" ls_iterations="10" cone="pyramidal">
    <flag energy="disable"/>
  </option>
  <visual>
    <global offwidth="640" offheight="480"/>
    <headlight ambient="0.35 0.35 0.35" diffuse="0.5 0.5 0.5" specular="0.1 0.1 0.1"/>
  </visual>
  <asset>
    <texture name="sky" type="skybox" builtin="gradient" rgb1="0.55 0.7 0.9" rgb2="0.15 0.2 0.3" width="64" height="64"/>
    <texture name="grid" type="2d" builtin="checker" rgb1="0.3 0.35 0.4" rgb2="0.22 0.26 0.3" width="300" height="300"/>
    <material name="grid" texture="grid" texrepeat="8 8" texuniform="true" reflectance="0.1"/>
  </asset>
  <default>
    <geom contype="0" conaffinity="0" condim="3" friction="1 0.01 0.001" density="1000" rgba="0.7 0.6 0.4 1"/>
    <joint type="hinge" armature="0.02" damping="0.2"/>
    <default class="foot">
      <geom type="sphere" size="0.03" contype="1" rgba="0.2 0.2 0.2 1"/>
      <site type="sphere" size="0.035" rgba="1 0 0 0"/>
    </default>
  </default>
  <worldbody>
    <geom name="floor" type="plane" size="0 0 0.05" conaffinity="1" material="grid"/>
    <body name="torso" pos="0 0 0.29">
      <light name="sun" mode="trackcom" pos="0 0 2.5" dir="0 0 -1" directional="true" diffuse="0.6 0.6 0.6"/>
      <camera name="track" mode="trackcom" pos="0.4 -1.6 0.5" xyaxes="1 0.25 0 -0.06 0.3 1"/>
      <freejoint name="root"/>
      <geom name="torso" type="box" size="0.25 0.12 0.04" contype="1" rgba="0.85 0.55 0.2 1"/>
      <body name="lf_hip" pos="0.22 0.16 0">
        <joint name="lf_abd" axis="1 0 0" range="-0.6 0.6" actuatorfrcrange="-30 30"/>
        <joint name="lf_flex" axis="0 1 0" range="-1.5 1.5" actuatorfrcrange="-40 40"/>
        <joint name="lf_rot" axis="0 0 1" range="-0.6 0.6" actuatorfrcrange="-20 20"/>
        <geom name="lf_thigh" type="capsule" fromto="0 0 0 0 0 -0.14" size="0.025"/>
        <body name="lf_shin" pos="0 0 -0.14">
          <joint name="lf_knee" axis="0 1 0" range="-2.4 0.0" actuatorfrcrange="-40 40"/>
          <geom name="lf_shin" type="capsule" fromto="0 0 0 0 0 -0.14" size="0.02"/>
          <geom name="lf_foot" class="foot" pos="0 0 -0.14"/>
          <site name="lf_foot" class="foot" pos="0 0 -0.14"/>
        </body>
      </body>
      <body name="rf_hip" pos="0.22 -0.16 0">
        <joint name="rf_abd" axis="-1 0 0" range="-0.6 0.6" actuatorfrcrange="-30 30"/>
        <joint name="rf_flex" axis="0 1 0" range="-1.5 1.5" actuatorfrcrange="-40 40"/>
        <joint name="rf_rot" axis="0 0 -1" range="-0.6 0.6" actuatorfrcrange="-20 20"/>
        <geom name="rf_thigh" type="capsule" fromto="0 0 0 0 0 -0.14" size="0.025"/>
        <body name="rf_shin" pos="0 0 -0.14">
          <joint name="rf_knee" axis="0 1 0" range="-2.4 0.0" actuatorfrcrange="-40 40"/>
          <geom name="rf_shin" type="capsule" fromto="0 0 0 0 0 -0.14" size="0.02"/>
          <geom name="rf_foot" class="foot" pos="0 0 -0.14"/>
          <site name="rf_foot" class="foot" pos="0 0 -0.14"/>
        </body>
      </body>
      <body name="lh_hip" pos="-0.22 0.16 0">
        <joint name="lh_abd" axis="1 0 0" range="-0.6 0.6" actuatorfrcrange="-30 30"/>
        <joint name="lh_flex" axis="0 1 0" range="-1.5 1.5" actuatorfrcrange="-40 40"/>
        <joint name="lh_rot" axis="0 0 1" range="-0.6 0.6" actuatorfrcrange="-20 20"/>
        <geom name="lh_thigh" type="capsule" fromto="0 0 0 0 0 -0.14" size="0.025"/>
        <body name="lh_shin" pos="0 0 -0.14">
          <joint name="lh_knee" axis="0 1 0" range="-2.4 0.0" actuatorfrcrange="-40 40"/>
          <geom name="lh_shin" type="capsule" fromto="0 0 0 0 0 -0.14" size="0.02"/>
          <geom name="lh_foot" class="foot" pos="0 0 -0.14"/>
          <site name="lh_foot" class="foot" pos="0 0 -0.14"/>
        </body>
      </body>
      <body name="rh_hip" pos="-0.22 -0.16 0">
        <joint name="rh_abd" axis="-1 0 0" range="-0.6 0.6" actuatorfrcrange="-30 30"/>
        <joint name="rh_flex" axis="0 1 0" range="-1.5 1.5" actuatorfrcrange="-40 40"/>
        <joint name="rh_rot" axis="0 0 -1" range="-0.6 0.6" actuatorfrcrange="-20 20"/>
        <geom name="rh_thigh" type="capsule" fromto="0 0 0 0 0 -0.14" size="0.025"/>
        <body name="rh_shin" pos="0 0 -0.14">
          <joint name="rh_knee" axis="0 1 0" range="-2.4 0.0" actuatorfrcrange="-40 40"/>
          <geom name="rh_shin" type="capsule" fromto="0 0 0 0 0 -0.14" size="0.02"/>
          <geom name="rh_foot" class="foot" pos="0 0 -0.14"/>
          <site name="rh_foot" class="foot" pos="0 0 -0.14"/>
        </body>
      </body>
    </body>
  </worldbody>
  <actuator>
    <general name="servo_lf_abd" joint="lf_abd" gainprm="90.0" biasprm="0 -90.0 -2.449489742783178" biastype="affine"/>
    <general name="servo_lf_flex" joint="lf_flex" gainprm="90.0" biasprm="0 -90.0 -2.449489742783178" biastype="affine"/>
    <general name="servo_lf_rot" joint="lf_rot" gainprm="45.0" biasprm="0 -45.0 -1.224744871391589" biastype="affine"/>
    <general name="servo_lf_knee" joint="lf_knee" gainprm="90.0" biasprm="0 -90.0 -2.449489742783178" biastype="affine"/>
    <general name="servo_rf_abd" joint="rf_abd" gainprm="90.0" biasprm="0 -90.0 -2.449489742783178" biastype="affine"/>
    <general name="servo_rf_flex" joint="rf_flex" gainprm="90.0" biasprm="0 -90.0 -2.449489742783178" biastype="affine"/>
    <general name="servo_rf_rot" joint="rf_rot" gainprm="45.0" biasprm="0 -45.0 -1.224744871391589" biastype="affine"/>
    <general name="servo_rf_knee" joint="rf_knee" gainprm="90.0" biasprm="0 -90.0 -2.449489742783178" biastype="affine"/>
    <general name="servo_lh_abd" joint="lh_abd" gainprm="90.0" biasprm="0 -90.0 -2.449489742783178" biastype="affine"/>
    <general name="servo_lh_flex" joint="lh_flex" gainprm="90.0" biasprm="0 -90.0 -2.449489742783178" biastype="affine"/>
    <general name="servo_lh_rot" joint="lh_rot" gainprm="45.0" biasprm="0 -45.0 -1.224744871391589" biastype="affine"/>
    <general name="servo_lh_knee" joint="lh_knee" gainprm="90.0" biasprm="0 -90.0 -2.449489742783178" biastype="affine"/>
    <general name="servo_rh_abd" joint="rh_abd" gainprm="90.0" biasprm="0 -90.0 -2.449489742783178" biastype="affine"/>
    <general name="servo_rh_flex" joint="rh_flex" gainprm="90.0" biasprm="0 -90.0 -2.449489742783178" biastype="affine"/>
    <general name="servo_rh_rot" joint="rh_rot" gainprm="45.0" biasprm="0 -45.0 -1.224744871391589" biastype="affine"/>
    <general name="servo_rh_knee" joint="rh_knee" gainprm="90.0" biasprm="0 -90.0 -2.449489742783178" biastype="affine"/>
    <general name="mult_lf_abd" joint="lf_abd" gaintype="affine" gainprm="0 -90.0 -2.449489742783178"/>
    <general name="mult_lf_flex" joint="lf_flex" gaintype="affine" gainprm="0 -90.0 -2.449489742783178"/>
    <general name="mult_lf_rot" joint="lf_rot" gaintype="affine" gainprm="0 -45.0 -1.224744871391589"/>
    <general name="mult_lf_knee" joint="lf_knee" gaintype="affine" gainprm="0 -90.0 -2.449489742783178"/>
    <general name="mult_rf_abd" joint="rf_abd" gaintype="affine" gainprm="0 -90.0 -2.449489742783178"/>
    <general name="mult_rf_flex" joint="rf_flex" gaintype="affine" gainprm="0 -90.0 -2.449489742783178"/>
    <general name="mult_rf_rot" joint="rf_rot" gaintype="affine" gainprm="0 -45.0 -1.224744871391589"/>
    <general name="mult_rf_knee" joint="rf_knee" gaintype="affine" gainprm="0 -90.0 -2.449489742783178"/>
    <general name="mult_lh_abd" joint="lh_abd" gaintype="affine" gainprm="0 -90.0 -2.449489742783178"/>
    <general name="mult_lh_flex" joint="lh_flex" gaintype="affine" gainprm="0 -90.0 -2.449489742783178"/>
    <general name="mult_lh_rot" joint="lh_rot" gaintype="affine" gainprm="0 -45.0 -1.224744871391589"/>
    <general name="mult_lh_knee" joint="lh_knee" gaintype="affine" gainprm="0 -90.0 -2.449489742783178"/>
    <general name="mult_rh_abd" joint="rh_abd" gaintype="affine" gainprm="0 -90.0 -2.449489742783178"/>
    <general name="mult_rh_flex" joint="rh_flex" gaintype="affine" gainprm="0 -90.0 -2.449489742783178"/>
    <general name="mult_rh_rot" joint="rh_rot" gaintype="affine" gainprm="0 -45.0 -1.224744871391589"/>
    <general name="mult_rh_knee" joint="rh_knee" gaintype="affine" gainprm="0 -90.0 -2.449489742783178"/>
  </actuator>
  <sensor>
    <touch name="lf_touch" site="lf_foot"/>
    <touch name="rf_touch" site="rf_foot"/>
    <touch name="lh_touch" site="lh_foot"/>
    <touch name="rh_touch" site="rh_foot"/>
  </sensor>
</mujoco>
