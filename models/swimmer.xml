<!-- e2dc swimmer, equivalent to Gym's Swimmer-v4: a three-link planar swimmer in a viscous fluid
     (viscosity 0.1, density 4000). The front link moves in the x-y plane (slider1, slider2 and the
     free_body_rot hinge); two hinges between the links are driven by motors with ctrl range +-1 and
     gear 150. Only predefined pairs collide and there are none, so nothing touches the floor.
     RK4 at 0.01 s; the task steps it 4 times per action (dt 0.04 s). nq 5, nv 5, nu 2. -->
<mujoco model="e2dc_swimmer">
  <compiler angle="degree" coordinate="local" inertiafromgeom="true"/>
  <option timestep="0.01" integrator="RK4" collision="predefined" viscosity="0.1" density="4000"
          gravity="0 0 -9.81"/>
  <default>
    <joint armature="0.1"/>
    <geom type="capsule" size="0.1" density="1000" contype="1" conaffinity="1" condim="1"
          rgba="0.8 0.6 0.4 1"/>
    <motor ctrllimited="true" ctrlrange="-1 1" gear="150"/>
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
    <geom name="floor" type="plane" material="floor" pos="0 0 -0.1" size="40 40 0.1" condim="3"
          rgba="0.8 0.9 0.8 1"/>
    <body name="torso">
      <joint name="slider1" type="slide" axis="1 0 0"/>
      <joint name="slider2" type="slide" axis="0 1 0"/>
      <joint name="free_body_rot" type="hinge" axis="0 0 1"/>
      <geom name="front" fromto="1.5 0 0 0.5 0 0"/>
      <body name="mid" pos="0.5 0 0">
        <joint name="motor1_rot" type="hinge" axis="0 0 1" limited="true" range="-100 100"/>
        <geom name="mid" fromto="0 0 0 -1 0 0"/>
        <body name="back" pos="-1 0 0">
          <joint name="motor2_rot" type="hinge" axis="0 0 1" limited="true" range="-100 100"/>
          <geom name="back" fromto="0 0 0 -1 0 0"/>
        </body>
      </body>
    </body>
  </worldbody>
  <actuator>
    <motor name="motor1" joint="motor1_rot"/>
    <motor name="motor2" joint="motor2_rot"/>
  </actuator>
</mujoco>
