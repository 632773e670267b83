<!--
  hrigym Allegro-style right hand (Wonik Allegro v3 kinematics), written from the published kinematic
  facts: 16 hinge joints (4 per finger: first/index ff, middle mf, ring rf, thumb th), link offsets
  16.4 / 54.0 / 38.4 mm with the fingertip 26.7 mm beyond the distal joint, thumb 17.7 / 51.4 mm with the
  tip 42.3 mm beyond, fingers 43.5 mm apart and splayed by 5 degrees. Joint names, axes, ranges and the
  palm frame follow the reference model, so the two compare one to one (tests/fk_reference.rs).
  Collision geometry: boxes for the palm and the phalanges (19.6 x 27.5 mm cross-section), capsules for
  the fingertip pads. Position servos kp 10 on every joint, limited to the real hand's 0.7 N m joint
  torque, joint damping 1, gravity compensation (as the
  hand's own controller does). Masses from the published link masses (0.94 kg in all).
  Sites: ff_tip, mf_tip, rf_tip, th_tip (fingertip points on each tip's axis) and palm (palm frame).
-->
<mujoco model="hrigym_allegro_right">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.002" integrator="implicitfast"/>

  <default>
    <default class="ah">
      <joint axis="0 1 0" damping="1" armature="0.001" frictionloss="0.01"/>
      <position kp="10" forcerange="-0.7 0.7"/>
      <geom type="box" rgba="0.15 0.15 0.17 1" friction="1.0 0.01 0.001" condim="4"/>
      <site size="0.004" rgba="1 0.2 0.2 1" group="4"/>
      <default class="ah_tip">
        <geom type="capsule" rgba="0.92 0.92 0.92 1" friction="1.2 0.02 0.002"/>
      </default>
      <!-- joint classes: axis and range per joint kind -->
      <default class="ah_abd">
        <joint axis="0 0 1" range="-0.47 0.47"/>
        <position ctrlrange="-0.47 0.47"/>
      </default>
      <default class="ah_prox">
        <joint range="-0.196 1.61"/>
        <position ctrlrange="-0.196 1.61"/>
      </default>
      <default class="ah_med">
        <joint range="-0.174 1.709"/>
        <position ctrlrange="-0.174 1.709"/>
      </default>
      <default class="ah_dist">
        <joint range="-0.227 1.618"/>
        <position ctrlrange="-0.227 1.618"/>
      </default>
      <default class="ah_th0">
        <joint axis="-1 0 0" range="0.263 1.396"/>
        <position ctrlrange="0.263 1.396"/>
      </default>
      <default class="ah_th1">
        <joint axis="0 0 1" range="-0.105 1.163"/>
        <position ctrlrange="-0.105 1.163"/>
      </default>
      <default class="ah_th2">
        <joint range="-0.189 1.644"/>
        <position ctrlrange="-0.189 1.644"/>
      </default>
      <default class="ah_th3">
        <joint range="-0.162 1.719"/>
        <position ctrlrange="-0.162 1.719"/>
      </default>
    </default>
  </default>

  <worldbody>
    <!-- Palm frame (as the reference places it: a half turn about (x+z)): fingers extend along +z, the palm face looks along +x, the wrist flange is at z = -0.095. -->
    <body name="palm" gravcomp="1" xyaxes="0 0 1 0 -1 0" childclass="ah">
      <geom name="palm_box" size="0.0204 0.0565 0.0475" pos="-0.0093 0 -0.0475" mass="0.4154"/>
      <site name="palm" pos="0 0 0"/>

      <!-- first (index) finger: 43.5 mm to the side, splayed 5 degrees -->
      <body name="ff_base" gravcomp="1" pos="0 0.0435 -0.001542" euler="-0.0872665 0 0">
        <joint name="ffj0" class="ah_abd"/>
        <geom size="0.0098 0.01375 0.0082" pos="0 0 0.0082" mass="0.0119"/>
        <body name="ff_proximal" gravcomp="1" pos="0 0 0.0164">
          <joint name="ffj1" class="ah_prox"/>
          <geom size="0.0098 0.01375 0.027" pos="0 0 0.027" mass="0.065"/>
          <body name="ff_medial" gravcomp="1" pos="0 0 0.054">
            <joint name="ffj2" class="ah_med"/>
            <geom size="0.0098 0.01375 0.0192" pos="0 0 0.0192" mass="0.0355"/>
            <body name="ff_distal" gravcomp="1" pos="0 0 0.0384">
              <joint name="ffj3" class="ah_dist"/>
              <geom size="0.0098 0.01375 0.008" pos="0 0 0.008" mass="0.0096"/>
              <geom name="ff_pad" class="ah_tip" size="0.012 0.01" pos="0 0 0.019" mass="0.0168"/>
              <site name="ff_tip" pos="0 0 0.0267"/>
            </body>
          </body>
        </body>
      </body>

      <!-- middle finger -->
      <body name="mf_base" gravcomp="1" pos="0 0 0.0007">
        <joint name="mfj0" class="ah_abd"/>
        <geom size="0.0098 0.01375 0.0082" pos="0 0 0.0082" mass="0.0119"/>
        <body name="mf_proximal" gravcomp="1" pos="0 0 0.0164">
          <joint name="mfj1" class="ah_prox"/>
          <geom size="0.0098 0.01375 0.027" pos="0 0 0.027" mass="0.065"/>
          <body name="mf_medial" gravcomp="1" pos="0 0 0.054">
            <joint name="mfj2" class="ah_med"/>
            <geom size="0.0098 0.01375 0.0192" pos="0 0 0.0192" mass="0.0355"/>
            <body name="mf_distal" gravcomp="1" pos="0 0 0.0384">
              <joint name="mfj3" class="ah_dist"/>
              <geom size="0.0098 0.01375 0.008" pos="0 0 0.008" mass="0.0096"/>
              <geom name="mf_pad" class="ah_tip" size="0.012 0.01" pos="0 0 0.019" mass="0.0168"/>
              <site name="mf_tip" pos="0 0 0.0267"/>
            </body>
          </body>
        </body>
      </body>

      <!-- ring finger -->
      <body name="rf_base" gravcomp="1" pos="0 -0.0435 -0.001542" euler="0.0872665 0 0">
        <joint name="rfj0" class="ah_abd"/>
        <geom size="0.0098 0.01375 0.0082" pos="0 0 0.0082" mass="0.0119"/>
        <body name="rf_proximal" gravcomp="1" pos="0 0 0.0164">
          <joint name="rfj1" class="ah_prox"/>
          <geom size="0.0098 0.01375 0.027" pos="0 0 0.027" mass="0.065"/>
          <body name="rf_medial" gravcomp="1" pos="0 0 0.054">
            <joint name="rfj2" class="ah_med"/>
            <geom size="0.0098 0.01375 0.0192" pos="0 0 0.0192" mass="0.0355"/>
            <body name="rf_distal" gravcomp="1" pos="0 0 0.0384">
              <joint name="rfj3" class="ah_dist"/>
              <geom size="0.0098 0.01375 0.008" pos="0 0 0.008" mass="0.0096"/>
              <geom name="rf_pad" class="ah_tip" size="0.012 0.01" pos="0 0 0.019" mass="0.0168"/>
              <site name="rf_tip" pos="0 0 0.0267"/>
            </body>
          </body>
        </body>
      </body>

      <!-- thumb: mounted on the palm face, rotated -95 deg about x then -90 deg about z -->
      <body name="th_base" gravcomp="1" pos="-0.0182 0.019333 -0.045987" euler="-1.6580640 0 -1.5707963">
        <joint name="thj0" class="ah_th0"/>
        <geom size="0.0179 0.017 0.02275" pos="-0.0179 0.009 0.0145" mass="0.0176"/>
        <body name="th_proximal" gravcomp="1" pos="-0.027 0.005 0.0399">
          <joint name="thj1" class="ah_th1"/>
          <geom size="0.0098 0.01375 0.00885" pos="0 0 0.00885" mass="0.0119"/>
          <body name="th_medial" gravcomp="1" pos="0 0 0.0177">
            <joint name="thj2" class="ah_th2"/>
            <geom size="0.0098 0.01375 0.0257" pos="0 0 0.0257" mass="0.038"/>
            <body name="th_distal" gravcomp="1" pos="0 0 0.0514">
              <joint name="thj3" class="ah_th3"/>
              <geom size="0.0098 0.01375 0.0157" pos="0 0 0.0157" mass="0.0220"/>
              <geom name="th_pad" class="ah_tip" size="0.012 0.008" pos="0 0 0.035" mass="0.0168"/>
              <site name="th_tip" pos="0 0 0.0423"/>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <contact>
    <exclude body1="palm" body2="ff_base"/>
    <exclude body1="palm" body2="mf_base"/>
    <exclude body1="palm" body2="rf_base"/>
    <exclude body1="palm" body2="th_base"/>
    <exclude body1="palm" body2="th_proximal"/>
  </contact>

  <actuator>
    <position name="ffa0" joint="ffj0" class="ah_abd"/>
    <position name="ffa1" joint="ffj1" class="ah_prox"/>
    <position name="ffa2" joint="ffj2" class="ah_med"/>
    <position name="ffa3" joint="ffj3" class="ah_dist"/>
    <position name="mfa0" joint="mfj0" class="ah_abd"/>
    <position name="mfa1" joint="mfj1" class="ah_prox"/>
    <position name="mfa2" joint="mfj2" class="ah_med"/>
    <position name="mfa3" joint="mfj3" class="ah_dist"/>
    <position name="rfa0" joint="rfj0" class="ah_abd"/>
    <position name="rfa1" joint="rfj1" class="ah_prox"/>
    <position name="rfa2" joint="rfj2" class="ah_med"/>
    <position name="rfa3" joint="rfj3" class="ah_dist"/>
    <position name="tha0" joint="thj0" class="ah_th0"/>
    <position name="tha1" joint="thj1" class="ah_th1"/>
    <position name="tha2" joint="thj2" class="ah_th2"/>
    <position name="tha3" joint="thj3" class="ah_th3"/>
  </actuator>
</mujoco>
