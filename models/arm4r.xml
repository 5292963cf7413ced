<!-- A 4R arm moving in the vertical x-z plane, written by hand (not by armplan's builder):
     links of 40, 30, 20 and 10 cm on a 50 cm pedestal, aluminium-tube-like masses and
     inertias, joint ranges and motor force limits. Read by armplan through [arm] mjcf (see
     models/README.md for where each number comes from and how armplan reads it). -->
<mujoco model="arm4r">
  <compiler angle="degree" inertiafromgeom="false" autolimits="true"/>
  <option gravity="0 0 -9.81" timestep="0.002"/>

  <default>
    <default class="arm">
      <!-- Hinges about -y: angles count counter-clockwise seen from -y, so the arm's plane
           has x to the right and z up, and armplan's angles are MuJoCo's. -->
      <joint type="hinge" axis="0 -1 0"/>
      <geom type="capsule" size="0.025" rgba="0.75 0.45 0.15 1" contype="1" conaffinity="0"/>
      <site type="sphere" size="0.01" rgba="0.9 0.1 0.1 1"/>
      <default class="motor">
        <motor gear="100"/>
      </default>
    </default>
  </default>

  <worldbody>
    <light name="top" pos="0 -1 1.5" dir="0 0.6 -0.8"/>
    <geom name="floor" type="plane" size="2 2 0.1" rgba="0.85 0.85 0.85 1" contype="0" conaffinity="0"/>
    <body name="pedestal" pos="0 0 0.25">
      <geom type="cylinder" size="0.06 0.25" rgba="0.3 0.3 0.3 1" mass="20" contype="0" conaffinity="0"/>
      <body name="upper_arm" pos="0 0 0.25" childclass="arm">
        <joint name="shoulder" range="-170 170"/>
        <geom name="upper_arm" fromto="0 0 0 0.4 0 0"/>
        <inertial pos="0.18 0 0" mass="4" diaginertia="0.0025 0.0580 0.0580"/>
        <body name="forearm" pos="0.4 0 0">
          <joint name="elbow" range="-150 150"/>
          <geom name="forearm" fromto="0 0 0 0.3 0 0"/>
          <inertial pos="0.14 0 0" mass="2.5" diaginertia="0.0012 0.0200 0.0200"/>
          <body name="wrist" pos="0.3 0 0">
            <joint name="wrist" range="-150 150"/>
            <geom name="wrist" fromto="0 0 0 0.2 0 0"/>
            <inertial pos="0.1 0 0" mass="1.2" diaginertia="0.0004 0.0042 0.0042"/>
            <body name="hand" pos="0.2 0 0">
              <joint name="hand" range="-120 120"/>
              <geom name="hand" fromto="0 0 0 0.1 0 0"/>
              <inertial pos="0.06 0 0" mass="0.4" diaginertia="0.0001 0.0005 0.0005"/>
              <site name="tip" pos="0.1 0 0"/>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <actuator>
    <motor name="shoulder" class="motor" joint="shoulder" forcerange="-1.2 1.2"/>
    <motor name="elbow" class="motor" joint="elbow" forcerange="-0.8 0.8"/>
    <motor name="wrist" class="motor" joint="wrist" forcerange="-0.4 0.4"/>
    <motor name="hand" class="motor" joint="hand" forcerange="-0.15 0.15"/>
  </actuator>
</mujoco>
