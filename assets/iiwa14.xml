<!--
  hrigym 7-joint arm with the KUKA LBR iiwa 14 R820 kinematics, written from the published figures:
  shoulder height 0.36 m (0.1575 + 0.2025), elbow 0.42 m (0.2045 + 0.2155), wrist 0.40 m
  (0.1845 + 0.2155), flange 0.126 m (0.081 + 0.045) beyond the wrist; axes z, y, z, -y, z, y, z at the
  zero pose (all links upright); ranges +-170, +-120, +-170, +-120, +-170, +-120, +-175 degrees.
  Every link frame is parallel to the base frame at the zero pose, so positions are simple heights.
  Joint names joint1..joint7 and the flange site attachment_site match the reference model.
  Position servos (kp 2000, kv 200 via the affine bias) with gravity compensation on the links (as the
  real controller does), a `home` keyframe, capsule geoms,
  published link masses.
-->
<mujoco model="hrigym_iiwa14">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.002" integrator="implicitfast"/>

  <default>
    <default class="kuka">
      <joint axis="0 0 1" damping="0.5" armature="0.1"/>
      <general gaintype="fixed" biastype="affine" gainprm="2000" biasprm="0 -2000 -200"/>
      <geom type="capsule" rgba="0.93 0.45 0.1 1" contype="1" conaffinity="1"/>
      <site size="0.005" rgba="1 0 0 1" group="4"/>
      <default class="kuka_a">
        <joint range="-2.96706 2.96706"/>
        <general ctrlrange="-2.96706 2.96706" forcerange="-320 320"/>
      </default>
      <default class="kuka_b">
        <joint range="-2.0944 2.0944"/>
        <general ctrlrange="-2.0944 2.0944" forcerange="-320 320"/>
      </default>
      <default class="kuka_c">
        <joint range="-3.05433 3.05433"/>
        <general ctrlrange="-3.05433 3.05433" forcerange="-40 40"/>
      </default>
      <default class="kuka_grey">
        <geom rgba="0.55 0.55 0.57 1"/>
      </default>
    </default>
  </default>

  <worldbody>
    <body name="base" childclass="kuka">
      <inertial mass="5" pos="-0.1 0 0.07" diaginertia="0.05 0.06 0.03"/>
      <geom class="kuka_grey" type="cylinder" size="0.11 0.075" pos="0 0 0.075"/>
      <body name="link1" pos="0 0 0.1575" gravcomp="1">
        <inertial mass="5.76" pos="0 -0.03 0.12" diaginertia="0.0333 0.033 0.0123"/>
        <joint name="joint1" class="kuka_a" axis="0 0 1"/>
        <geom class="kuka_grey" size="0.075" fromto="0 0 0.02 0 0 0.2025"/>
        <body name="link2" pos="0 0 0.2025" gravcomp="1">
          <inertial mass="6.35" pos="0.0003 0.042 0.059" diaginertia="0.0305 0.011 0.0304"/>
          <joint name="joint2" class="kuka_b" axis="0 1 0"/>
          <geom size="0.07" fromto="0 0 0 0 0 0.18"/>
          <body name="link3" pos="0 0 0.2045" gravcomp="1">
            <inertial mass="3.5" pos="0 0.03 0.13" diaginertia="0.025 0.0238 0.0076"/>
            <joint name="joint3" class="kuka_a" axis="0 0 1"/>
            <geom class="kuka_grey" size="0.065" fromto="0 0 0.02 0 0 0.2155"/>
            <body name="link4" pos="0 0 0.2155" gravcomp="1">
              <inertial mass="3.5" pos="0 -0.034 0.067" diaginertia="0.017 0.006 0.0164"/>
              <joint name="joint4" class="kuka_b" axis="0 -1 0"/>
              <geom size="0.065" fromto="0 0 0 0 0 0.17"/>
              <body name="link5" pos="0 0 0.1845" gravcomp="1">
                <inertial mass="3.5" pos="-0.0001 -0.021 0.076" diaginertia="0.01 0.0087 0.00449"/>
                <joint name="joint5" class="kuka_a" axis="0 0 1"/>
                <geom class="kuka_grey" size="0.055" fromto="0 0 0.02 0 0 0.19"/>
                <body name="link6" pos="0 0 0.2155" gravcomp="1">
                  <inertial mass="1.8" pos="0 0.0004 -0.0006" diaginertia="0.0049 0.0036 0.0047"/>
                  <joint name="joint6" class="kuka_b" axis="0 1 0"/>
                  <geom size="0.06" fromto="0 -0.05 0 0 0.05 0"/>
                  <body name="link7" pos="0 0 0.081" gravcomp="1">
                    <inertial mass="1.2" pos="0 0 0.02" diaginertia="0.001 0.001 0.001"/>
                    <joint name="joint7" class="kuka_c" axis="0 0 1"/>
                    <geom class="kuka_grey" type="cylinder" size="0.045 0.0225" pos="0 0 0.0225"/>
                    <site name="attachment_site" pos="0 0 0.045"/>
                  </body>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <contact>
    <exclude body1="base" body2="link1"/>
    <exclude body1="link5" body2="link7"/>
  </contact>

  <actuator>
    <general name="actuator1" joint="joint1" class="kuka_a"/>
    <general name="actuator2" joint="joint2" class="kuka_b"/>
    <general name="actuator3" joint="joint3" class="kuka_a"/>
    <general name="actuator4" joint="joint4" class="kuka_b"/>
    <general name="actuator5" joint="joint5" class="kuka_a"/>
    <general name="actuator6" joint="joint6" class="kuka_b"/>
    <general name="actuator7" joint="joint7" class="kuka_c"/>
  </actuator>

  <keyframe>
    <key name="home" qpos="0 0.785398 0 -1.5708 0 0 0" ctrl="0 0.785398 0 -1.5708 0 0 0"/>
  </keyframe>
</mujoco>
