<!--
  hrigym scene: a KUKA-iiwa-14-like arm on a pedestal at one end of a table, an Allegro-like right hand
  mounted flush on its flange, three free wooden cubes (2.5 / 5.5 / 7.5 cm) on the table, and a human
  right hand with forearm at the other end, its wrist driven by a mocap body through a weld.

  Frames: z up, the table top at z = 0.75, the robot base at x = -0.75 looking along +x, the human
  reaching from +x toward -x.

  Composition: the arm is attached with MJCF's own <attach> (prefix "arm/"). The hand must sit inside the
  arm's last link, which plain MJCF cannot express across two attached files, so the scene declares it
  as a mount (custom text "hrigym:mount:<prefix>"): hrigym's loader (sim/src/scene.rs) attaches the
  named model file at a frame in the named body and compiles. Data fields:
  "<file> <parent body> <x y z> <qw qx qy qz>". Loaded by MuJoCo alone, the scene has the bare arm.

  Collision groups (contype/conaffinity): robot and cubes 1/1; table, pedestal and floor 4/1 (they touch
  the robot and the cubes, not the human); human 2/1 (touches robot and cubes, not itself or the table).
-->
<mujoco model="hrigym_scene">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.002" integrator="implicitfast" cone="elliptic" impratio="10"/>

  <visual>
    <global offwidth="1920" offheight="1080" azimuth="150" elevation="-25"/>
    <headlight ambient="0.35 0.35 0.35" diffuse="0.55 0.55 0.55" specular="0.1 0.1 0.1"/>
    <quality shadowsize="4096"/>
    <map znear="0.01"/>
  </visual>

  <custom>
    <text name="hrigym:mount:hand/" data="allegro_right.xml arm/link7 0 0 0.14 0 0.70710678 0 0.70710678"/>
  </custom>

  <asset>
    <model name="iiwa14" file="iiwa14.xml"/>
    <texture name="sky" type="skybox" builtin="gradient" rgb1="0.55 0.65 0.8" rgb2="0.1 0.12 0.16" width="256" height="256"/>
    <texture name="floor" type="2d" builtin="checker" rgb1="0.32 0.34 0.36" rgb2="0.26 0.28 0.3" width="512" height="512"/>
    <material name="floor" texture="floor" texrepeat="8 8" reflectance="0.15"/>
    <material name="table" rgba="0.62 0.48 0.33 1" reflectance="0.05"/>
    <material name="metal" rgba="0.5 0.52 0.55 1"/>
    <material name="wood_s" rgba="0.85 0.25 0.2 1"/>
    <material name="wood_m" rgba="0.2 0.65 0.3 1"/>
    <material name="wood_l" rgba="0.2 0.4 0.85 1"/>
    <material name="skin" rgba="0.87 0.68 0.55 1"/>
    <material name="dial" rgba="0.9 0.75 0.2 1"/>
    <material name="sleeve" rgba="0.25 0.3 0.45 1"/>
  </asset>

  <default>
    <default class="static">
      <geom contype="4" conaffinity="1" friction="0.7 0.005 0.0001"/>
    </default>
    <default class="cube">
      <!-- solid wood, 700 kg/m^3: 11 g, 116 g and 295 g; skin/wood friction ~0.8 -->
      <geom type="box" density="700" contype="1" conaffinity="1" condim="4" friction="0.8 0.01 0.0005"
            solref="0.004 1"/>
    </default>
    <default class="human">
      <joint damping="0.08" armature="0.0005" axis="0 1 0"/>
      <position kp="2.0" forcerange="-3 3"/>
      <geom material="skin" contype="2" conaffinity="1" condim="4" friction="1.0 0.01 0.0005" density="1050"/>
      <site size="0.004" rgba="0 1 0 1" group="4"/>
      <default class="h_abd">
        <joint axis="0 0 1" range="-0.35 0.35"/>
        <position ctrlrange="-0.35 0.35"/>
      </default>
      <default class="h_mcp">
        <joint range="-0.3 1.6"/>
        <position ctrlrange="-0.3 1.6"/>
      </default>
      <default class="h_pip">
        <joint range="0 1.9"/>
        <position ctrlrange="0 1.9"/>
      </default>
      <default class="h_dip">
        <joint range="0 1.4"/>
        <position ctrlrange="0 1.4"/>
      </default>
      <default class="h_tcmc_abd">
        <joint axis="0 0 1" range="-0.6 0.6"/>
        <position ctrlrange="-0.6 0.6"/>
      </default>
      <default class="h_tcmc_flex">
        <joint range="-0.3 1.2"/>
        <position ctrlrange="-0.3 1.2"/>
      </default>
      <default class="h_tmcp">
        <joint range="-0.2 1.0"/>
        <position ctrlrange="-0.2 1.0"/>
      </default>
      <default class="h_tip">
        <joint range="-0.3 1.4"/>
        <position ctrlrange="-0.3 1.4"/>
      </default>
    </default>
  </default>

  <worldbody>
    <light name="key" pos="0.3 -0.8 2.6" dir="-0.1 0.3 -1" diffuse="0.6 0.6 0.6" castshadow="true"/>
    <light name="fill" pos="-1.2 1.0 2.2" dir="0.4 -0.3 -1" diffuse="0.25 0.25 0.25" castshadow="false"/>
    <geom name="floor" class="static" type="plane" size="4 4 0.05" material="floor"/>

    <!-- table: 1.0 x 0.8 m top at z = 0.75 -->
    <body name="table" pos="0.05 0 0">
      <geom name="table_top" class="static" type="box" size="0.5 0.4 0.025" pos="0 0 0.725" material="table"/>
      <geom class="static" type="box" size="0.025 0.025 0.35" pos="0.45 0.35 0.35" material="table"/>
      <geom class="static" type="box" size="0.025 0.025 0.35" pos="-0.45 0.35 0.35" material="table"/>
      <geom class="static" type="box" size="0.025 0.025 0.35" pos="0.45 -0.35 0.35" material="table"/>
      <geom class="static" type="box" size="0.025 0.025 0.35" pos="-0.45 -0.35 0.35" material="table"/>
    </body>

    <!-- robot: pedestal beside the table, the arm's base at table height -->
    <body name="pedestal" pos="-0.75 0 0">
      <geom name="pedestal" class="static" type="box" size="0.16 0.16 0.375" pos="0 0 0.375" material="metal"/>
      <body name="robot_mount" pos="0 0 0.75">
        <attach model="iiwa14" body="base" prefix="arm/"/>
      </body>
    </body>

    <!-- cubes -->
    <body name="cube_small" pos="0.04 0.2 0.7625">
      <freejoint name="cube_small"/>
      <geom name="cube_small" class="cube" size="0.0125 0.0125 0.0125" material="wood_s"/>
    </body>
    <body name="cube_medium" pos="0.14 0 0.7775">
      <freejoint name="cube_medium"/>
      <geom name="cube_medium" class="cube" size="0.0275 0.0275 0.0275" material="wood_m"/>
    </body>
    <body name="cube_large" pos="0.24 -0.2 0.7875">
      <freejoint name="cube_large"/>
      <geom name="cube_large" class="cube" size="0.0375 0.0375 0.0375" material="wood_l"/>
    </body>

    <!-- telemanipulation object: a dial (a 3D-printed knob with a grip ring) on a hinge about its axis,
         carried by a mocap mount. The telemanip task places the mount in the robot hand's grasp, the axis
         along the palm normal (the camera's viewing axis); otherwise it waits far from everything. -->
    <body name="dial_mount" mocap="true" pos="3 3 2">
      <camera name="dial_view" pos="0 0 0.2" xyaxes="0 -1 0 1 0 0" fovy="60"/>
      <body name="dial">
        <joint name="dial" type="hinge" axis="0 0 1" damping="0.004" armature="0.0002"/>
        <geom name="dial" type="cylinder" size="0.04 0.018" material="dial" density="400" contype="1"
              conaffinity="1" condim="4" friction="1.0 0.01 0.0005"/>
        <geom name="dial_mark" type="box" size="0.03 0.004 0.0005" pos="0.01 0 0.0185" material="wood_s"
              contype="0" conaffinity="0" mass="0"/>
      </body>
    </body>

    <!-- human right hand. Hand frame: x distal (wrist to middle finger), y radial (thumb side), z dorsal;
         here the palm faces down and the fingers point toward the robot. -->
    <body name="human_wrist_target" mocap="true" pos="0.62 0.05 0.98" xyaxes="-1 0 0 0 -1 0">
      <site name="human_wrist_target" size="0.006" rgba="1 0.5 0 0.5" group="4"/>
    </body>
    <body name="human_hand" pos="0.62 0.05 0.98" xyaxes="-1 0 0 0 -1 0" childclass="human" gravcomp="1">
      <freejoint name="human_root"/>
      <geom name="human_forearm" type="capsule" fromto="-0.27 0 0.005 -0.035 0 0.005" size="0.032" material="sleeve" density="600"/>
      <geom name="human_palm" type="box" size="0.046 0.041 0.014" pos="0.048 0 0"/>
      <site name="kp_rwrist" pos="-0.012 0 0.004"/>
      <site name="kp_wrist" pos="0 0 -0.004"/>

      <body name="h_thumb1" pos="0.022 0.026 -0.012" xyaxes="0.6046 0.6549 -0.4534 -0.7291 0.2257 -0.6461" gravcomp="1">
        <joint name="h_thumb_cmc_abd" class="h_tcmc_abd"/>
        <joint name="h_thumb_cmc_flex" class="h_tcmc_flex"/>
        <geom type="capsule" fromto="0 0 0 0.045 0 0" size="0.0115"/>
        <site name="kp_thumb1" pos="0 0 0"/>
        <body name="h_thumb2" pos="0.045 0 0" gravcomp="1">
          <joint name="h_thumb_mcp" class="h_tmcp"/>
          <geom type="capsule" fromto="0 0 0 0.032 0 0" size="0.0105"/>
          <site name="kp_thumb2" pos="0 0 0"/>
          <body name="h_thumb3" pos="0.032 0 0" gravcomp="1">
            <joint name="h_thumb_ip" class="h_tip"/>
            <geom name="h_thumb_tip" type="capsule" fromto="0 0 0 0.019 0 0" size="0.0095"/>
            <site name="kp_thumb3" pos="0 0 0"/>
            <site name="kp_thumb4" pos="0.027 0 0"/>
          </body>
        </body>
      </body>

      <body name="h_index1" pos="0.094 0.026 0" gravcomp="1">
        <joint name="h_index_abd" class="h_abd"/>
        <joint name="h_index_mcp" class="h_mcp"/>
        <geom type="capsule" fromto="0 0 0 0.044 0 0" size="0.0095"/>
        <site name="kp_index1" pos="0 0 0"/>
        <body name="h_index2" pos="0.044 0 0" gravcomp="1">
          <joint name="h_index_pip" class="h_pip"/>
          <geom type="capsule" fromto="0 0 0 0.025 0 0" size="0.0085"/>
          <site name="kp_index2" pos="0 0 0"/>
          <body name="h_index3" pos="0.025 0 0" gravcomp="1">
            <joint name="h_index_dip" class="h_dip"/>
            <geom name="h_index_tip" type="capsule" fromto="0 0 0 0.013 0 0" size="0.008"/>
            <site name="kp_index3" pos="0 0 0"/>
            <site name="kp_index4" pos="0.021 0 0"/>
          </body>
        </body>
      </body>

      <body name="h_middle1" pos="0.097 0.006 0" gravcomp="1">
        <joint name="h_middle_abd" class="h_abd"/>
        <joint name="h_middle_mcp" class="h_mcp"/>
        <geom type="capsule" fromto="0 0 0 0.048 0 0" size="0.0095"/>
        <site name="kp_middle1" pos="0 0 0"/>
        <body name="h_middle2" pos="0.048 0 0" gravcomp="1">
          <joint name="h_middle_pip" class="h_pip"/>
          <geom type="capsule" fromto="0 0 0 0.028 0 0" size="0.0085"/>
          <site name="kp_middle2" pos="0 0 0"/>
          <body name="h_middle3" pos="0.028 0 0" gravcomp="1">
            <joint name="h_middle_dip" class="h_dip"/>
            <geom name="h_middle_tip" type="capsule" fromto="0 0 0 0.014 0 0" size="0.008"/>
            <site name="kp_middle3" pos="0 0 0"/>
            <site name="kp_middle4" pos="0.022 0 0"/>
          </body>
        </body>
      </body>

      <body name="h_ring1" pos="0.093 -0.014 0" gravcomp="1">
        <joint name="h_ring_abd" class="h_abd"/>
        <joint name="h_ring_mcp" class="h_mcp"/>
        <geom type="capsule" fromto="0 0 0 0.045 0 0" size="0.009"/>
        <site name="kp_ring1" pos="0 0 0"/>
        <body name="h_ring2" pos="0.045 0 0" gravcomp="1">
          <joint name="h_ring_pip" class="h_pip"/>
          <geom type="capsule" fromto="0 0 0 0.027 0 0" size="0.008"/>
          <site name="kp_ring2" pos="0 0 0"/>
          <body name="h_ring3" pos="0.027 0 0" gravcomp="1">
            <joint name="h_ring_dip" class="h_dip"/>
            <geom name="h_ring_tip" type="capsule" fromto="0 0 0 0.013 0 0" size="0.0075"/>
            <site name="kp_ring3" pos="0 0 0"/>
            <site name="kp_ring4" pos="0.021 0 0"/>
          </body>
        </body>
      </body>

      <body name="h_pinky1" pos="0.086 -0.032 0" gravcomp="1">
        <joint name="h_pinky_abd" class="h_abd"/>
        <joint name="h_pinky_mcp" class="h_mcp"/>
        <geom type="capsule" fromto="0 0 0 0.035 0 0" size="0.008"/>
        <site name="kp_pinky1" pos="0 0 0"/>
        <body name="h_pinky2" pos="0.035 0 0" gravcomp="1">
          <joint name="h_pinky_pip" class="h_pip"/>
          <geom type="capsule" fromto="0 0 0 0.02 0 0" size="0.0075"/>
          <site name="kp_pinky2" pos="0 0 0"/>
          <body name="h_pinky3" pos="0.02 0 0" gravcomp="1">
            <joint name="h_pinky_dip" class="h_dip"/>
            <geom name="h_pinky_tip" type="capsule" fromto="0 0 0 0.011 0 0" size="0.007"/>
            <site name="kp_pinky3" pos="0 0 0"/>
            <site name="kp_pinky4" pos="0.018 0 0"/>
          </body>
        </body>
      </body>
    </body>

    <camera name="front" pos="0.1 -2.0 1.55" xyaxes="0.9997 0.0250 0 -0.0077 0.3089 0.9511" fovy="45"/>
    <camera name="top" pos="0.0 0 2.7" xyaxes="1 0 0 0 1 0" fovy="45"/>
    <camera name="side" pos="-1.9 0.9 1.7" xyaxes="-0.4020 -0.9156 0 0.3081 -0.1353 0.9417" fovy="45"/>
    <!-- one fixed RGB-D-like sensor facing the human across the table, as in the grasp study -->
    <camera name="sensor" pos="-0.3 0 1.3" xyaxes="0 -1 0 0.5145 0 0.8575" fovy="55"/>
    <!-- the exchange close up: a fixed camera beside the table that keeps pointing at
         exchange_focus, a mocap body (no geoms: it touches nothing) that the handover tasks move
         toward the handed cube each step (smoothed), so the cube stays near the image centre -->
    <body name="exchange_focus" mocap="true" pos="0 0 1.0"/>
    <camera name="handover_close" mode="targetbody" target="exchange_focus" pos="0.05 -1.0 1.3" fovy="30"/>
  </worldbody>

  <equality>
    <weld name="human_wrist" body1="human_wrist_target" body2="human_hand" solref="0.02 1" solimp="0.95 0.99 0.001"/>
    <!-- The human's hold of a cube (handover tasks): a pinch from above, thumb and index tips on the
         cube's two faces across the approach at an aperture equal to its edge, high on the cube (its
         centre 0.35 edge below the tips' midpoint in the presenting pose), the other fingers tucked,
         leaving the lower half free for the receiver, as givers do (hand frame; a test checks the
         tips' midpoint against the hand kinematics). Activated and released by the task. -->
    <weld name="human_holds_cube_small" body1="human_hand" body2="cube_small" active="false"
          relpose="0.12358 0.03504 -0.05516 0.9171 0 0 -0.3987" solref="0.02 1"/>
    <weld name="human_holds_cube_medium" body1="human_hand" body2="cube_medium" active="false"
          relpose="0.14625 0.04801 -0.04457 0.9171 0 0 -0.3987" solref="0.02 1"/>
    <weld name="human_holds_cube_large" body1="human_hand" body2="cube_large" active="false"
          relpose="0.15892 0.05692 -0.03277 0.9171 0 0 -0.3987" solref="0.02 1"/>
    <!-- Grasp assist of the robot (handover tasks): when thumb and two fingertips touch a cube the
         task activates a weld that holds it. Taking a cube (h2r), the robot holds it close to the
         palm, within the thumb's reach (centre 4.5 cm off the palm face, 5 cm along the fingers;
         the small cube where the closing thumb meets the index and middle fingertips: 8.5 cm off
         the palm face, 1.5 cm along the fingers, 0.9 cm toward the thumb);
         presenting one (r2h), out on the fingers, leaving room for the taker's hand (9 cm along
         the fingers). The palm frame is the last link's, 14 cm out. -->
    <weld name="robot_holds_cube_small" body1="arm/link7" body2="cube_small" active="false"
          relpose="0.085 0.009 0.155 1 0 0 0" solref="0.02 1"/>
    <weld name="robot_holds_cube_medium" body1="arm/link7" body2="cube_medium" active="false"
          relpose="0.045 0 0.19 1 0 0 0" solref="0.02 1"/>
    <weld name="robot_holds_cube_large" body1="arm/link7" body2="cube_large" active="false"
          relpose="0.045 0 0.19 1 0 0 0" solref="0.02 1"/>
    <weld name="robot_presents_cube_small" body1="arm/link7" body2="cube_small" active="false"
          relpose="0.045 0 0.23 1 0 0 0" solref="0.02 1"/>
    <weld name="robot_presents_cube_medium" body1="arm/link7" body2="cube_medium" active="false"
          relpose="0.045 0 0.23 1 0 0 0" solref="0.02 1"/>
    <weld name="robot_presents_cube_large" body1="arm/link7" body2="cube_large" active="false"
          relpose="0.045 0 0.23 1 0 0 0" solref="0.02 1"/>
  </equality>

  <actuator>
    <position name="h_thumb_cmc_abd" joint="h_thumb_cmc_abd" class="h_tcmc_abd"/>
    <position name="h_thumb_cmc_flex" joint="h_thumb_cmc_flex" class="h_tcmc_flex"/>
    <position name="h_thumb_mcp" joint="h_thumb_mcp" class="h_tmcp"/>
    <position name="h_thumb_ip" joint="h_thumb_ip" class="h_tip"/>
    <position name="h_index_abd" joint="h_index_abd" class="h_abd"/>
    <position name="h_index_mcp" joint="h_index_mcp" class="h_mcp"/>
    <position name="h_index_pip" joint="h_index_pip" class="h_pip"/>
    <position name="h_index_dip" joint="h_index_dip" class="h_dip"/>
    <position name="h_middle_abd" joint="h_middle_abd" class="h_abd"/>
    <position name="h_middle_mcp" joint="h_middle_mcp" class="h_mcp"/>
    <position name="h_middle_pip" joint="h_middle_pip" class="h_pip"/>
    <position name="h_middle_dip" joint="h_middle_dip" class="h_dip"/>
    <position name="h_ring_abd" joint="h_ring_abd" class="h_abd"/>
    <position name="h_ring_mcp" joint="h_ring_mcp" class="h_mcp"/>
    <position name="h_ring_pip" joint="h_ring_pip" class="h_pip"/>
    <position name="h_ring_dip" joint="h_ring_dip" class="h_dip"/>
    <position name="h_pinky_abd" joint="h_pinky_abd" class="h_abd"/>
    <position name="h_pinky_mcp" joint="h_pinky_mcp" class="h_mcp"/>
    <position name="h_pinky_pip" joint="h_pinky_pip" class="h_pip"/>
    <position name="h_pinky_dip" joint="h_pinky_dip" class="h_dip"/>
  </actuator>
</mujoco>
