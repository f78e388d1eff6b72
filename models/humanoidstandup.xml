<!-- e2dc humanoid for the stand-up task, equivalent to Gym's HumanoidStandup-v4: the humanoid of
     humanoid.xml lying on its back (torso at z 0.105, spine and legs laid along +x; the arms keep
     their standing offsets, as in the public model). Same joints, motors, gears, solver and
     timestep as humanoid.xml: nq 24, nv 23, nu 17, 14 bodies with the world. -->
<mujoco model="e2dc_humanoidstandup">
  <compiler angle="degree" coordinate="local" inertiafromgeom="true"/>
  <option timestep="0.003" integrator="RK4" solver="PGS" iterations="50" gravity="0 0 -9.81"/>
  <default>
    <joint limited="true" armature="1" damping="1"/>
    <geom contype="1" conaffinity="1" condim="1" margin="0.001" rgba="0.8 0.6 0.4 1"/>
    <motor ctrllimited="true" ctrlrange="-0.4 0.4"/>
    <!-- Abdomen and hip hinges: stiff and damped; the rest keep the defaults. -->
    <default class="abdomen">
      <joint armature="0.02" damping="5"/>
    </default>
    <default class="hip">
      <joint armature="0.01" damping="5" stiffness="10"/>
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
    <geom name="floor" type="plane" material="floor" size="20 20 0.125" condim="3" friction="1 0.1 0.1"
          rgba="0.8 0.9 0.8 1"/>
    <body name="torso" pos="0 0 0.105">
      <joint name="root" type="free" limited="false" armature="0" damping="0" stiffness="0"/>
      <geom name="torso1" type="capsule" fromto="0 -0.07 0 0 0.07 0" size="0.07"/>
      <geom name="head" type="sphere" pos="-0.15 0 0" size="0.09"/>
      <geom name="uwaist" type="capsule" fromto="0.11 -0.06 0 0.11 0.06 0" size="0.06"/>
      <body name="lwaist" pos="0.21 0 0" quat="1 0 -0.002 0">
        <geom name="lwaist" type="capsule" fromto="0 -0.06 0 0 0.06 0" size="0.06"/>
        <joint name="abdomen_z" class="abdomen" type="hinge" pos="0 0 0.065" axis="0 0 1"
               range="-45 45" stiffness="20"/>
        <joint name="abdomen_y" class="abdomen" type="hinge" pos="0 0 0.065" axis="0 1 0"
               range="-75 30" stiffness="10"/>
        <body name="pelvis" pos="0.165 0 0" quat="1 0 -0.002 0">
          <joint name="abdomen_x" class="abdomen" type="hinge" pos="0 0 0.1" axis="1 0 0"
                 range="-35 35" stiffness="10"/>
          <geom name="butt" type="capsule" fromto="-0.02 -0.07 0 -0.02 0.07 0" size="0.09"/>
          <body name="right_thigh" pos="0 -0.1 0">
            <joint name="right_hip_x" class="hip" type="hinge" axis="1 0 0" range="-25 5"/>
            <joint name="right_hip_z" class="hip" type="hinge" axis="0 0 1" range="-60 35"/>
            <joint name="right_hip_y" class="hip" type="hinge" axis="0 1 0" range="-110 20"
                   armature="0.008" stiffness="20"/>
            <geom name="right_thigh1" type="capsule" fromto="0 0 0 0.34 0.01 0" size="0.06"/>
            <body name="right_shin" pos="0.403 0.01 0">
              <joint name="right_knee" type="hinge" pos="0 0 0.02" axis="0 -1 0" range="-160 -2"
                     armature="0.006"/>
              <geom name="right_shin1" type="capsule" fromto="0 0 0 0.3 0 0" size="0.049"/>
              <body name="right_foot" pos="0.35 0 -0.1">
                <geom name="right_foot" type="sphere" pos="0 0 0.1" size="0.075"/>
              </body>
            </body>
          </body>
          <body name="left_thigh" pos="0 0.1 0">
            <joint name="left_hip_x" class="hip" type="hinge" axis="-1 0 0" range="-25 5"/>
            <joint name="left_hip_z" class="hip" type="hinge" axis="0 0 -1" range="-60 35"/>
            <joint name="left_hip_y" class="hip" type="hinge" axis="0 1 0" range="-120 20"
                   stiffness="20"/>
            <geom name="left_thigh1" type="capsule" fromto="0 0 0 0.34 -0.01 0" size="0.06"/>
            <body name="left_shin" pos="0.403 -0.01 0">
              <joint name="left_knee" type="hinge" pos="0 0 0.02" axis="0 -1 0" range="-160 -2"
                     armature="0.006" stiffness="1"/>
              <geom name="left_shin1" type="capsule" fromto="0 0 0 0.3 0 0" size="0.049"/>
              <body name="left_foot" pos="0.35 0 -0.1">
                <geom name="left_foot" type="sphere" pos="0 0 0.1" size="0.075"/>
              </body>
            </body>
          </body>
        </body>
      </body>
      <body name="right_upper_arm" pos="0 -0.17 0.06">
        <joint name="right_shoulder1" type="hinge" axis="2 1 1" range="-85 60" armature="0.0068"
               stiffness="1"/>
        <joint name="right_shoulder2" type="hinge" axis="0 -1 1" range="-85 60" armature="0.0051"
               stiffness="1"/>
        <geom name="right_uarm1" type="capsule" fromto="0 0 0 0.16 -0.16 -0.16" size="0.04 0.16"/>
        <body name="right_lower_arm" pos="0.18 -0.18 -0.18">
          <joint name="right_elbow" type="hinge" axis="0 -1 1" range="-90 50" armature="0.0028"
                 stiffness="0"/>
          <geom name="right_larm" type="capsule" fromto="0.01 0.01 0.01 0.17 0.17 0.17"
                size="0.031"/>
          <geom name="right_hand" type="sphere" pos="0.18 0.18 0.18" size="0.04"/>
        </body>
      </body>
      <body name="left_upper_arm" pos="0 0.17 0.06">
        <joint name="left_shoulder1" type="hinge" axis="2 -1 1" range="-60 85" armature="0.0068"
               stiffness="1"/>
        <joint name="left_shoulder2" type="hinge" axis="0 1 1" range="-60 85" armature="0.0051"
               stiffness="1"/>
        <geom name="left_uarm1" type="capsule" fromto="0 0 0 0.16 0.16 -0.16" size="0.04 0.16"/>
        <body name="left_lower_arm" pos="0.18 0.18 -0.18">
          <joint name="left_elbow" type="hinge" axis="0 -1 -1" range="-90 50" armature="0.0028"
                 stiffness="0"/>
          <geom name="left_larm" type="capsule" fromto="0.01 -0.01 0.01 0.17 -0.17 0.17"
                size="0.031"/>
          <geom name="left_hand" type="sphere" pos="0.18 -0.18 0.18" size="0.04"/>
        </body>
      </body>
    </body>
  </worldbody>
  <!-- Hip-knee tendons of the public model; they carry no force (no actuator, limit or spring). -->
  <tendon>
    <fixed name="left_hipknee">
      <joint joint="left_hip_y" coef="-1"/>
      <joint joint="left_knee" coef="1"/>
    </fixed>
    <fixed name="right_hipknee">
      <joint joint="right_hip_y" coef="-1"/>
      <joint joint="right_knee" coef="1"/>
    </fixed>
  </tendon>
  <actuator>
    <motor name="abdomen_y" joint="abdomen_y" gear="100"/>
    <motor name="abdomen_z" joint="abdomen_z" gear="100"/>
    <motor name="abdomen_x" joint="abdomen_x" gear="100"/>
    <motor name="right_hip_x" joint="right_hip_x" gear="100"/>
    <motor name="right_hip_z" joint="right_hip_z" gear="100"/>
    <motor name="right_hip_y" joint="right_hip_y" gear="300"/>
    <motor name="right_knee" joint="right_knee" gear="200"/>
    <motor name="left_hip_x" joint="left_hip_x" gear="100"/>
    <motor name="left_hip_z" joint="left_hip_z" gear="100"/>
    <motor name="left_hip_y" joint="left_hip_y" gear="300"/>
    <motor name="left_knee" joint="left_knee" gear="200"/>
    <motor name="right_shoulder1" joint="right_shoulder1" gear="25"/>
    <motor name="right_shoulder2" joint="right_shoulder2" gear="25"/>
    <motor name="right_elbow" joint="right_elbow" gear="25"/>
    <motor name="left_shoulder1" joint="left_shoulder1" gear="25"/>
    <motor name="left_shoulder2" joint="left_shoulder2" gear="25"/>
    <motor name="left_elbow" joint="left_elbow" gear="25"/>
  </actuator>
</mujoco>
