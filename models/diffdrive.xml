<!--
  Warehouse AMR: a differential-drive robot sized for the thesis' 100 m maps.

  Frame: the body origin is the midpoint of the wheel axle, at wheel-centre height; x is forward,
  y to the left, z up. Two driven wheels on hinges (axis y) with velocity actuators, one passive
  frictionless caster at the front, the centre of mass ahead of the axle so the robot rests on
  these three contacts; a rear anti-tip caster 1 cm above the floor catches the robot if hard
  acceleration pitches it back (it never touches on the default robot).

  The numbers below are the defaults of the scenario's `robot:` block (epso.scenario.RobotConfig:
  radius 0.35 m, wheel radius 0.1 m, track 0.5 m, mass 40 kg, max speed 1.5 m/s). sim/scene/robot.py
  loads this file and rewrites dimensions, masses, ctrlrange and forcerange from that block, and
  adds the rangefinder fan (sectors x rays per sector, ray sites on the chassis rim above the
  wheels) which therefore is not written here. The file also loads on its own (stock MuJoCo).

  Tuning (modeling.rst "Model tuning"): implicitfast, elliptic cones, 2 ms step; ellipsoid wheel
  collision geoms (one contact each, no edge scrub in turns); caster condim=1 priority=1 so it
  never drags; light joint damping and rotor armature; velocity servos with kv and a forcerange.

  Collision bits (sim/scene/build.py gives the floor and obstacles theirs): 1 floor, 2 shelves and
  walls, 4 chassis. Wheels and casters (contype 0, conaffinity 1) touch only the floor; the
  chassis (contype 4, conaffinity 7) touches shelves, walls, other chassis and the floor (a
  robot tipped in a collision lands on its rim); no other pair
  is ever generated, so the broadphase drops wheel-shelf and wheel-wheel candidates.
-->
<mujoco model="diffdrive">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.002" integrator="implicitfast" cone="elliptic" impratio="10"/>

  <default>
    <default class="diffdrive">
      <geom contype="0" conaffinity="1" friction="1.0 0.005 0.0001" solref="0.01 1"/>
      <joint damping="0.02" armature="0.01"/>
      <default class="wheel">
        <geom type="ellipsoid" size="0.1 0.025 0.1" mass="2" rgba="0.15 0.15 0.15 1" group="3"/>
        <joint type="hinge" axis="0 1 0"/>
      </default>
      <default class="wheel_visual">
        <geom type="cylinder" size="0.1 0.025" zaxis="0 1 0" contype="0" conaffinity="0"
              mass="0" rgba="0.12 0.12 0.12 1" group="1"/>
      </default>
      <default class="caster">
        <geom type="sphere" size="0.04" condim="1" priority="1" mass="0" rgba="0.6 0.6 0.6 1"/>
      </default>
      <default class="chassis">
        <geom type="cylinder" contype="4" conaffinity="7" mass="0" rgba="0.12 0.47 0.71 1"/>
      </default>
      <default class="marker">
        <geom type="box" contype="0" conaffinity="0" mass="0" rgba="0.95 0.95 0.95 1" group="1"/>
      </default>
      <default class="drive">
        <velocity kv="11" ctrlrange="-15 15" forcerange="-6 6"/>
      </default>
    </default>
  </default>

  <worldbody>
    <body name="base" pos="0 0 0.1" childclass="diffdrive">
      <freejoint name="root"/>
      <!-- chassis + payload: 36 kg, CoM 8 cm ahead of the axle; inertia of a solid cylinder -->
      <inertial pos="0.08 0 0.09" mass="36" diaginertia="1.37 1.37 2.205"/>
      <geom name="chassis" class="chassis" size="0.35 0.15" pos="0 0 0.09"/>
      <geom name="caster" class="caster" pos="0.25 0 -0.06"/>
      <geom name="rear_caster" class="caster" pos="-0.25 0 -0.05"/>
      <geom name="heading_marker" class="marker" size="0.08 0.03 0.005" pos="0.22 0 0.24"/>
      <body name="left_wheel" pos="0 0.25 0">
        <joint name="left_wheel" class="wheel"/>
        <geom name="left_wheel" class="wheel"/>
        <geom name="left_wheel_visual" class="wheel_visual"/>
      </body>
      <body name="right_wheel" pos="0 -0.25 0">
        <joint name="right_wheel" class="wheel"/>
        <geom name="right_wheel" class="wheel"/>
        <geom name="right_wheel_visual" class="wheel_visual"/>
      </body>
    </body>
  </worldbody>

  <contact>
    <exclude body1="base" body2="left_wheel"/>
    <exclude body1="base" body2="right_wheel"/>
  </contact>

  <actuator>
    <velocity name="left_wheel" class="drive" joint="left_wheel"/>
    <velocity name="right_wheel" class="drive" joint="right_wheel"/>
  </actuator>
</mujoco>
