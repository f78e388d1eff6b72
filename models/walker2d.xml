<!-- e2dc walker, equivalent to Gym's Walker2d-v4: a planar biped (torso and two legs of thigh,
     leg, foot capsules). The root moves in the x-z plane; rootz has ref 1.25, so qpos[1] is the
     torso's height. Six hinges are driven by motors with ctrl range +-1 and gear 100. The right
     foot has friction 0.9, the left 1.9 (as in the public model). RK4 at 0.002 s; the task steps
     it 4 times per action (dt 0.008 s). nq 9, nv 9, nu 6. Body frames sit at their joints (local
     coordinates); the geometry is that of the public model, written there in global coordinates. -->
<mujoco model="e2dc_walker2d">
  <compiler angle="degree" coordinate="local" inertiafromgeom="true"/>
  <option timestep="0.002" integrator="RK4" gravity="0 0 -9.81"/>
  <default>
    <joint limited="true" armature="0.01" damping="0.1"/>
    <!-- Body geoms collide with the floor only (conaffinity 0 among themselves). -->
    <geom type="capsule" contype="1" conaffinity="0" condim="3" density="1000"
          friction="0.9 0.1 0.1" rgba="0.8 0.6 0.4 1"/>
    <default class="root">
      <joint limited="false" armature="0" damping="0" stiffness="0"/>
    </default>
    <default class="left">
      <geom rgba="0.7 0.3 0.6 1"/>
    </default>
  </default>
  <!-- Looks only (no effect on the physics): a checker floor and a gradient sky, for
       videos (e2dc_record); without the floor's reflection, which doubles a frame's time. -->
  <asset>
    <texture name="sky" type="skybox" builtin="gradient" rgb1=".4 .5 .6" rgb2="0 0 0" width="100"
             height="100"/>
    <texture name="floor_checker" type="2d" builtin="checker" rgb1=".27 .32 .37" rgb2=".32 .37 .42"
             width="100" height="100"/>
    <material name="floor" texture="floor_checker" texrepeat="60 60"/>
  </asset>
  <worldbody>
    <light name="sun" pos="0 0 1.3" dir="0 0 -1.3" directional="true" diffuse="1 1 1"/>
    <geom name="floor" type="plane" material="floor" size="40 40 40" conaffinity="1" friction="0.7 0.1 0.1"
          rgba="0.8 0.9 0.8 1"/>
    <body name="torso" pos="0 0 1.25">
      <joint name="rootx" class="root" type="slide" axis="1 0 0"/>
      <joint name="rootz" class="root" type="slide" axis="0 0 1" ref="1.25"/>
      <joint name="rooty" class="root" type="hinge" axis="0 1 0"/>
      <geom name="torso_geom" fromto="0 0 0.2 0 0 -0.2" size="0.05"/>
      <body name="thigh" pos="0 0 -0.2">
        <joint name="thigh_joint" type="hinge" axis="0 -1 0" range="-150 0"/>
        <geom name="thigh_geom" fromto="0 0 0 0 0 -0.45" size="0.05"/>
        <body name="leg" pos="0 0 -0.45">
          <joint name="leg_joint" type="hinge" axis="0 -1 0" range="-150 0"/>
          <geom name="leg_geom" fromto="0 0 0 0 0 -0.5" size="0.04"/>
          <body name="foot" pos="0 0 -0.5">
            <joint name="foot_joint" type="hinge" axis="0 -1 0" range="-45 45"/>
            <geom name="foot_geom" fromto="0 0 0 0.2 0 0" size="0.06" friction="0.9 0.1 0.1"/>
          </body>
        </body>
      </body>
      <body name="thigh_left" pos="0 0 -0.2" childclass="left">
        <joint name="thigh_left_joint" type="hinge" axis="0 -1 0" range="-150 0"/>
        <geom name="thigh_left_geom" fromto="0 0 0 0 0 -0.45" size="0.05"/>
        <body name="leg_left" pos="0 0 -0.45">
          <joint name="leg_left_joint" type="hinge" axis="0 -1 0" range="-150 0"/>
          <geom name="leg_left_geom" fromto="0 0 0 0 0 -0.5" size="0.04"/>
          <body name="foot_left" pos="0 0 -0.5">
            <joint name="foot_left_joint" type="hinge" axis="0 -1 0" range="-45 45"/>
            <geom name="foot_left_geom" fromto="0 0 0 0.2 0 0" size="0.06" friction="1.9 0.1 0.1"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
  <actuator>
    <motor name="thigh" joint="thigh_joint" gear="100" ctrllimited="true" ctrlrange="-1 1"/>
    <motor name="leg" joint="leg_joint" gear="100" ctrllimited="true" ctrlrange="-1 1"/>
    <motor name="foot" joint="foot_joint" gear="100" ctrllimited="true" ctrlrange="-1 1"/>
    <motor name="thigh_left" joint="thigh_left_joint" gear="100" ctrllimited="true" ctrlrange="-1 1"/>
    <motor name="leg_left" joint="leg_left_joint" gear="100" ctrllimited="true" ctrlrange="-1 1"/>
    <motor name="foot_left" joint="foot_left_joint" gear="100" ctrllimited="true" ctrlrange="-1 1"/>
  </actuator>
</mujoco>
