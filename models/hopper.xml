<!-- corimp Hopper: planar one-legged hopper with the dynamics of Gym's Hopper-v2/v3 (MuJoCo 2.2).

  Written for corimp from the published facts of Gym's model: the same bodies, geoms, joints, ranges,
  gears, compiler settings, defaults, integrator and timestep. Visual-only assets are left out.
  Positions are global (coordinate="global"), as in Gym's file, so joint and geom positions below are
  world coordinates of the model at qpos0.

  Inertia: Gym's file lets MuJoCo derive it from the geoms. MuJoCo before 2.1.2 (mujoco-py 1.50 / 2.0,
  which made D4RL's datasets) approximated each capsule by a cylinder extended by r/2 at both ends;
  2.1.2 made capsule inertia exact, which changes body masses by up to 8 percent. Each body therefore
  states that older inertia explicitly (density 1000, positions global like the rest of the file),
  so MuJoCo 2.2 simulates the robot D4RL's reference returns were measured on.

  qpos / qvel (nq = nv = 6): rootx (slide), rootz (slide, ref 1.25 so qpos0 = 1.25), rooty (hinge),
  thigh_joint, leg_joint, foot_joint.  ctrl (nu = 3): gear 200 each, ctrlrange [-1, 1].
  The env steps this model 4 times per action: dt = 0.008 s.
-->
<mujoco model="corimp_hopper">
  <compiler angle="degree" coordinate="global" inertiafromgeom="false"/>
  <option timestep="0.002" integrator="RK4"/>

  <default>
    <joint limited="true" armature="1" damping="1"/>
    <geom type="capsule" contype="1" conaffinity="1" condim="1" margin="0.001"
          solref="0.02 1" solimp="0.8 0.8 0.01" rgba="0.8 0.6 0.4 1"/>
    <!-- Gym's default motor range; every actuator below widens it to [-1, 1]. -->
    <motor ctrllimited="true" ctrlrange="-0.4 0.4"/>
  </default>

  <worldbody>
    <geom name="floor" type="plane" size="20 20 0.125" pos="0 0 0" conaffinity="1" condim="3"
          rgba="0.8 0.9 0.8 1"/>

    <body name="torso" pos="0 0 1.25">
      <inertial pos="0 0 1.25" mass="3.534291735" diaginertia="0.06185010537 0.06185010537 0.004417864669"/>
      <joint name="rootx" type="slide" axis="1 0 0" pos="0 0 0" limited="false" armature="0" damping="0" stiffness="0"/>
      <joint name="rootz" type="slide" axis="0 0 1" pos="0 0 0" ref="1.25" limited="false" armature="0" damping="0" stiffness="0"/>
      <joint name="rooty" type="hinge" axis="0 1 0" pos="0 0 1.25" limited="false" armature="0" damping="0" stiffness="0"/>
      <geom name="torso_geom" fromto="0 0 1.45 0 0 1.05" size="0.05" friction="0.9"/>

      <body name="thigh" pos="0 0 1.05">
        <inertial pos="0 0 0.825" mass="3.926990817" diaginertia="0.08426667795 0.08426667795 0.004908738521"/>
        <joint name="thigh_joint" type="hinge" axis="0 -1 0" pos="0 0 1.05" range="-150 0"/>
        <geom name="thigh_geom" fromto="0 0 1.05 0 0 0.6" size="0.05" friction="0.9"/>
        <body name="leg" pos="0 0 0.35">
          <inertial pos="0 0 0.35" mass="2.714336053" diaginertia="0.0670441005 0.0670441005 0.002171468842"/>
          <joint name="leg_joint" type="hinge" axis="0 -1 0" pos="0 0 0.6" range="-150 0"/>
          <geom name="leg_geom" fromto="0 0 0.6 0 0 0.1" size="0.04" friction="0.9"/>
          <body name="foot" pos="0.13 0 0">
            <inertial pos="0.065 0 0.1" quat="0.7071067812 0 -0.7071067812 0" mass="5.089380099" diaginertia="0.09046373126 0.09046373126 0.009160884178"/>
            <joint name="foot_joint" type="hinge" axis="0 -1 0" pos="0 0 0.1" range="-45 45"/>
            <geom name="foot_geom" fromto="-0.13 0 0.1 0.26 0 0.1" size="0.06" friction="2.0"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <actuator>
    <motor name="thigh" joint="thigh_joint" gear="200" ctrllimited="true" ctrlrange="-1 1"/>
    <motor name="leg"   joint="leg_joint"   gear="200" ctrllimited="true" ctrlrange="-1 1"/>
    <motor name="foot"  joint="foot_joint"  gear="200" ctrllimited="true" ctrlrange="-1 1"/>
  </actuator>
</mujoco>
