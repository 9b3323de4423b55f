<!-- corimp HalfCheetah: planar cheetah with the dynamics of Gym's HalfCheetah-v2/v3 (MuJoCo 2.2).

  Written for corimp from the published facts of Gym's model: the same bodies, geoms, joints, ranges,
  gears, compiler settings, defaults and timestep. Visual-only assets (textures, materials, lights) are
  left out because nothing here renders.

  Inertia: Gym's file lets MuJoCo derive it from the geoms. MuJoCo before 2.1.2 (mujoco-py 1.50 / 2.0,
  which made D4RL's datasets) approximated each capsule by a cylinder extended by r/2 at both ends;
  2.1.2 made capsule inertia exact, which changes body masses by up to 8 percent. Each body therefore
  states that older inertia explicitly (density 1000, scaled by settotalmass to 14 kg; the values
  already sum to 14), so MuJoCo 2.2 simulates the robot D4RL's reference returns were measured on.

  qpos / qvel (nq = nv = 9): rootx (slide), rootz (slide), rooty (hinge), bthigh, bshin, bfoot,
  fthigh, fshin, ffoot.  ctrl (nu = 6): torques on the six leg hinges, ctrlrange [-1, 1].
  The env steps this model 5 times per action: dt = 0.05 s.
-->
<mujoco model="corimp_half_cheetah">
  <compiler angle="radian" coordinate="local" inertiafromgeom="false" settotalmass="14"/>
  <option timestep="0.01" gravity="0 0 -9.81"/>

  <default>
    <joint limited="true" armature="0.1" damping="0.01" stiffness="8"
           solreflimit="0.02 1" solimplimit="0 0.8 0.03"/>
    <geom type="capsule" contype="1" conaffinity="0" condim="3" friction="0.4 0.1 0.1"
          solref="0.02 1" solimp="0 0.8 0.01" rgba="0.8 0.6 0.4 1"/>
    <motor ctrllimited="true" ctrlrange="-1 1"/>
  </default>

  <worldbody>
    <!-- The floor is the only geom the cheetah collides with (body geoms have conaffinity 0). -->
    <geom name="floor" type="plane" size="40 40 40" pos="0 0 0" conaffinity="1" condim="3"
          rgba="0.8 0.9 0.8 1"/>

    <body name="torso" pos="0 0 0.7">
      <inertial pos="0.149137931 0 0.02485632184" quat="0.5223010559 0.4766566972 0.4766566972 0.5223010559" mass="6.360313316" diaginertia="0.8944536067 0.883565022 0.01761779619"/>
      <!-- Planar root: free in x, z and pitch, with no armature, damping, stiffness or limits. -->
      <joint name="rootx" type="slide" axis="1 0 0" pos="0 0 0" limited="false" armature="0" damping="0" stiffness="0"/>
      <joint name="rootz" type="slide" axis="0 0 1" pos="0 0 0" limited="false" armature="0" damping="0" stiffness="0"/>
      <joint name="rooty" type="hinge" axis="0 1 0" pos="0 0 0" limited="false" armature="0" damping="0" stiffness="0"/>
      <geom name="torso" fromto="-0.5 0 0 0.5 0 0" size="0.046"/>
      <geom name="head" pos="0.6 0 0.1" axisangle="0 1 0 0.87" size="0.046 0.15"/>

      <body name="bthigh" pos="-0.5 0 0">
        <inertial pos="0.1 0 -0.13" quat="-0.3232895669 0 -0.9463000877 0" mass="1.535248042" diaginertia="0.01525575979 0.01525575979 0.001624292428"/>
        <joint name="bthigh" type="hinge" axis="0 1 0" pos="0 0 0" range="-0.52 1.05" stiffness="240" damping="6"/>
        <geom name="bthigh" pos="0.1 0 -0.13" axisangle="0 1 0 -3.8" size="0.046 0.145"/>
        <body name="bshin" pos="0.16 0 -0.25">
          <inertial pos="-0.14 0 -0.07" quat="0.5276199315 0 -0.8494805518 0" mass="1.580939948" diaginertia="0.01660830113 0.01660830113 0.001672634465"/>
          <joint name="bshin" type="hinge" axis="0 1 0" pos="0 0 0" range="-0.785 0.785" stiffness="180" damping="4.5"/>
          <geom name="bshin" pos="-0.14 0 -0.07" axisangle="0 1 0 -2.03" size="0.046 0.15" rgba="0.9 0.6 0.6 1"/>
          <body name="bfoot" pos="-0.28 0 -0.14">
            <inertial pos="0.03 0 -0.097" quat="0.9909013312 0 -0.134590311 0" mass="1.069190601" diaginertia="0.005444318538 0.005444318538 0.001131203655"/>
            <joint name="bfoot" type="hinge" axis="0 1 0" pos="0 0 0" range="-0.4 0.785" stiffness="120" damping="3"/>
            <geom name="bfoot" pos="0.03 0 -0.097" axisangle="0 1 0 -0.27" size="0.046 0.094" rgba="0.9 0.6 0.6 1"/>
          </body>
        </body>
      </body>

      <body name="fthigh" pos="0.5 0 0">
        <inertial pos="-0.07 0 -0.12" quat="0.9663899781 0 0.2570805519 0" mass="1.425587467" diaginertia="0.01231850131 0.01231850131 0.00150827154"/>
        <joint name="fthigh" type="hinge" axis="0 1 0" pos="0 0 0" range="-1 0.7" stiffness="180" damping="4.5"/>
        <geom name="fthigh" pos="-0.07 0 -0.12" axisangle="0 1 0 0.52" size="0.046 0.133"/>
        <body name="fshin" pos="-0.14 0 -0.24">
          <inertial pos="0.065 0 -0.09" quat="0.9553364891 0 -0.2955202067 0" mass="1.178851175" diaginertia="0.007162699739 0.007162699739 0.001247224543"/>
          <joint name="fshin" type="hinge" axis="0 1 0" pos="0 0 0" range="-1.2 0.87" stiffness="120" damping="3"/>
          <geom name="fshin" pos="0.065 0 -0.09" axisangle="0 1 0 -0.6" size="0.046 0.106" rgba="0.9 0.6 0.6 1"/>
          <body name="ffoot" pos="0.13 0 -0.18">
            <inertial pos="0.045 0 -0.07" quat="0.9553364891 0 -0.2955202067 0" mass="0.8498694517" diaginertia="0.002899754569 0.002899754569 0.0008991618799"/>
            <joint name="ffoot" type="hinge" axis="0 1 0" pos="0 0 0" range="-0.5 0.5" stiffness="60" damping="1.5"/>
            <geom name="ffoot" pos="0.045 0 -0.07" axisangle="0 1 0 -0.6" size="0.046 0.07" rgba="0.9 0.6 0.6 1"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <actuator>
    <motor name="bthigh" joint="bthigh" gear="120"/>
    <motor name="bshin"  joint="bshin"  gear="90"/>
    <motor name="bfoot"  joint="bfoot"  gear="60"/>
    <motor name="fthigh" joint="fthigh" gear="120"/>
    <motor name="fshin"  joint="fshin"  gear="60"/>
    <motor name="ffoot"  joint="ffoot"  gear="30"/>
  </actuator>
</mujoco>
