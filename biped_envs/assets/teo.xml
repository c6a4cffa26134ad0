<!--
  TEO (UC3M RoboticsLab) lower body on a floating pelvis, with the trunk (2 DOF) and a rigid
  arms-and-head load.  Authored from the data sheet in docs/sources.md#teo-repositories (sources DM, OR,
  GZ, CF, GE cited there); no third-party model file was used.

  Conventions (docs/sources.md#teo-structure): x forward, y left, z up; every body frame sits on its joint with
  world-aligned axes in the zero pose (robot standing straight, feet flat, arms hanging); the
  root frame is the pelvis centre on the level of the hip-yaw axes, 0.845 m above the floor.

  * Offsets:            docs/sources.md#teo-leg-joints (legs, trunk) and #teo-upper-body (arms, head).
  * Masses, CoMs and full inertia tensors: docs/sources.md#teo-inertia, #teo-upper-body (DM dynamic_info_relative.csv),
    already with the product-of-inertia sign rule I_xy = -Lxy applied (fullinertia order
    Ixx Iyy Izz Ixy Ixz Iyz).
  * Joint ranges:       CF soft limits, in degrees (compiler angle="degree").
  * Collision primitives: bounding boxes of docs/sources.md#teo-upper-body; the sole boxes of docs/sources.md#teo-foot.
  * The JR3 ankle F/T sensor (docs/sources.md#teo-foot, GZ placement, EST) sits 0.113 m below the ankle axes
    (0.010 m above the sole).  The whole published foot mass (3.1334 kg, "foot + JR3") is put in the
    ankle-roll body above the sensor; the sole plate below it is a massless body `*_foot` that carries
    the sole box, so that the force sensor reads the full ground reaction (EST).
  * The arms and the head carry no joints here: they hang rigidly from the torso (docs/sources.md#teo-upper-body);
    build_teo_model("articulated") adds their 14 joints, actuators and sensors at their bodies' frame origins.

  Drive-train parameters (armature, damping) and the actuators' gains, force and control ranges are
  set by biped_envs.robots.teo.build_teo_model from the tables in teo.py; this file only names the
  actuators and binds them to their joints.  build_teo_model also derives the upper-body variants
  ("rigid", "trunk_joints", "articulated", "none") from this one file with mujoco.MjSpec and adds the `home` key.
-->
<mujoco model="teo">
  <compiler angle="degree" inertiafromgeom="false" autolimits="true"/>
  <option timestep="0.002" integrator="implicitfast"/>

  <!-- Rendering only (no effect on the physics): materials, lights, cameras and the visual geoms of class
       "visual" (group 2, contype = conaffinity = 0; inertiafromgeom="false", so they carry no mass).
       Cameras: "track" (default of render(): a 3/4 front view that follows the CoM), "side" (from the
       robot's right, looking along +y) and "front" (looking along -x); all three keep a fixed distance
       to the CoM (mode="trackcom"). -->
  <visual>
    <global offwidth="1280" offheight="720" azimuth="150" elevation="-15"/>
    <headlight ambient="0.35 0.35 0.35" diffuse="0.45 0.45 0.45" specular="0.1 0.1 0.1"/>
    <quality shadowsize="4096"/>
  </visual>

  <asset>
    <texture name="grid" type="2d" builtin="checker" rgb1="0.2 0.3 0.4" rgb2="0.3 0.4 0.5" width="512" height="512"/>
    <texture name="sky" type="skybox" builtin="gradient" rgb1="0.55 0.65 0.8" rgb2="0.1 0.12 0.18" width="256" height="256"/>
    <material name="grid" texture="grid" texrepeat="8 8" texuniform="true" reflectance="0.1"/>
    <material name="link" rgba="0.75 0.75 0.78 1"/>
    <material name="leg_right" rgba="0.86 0.87 0.9 1" specular="0.4" shininess="0.4"/>
    <material name="leg_left" rgba="0.7 0.74 0.82 1" specular="0.4" shininess="0.4"/>
    <material name="joint" rgba="0.18 0.19 0.22 1" specular="0.3"/>
    <material name="trunk" rgba="0.2 0.4 0.72 1" specular="0.3" shininess="0.3"/>
    <material name="pelvis" rgba="0.12 0.25 0.5 1" specular="0.3" shininess="0.3"/>
    <material name="head" rgba="0.9 0.9 0.92 1" specular="0.5"/>
    <material name="arm" rgba="0.55 0.62 0.75 1" specular="0.3"/>
    <material name="foot" rgba="0.95 0.55 0.12 1" specular="0.3"/>
    <material name="ft_sensor" rgba="0.85 0.1 0.1 1" specular="0.5"/>
    <material name="sole" rgba="0.15 0.15 0.15 1"/>
    <material name="shell" rgba="0.55 0.6 0.7 0.5"/>
  </asset>

  <default>
    <joint limited="true"/>
    <geom condim="3" friction="1 0.005 0.0001"/>
    <site group="4" size="0.01" rgba="1 0.2 0.2 1"/>
    <!-- Collision filter: floor ct=1 ca=1; trunk/arms/head/pelvis ct=2 ca=1 (floor only);
         legs ct=6 ca=5 (floor and the legs, so the two legs cannot pass through each other). -->
    <default class="body_collision">
      <geom contype="2" conaffinity="1" group="3" material="shell"/>
    </default>
    <default class="leg_collision">
      <geom contype="6" conaffinity="5" group="3" material="shell"/>
    </default>
    <default class="sole">
      <geom type="box" contype="6" conaffinity="5" group="0" material="sole"/>
    </default>
    <default class="visual">
      <geom contype="0" conaffinity="0" group="2" material="link"/>
    </default>
  </default>

  <worldbody>
    <light name="sun" pos="1 -1 4" dir="-0.25 0.25 -1" directional="true" diffuse="0.6 0.6 0.6" castshadow="true"/>
    <geom name="floor" type="plane" size="0 0 0.05" material="grid" contype="1" conaffinity="1"/>

    <!-- RootWaist -->
    <body name="pelvis" pos="0 0 0.845">
      <freejoint name="root"/>
      <inertial mass="2.5" pos="-0.0110 -0.0003 0.0331" fullinertia="0.03853 0.01735 0.05323 1.35e-07 -0.0002381 0"/>
      <site name="pelvis" pos="0 0 0"/>
      <geom name="pelvis_collision" class="body_collision" type="box" pos="-0.018 0 0.0675" size="0.160 0.25 0.0675"/>
      <!-- pelvis: RootWaist bounding box x -0.178..0.142, y +-0.25, z 0..0.135 (OR mesh) -->
      <geom name="pelvis_visual" class="visual" type="box" pos="-0.018 0 0.0675" size="0.160 0.25 0.0675" material="pelvis"/>
      <camera name="track" mode="trackcom" pos="2.244 -1.571 0.4822" xyaxes="0.5736 0.8192 0 -0.1703 0.1193 0.9781" fovy="45"/>
      <camera name="side" mode="trackcom" pos="0 -3 -0.1" xyaxes="1 0 0 0 0 1" fovy="45"/>
      <camera name="front" mode="trackcom" pos="3 0 -0.1" xyaxes="0 1 0 0 0 1" fovy="45"/>

      <!-- AxialWaist (trunk yaw link) -->
      <body name="trunk_yaw_link" pos="0 0 0.1932">
        <joint name="trunk_yaw" axis="0 0 1" range="-59.3 46.3"/>
        <inertial mass="1.0" pos="-0.0022 -0.0010 -0.0188" fullinertia="0.001978 0.0008997 0.001472 -2.06e-06 -2.97e-05 3.07e-06"/>

        <!-- FrontalWaist (torso) -->
        <body name="torso" pos="0 0 0">
          <joint name="trunk_pitch" axis="0 1 0" range="-10.1 90.4"/>
          <inertial mass="14.23545" pos="0.0330 -0.0079 0.2207" fullinertia="0.3357 0.1265 0.2634 -0.0001621 -0.01186 -0.0009141"/>
          <site name="imu" pos="0 0 0.05"/>
          <geom name="torso_collision" class="body_collision" type="box" pos="0.036 0 0.154" size="0.084 0.263 0.199"/>
          <!-- torso: RootWaist.wrl bounding box in this frame, x -0.048..0.120, y +-0.263, z -0.045..0.353 (OR) -->
          <geom name="torso_visual" class="visual" type="box" pos="0.036 0 0.154" size="0.084 0.263 0.199" material="trunk"/>

          <!-- Head: AxialNeck, FrontalNeck (rigid) -->
          <body name="neck_yaw_link" pos="0 0 0.435">
            <inertial mass="1.0" pos="0.0003 0.0002 -0.0452" fullinertia="0.000939 0.000939 0.000528 0 0 0"/>
            <body name="head" pos="0 0 0.0325">
              <inertial mass="2.0" pos="-0.0027 -0.0001 0.0670" fullinertia="0.007599 0.008325 0.0114 0 -6.58e-05 0"/>
              <geom name="head_collision" class="body_collision" type="box" pos="-0.006 0 0.0475" size="0.108 0.10 0.0805"/>
              <!-- head: FrontalNeck bounding box x -0.114..0.102, y +-0.10, z -0.033..0.128 (OR); neck EST -->
              <geom name="head_visual" class="visual" type="box" pos="-0.006 0 0.0475" size="0.108 0.10 0.0805" material="head"/>
              <geom name="neck_visual" class="visual" type="cylinder" pos="0 0 -0.04" size="0.035 0.035" material="joint"/>
            </body>
          </body>

          <!-- Right arm (rigid, hanging): FrontalRightShoulder ... FrontalRightWrist -->
          <body name="right_shoulder_pitch_link" pos="0 -0.26292 0.305">
            <inertial mass="2.0" pos="-0.0023 -0.0562 0.0085" fullinertia="0.004227 0.002127 0.004093 -8.4e-05 1.17e-05 0.0002805"/>
            <body name="right_shoulder_roll_link" pos="0 -0.084 0">
              <inertial mass="1.0" pos="-0.0085 -0.0048 -0.0273" fullinertia="0.001611 0.002188 0.001174 6.9e-05 0.0002149 6.9e-05"/>
              <!-- AxialRightShoulder: frame at the elbow -->
              <body name="right_upper_arm" pos="0 0 -0.32901">
                <inertial mass="1.0" pos="0.0003 0.0002 0.1074" fullinertia="0.006925 0.006742 0.000612 0 0 3.97e-05"/>
                <geom name="right_upper_arm_collision" class="body_collision" type="capsule" fromto="0 0 0.006 0 0 0.208" size="0.034"/>
                <!-- upper arm: r 0.034, z -0.028..0.242 from the elbow (OR); shoulder housing up to the roll axis EST -->
                <geom name="right_upper_arm_visual" class="visual" type="capsule" fromto="0 0 0.006 0 0 0.208" size="0.034" material="arm"/>
                <geom name="right_shoulder_visual" class="visual" type="capsule" fromto="0 0 0.25 0 0 0.329" size="0.045" material="joint"/>
                <body name="right_forearm" pos="0 0 0">
                  <inertial mass="1.0" pos="0.0002 0 -0.0500" fullinertia="0.00259 0.002623 0.000446 0 0 0"/>
                  <geom name="right_forearm_collision" class="body_collision" type="capsule" fromto="0 0 0 0 0 -0.100" size="0.035"/>
                  <!-- forearm: r 0.035, z -0.135..0.035 (OR); wrist and hand down to the hand CoM EST -->
                  <geom name="right_forearm_visual" class="visual" type="capsule" fromto="0 0 0 0 0 -0.100" size="0.035" material="arm"/>
                  <geom name="right_hand_visual" class="visual" type="capsule" fromto="0 0 -0.15 0 0 -0.30" size="0.03" material="joint"/>
                  <!-- AxialRightWrist 0.215 below the elbow (DM l7; OR and GZ use 0.202) -->
                  <body name="right_wrist_yaw_link" pos="0 0 -0.215">
                    <inertial mass="0.63149" pos="-0.0012 0.0006 0.0246" fullinertia="0.0007015 0.0006128 0.0003269 1.05e-05 1.09e-05 -1.15e-05"/>
                    <body name="right_hand" pos="0 0 0">
                      <inertial mass="1.17" pos="-0.0023 0.0001 -0.1086" fullinertia="0.00533 0.005345 0.000883 0 -0.000115 8.1e-06"/>
                    </body>
                  </body>
                </body>
              </body>
            </body>
          </body>

          <!-- Left arm (rigid, hanging): mirror of the right in y, with the published left values -->
          <body name="left_shoulder_pitch_link" pos="0 0.26292 0.305">
            <inertial mass="2.0" pos="-0.0023 0.0562 0.0085" fullinertia="0.004227 0.002127 0.004093 8.4e-05 1.17e-05 -0.0002805"/>
            <body name="left_shoulder_roll_link" pos="0 0.084 0">
              <inertial mass="1.0" pos="-0.0085 0.0048 -0.0273" fullinertia="0.001611 0.002188 0.001174 -6.9e-05 0.0002149 0.000163"/>
              <body name="left_upper_arm" pos="0 0 -0.32901">
                <inertial mass="1.0" pos="0.0003 -0.0002 0.1006" fullinertia="0.006925 0.006742 0.000612 0 0 -3.97e-05"/>
                <geom name="left_upper_arm_collision" class="body_collision" type="capsule" fromto="0 0 0.006 0 0 0.208" size="0.034"/>
                <!-- upper arm: r 0.034, z -0.028..0.242 from the elbow (OR); shoulder housing up to the roll axis EST -->
                <geom name="left_upper_arm_visual" class="visual" type="capsule" fromto="0 0 0.006 0 0 0.208" size="0.034" material="arm"/>
                <geom name="left_shoulder_visual" class="visual" type="capsule" fromto="0 0 0.25 0 0 0.329" size="0.045" material="joint"/>
                <body name="left_forearm" pos="0 0 0">
                  <inertial mass="1.0" pos="0.0002 0 -0.0532" fullinertia="0.00259 0.002623 0.000446 0 0 0"/>
                  <geom name="left_forearm_collision" class="body_collision" type="capsule" fromto="0 0 0 0 0 -0.100" size="0.035"/>
                  <!-- forearm: r 0.035, z -0.135..0.035 (OR); wrist and hand down to the hand CoM EST -->
                  <geom name="left_forearm_visual" class="visual" type="capsule" fromto="0 0 0 0 0 -0.100" size="0.035" material="arm"/>
                  <geom name="left_hand_visual" class="visual" type="capsule" fromto="0 0 -0.15 0 0 -0.30" size="0.03" material="joint"/>
                  <body name="left_wrist_yaw_link" pos="0 0 -0.215">
                    <inertial mass="0.63149" pos="-0.0012 -0.0006 0.0246" fullinertia="0.0007015 0.0006128 0.0003269 -1.05e-05 1.09e-05 1.15e-05"/>
                    <body name="left_hand" pos="0 0 0">
                      <inertial mass="1.17" pos="-0.0023 -0.0001 -0.1086" fullinertia="0.00533 0.005345 0.000883 0 -0.0001 -8.1e-06"/>
                    </body>
                  </body>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>

      <!-- Right leg: AxialRightHip, SagittalRightHip, FrontalRightHip, FrontalRightKnee,
           FrontalRightAnkle, SagittalRightAnkle -->
      <body name="right_hip_yaw_link" pos="0 -0.146 0">
        <joint name="right_hip_yaw" axis="0 0 1" range="-32.8 27.9"/>
        <inertial mass="0.84945" pos="0.0001 -0.0004 -0.0660" fullinertia="0.001564 0.002645 0.001706 0 -2.5e-06 0"/>
        <!-- AxialHip bounding box x -0.056..0.057, y +-0.043, z -0.135..0.008 (OR) -->
        <geom name="right_hip_yaw_visual" class="visual" type="box" pos="0.0005 0 -0.0635" size="0.0565 0.043 0.0715" material="joint"/>
        <body name="right_hip_roll_link" pos="0 0 -0.092">
          <joint name="right_hip_roll" axis="1 0 0" range="-14.2 12.5"/>
          <inertial mass="1.45459" pos="-0.0006 0.0011 0.0003" fullinertia="0.001546 0.001192 0.00227 2.97e-06 0 0"/>
          <body name="right_thigh" pos="0 0 0">
            <joint name="right_hip_pitch" axis="0 1 0" range="-31.6 42.3"/>
            <inertial mass="1.89152" pos="-0.0109 0 -0.1612" fullinertia="0.01508 0.01511 0.007473 0 0.0004421 0"/>
            <geom name="right_thigh_collision" class="leg_collision" type="capsule" fromto="-0.0215 0 -0.030 -0.0215 0 -0.302" size="0.073"/>
            <!-- SagittalHip bounding box x +-0.056, y +-0.073, z +-0.028; thigh (FrontalHip) x -0.105..0.062,
                 y +-0.073, z -0.375..0.043 (OR) -->
            <geom name="right_hip_roll_visual" class="visual" type="box" size="0.056 0.073 0.028" material="joint"/>
            <geom name="right_thigh_visual" class="visual" type="capsule" fromto="-0.0215 0 -0.030 -0.0215 0 -0.302" size="0.07" material="leg_right"/>
            <body name="right_shank" pos="0 0 -0.330">
              <joint name="right_knee" axis="0 1 0" range="-61.3 82.4"/>
              <inertial mass="1.94824" pos="-0.0066 -0.0004 -0.1464" fullinertia="0.02186 0.02141 0.003844 0 -3.16e-06 0"/>
              <geom name="right_shank_collision" class="leg_collision" type="capsule" fromto="-0.012 0 -0.015 -0.012 0 -0.284" size="0.058"/>
              <!-- shank (FrontalKnee): x -0.072..0.048, y +-0.058, z -0.342..0.043 (OR); knee axis housing EST -->
              <geom name="right_shank_visual" class="visual" type="capsule" fromto="-0.012 0 -0.015 -0.012 0 -0.284" size="0.056" material="leg_right"/>
              <geom name="right_knee_visual" class="visual" type="cylinder" fromto="0 -0.075 0 0 0.075 0" size="0.045" material="joint"/>
              <body name="right_ankle_pitch_link" pos="0 0.0175 -0.300">
                <!-- FrontalAnkle bounding box x -0.061..0.066, y -0.075..0.040, z +-0.028 (OR) -->
                <geom name="right_ankle_pitch_visual" class="visual" type="box" pos="0.0025 -0.0175 0" size="0.0635 0.0575 0.028" material="joint"/>
                <joint name="right_ankle_pitch" axis="0 1 0" range="-23.1 25.4"/>
                <inertial mass="1.50359" pos="0.0026 -0.0135 0.0002" fullinertia="0.001395 0.001589 0.002419 -6.85e-06 0 0"/>
                <body name="right_ankle_roll_link" pos="0 0 0">
                  <joint name="right_ankle_roll" axis="1 0 0" range="-19.9 42.5"/>
                  <inertial mass="3.1334" pos="0.0100 0.0009 -0.0669" fullinertia="0.007742 0.01478 0.01336 -0.0004559 0.001852 0.0001475"/>
                  <!-- ankle bracket from the ankle axes down to the JR3 (EST, inside the foot bounding box
                       x -0.070..0.175, y +-0.070, z -0.123..0.043 of the OR mesh) -->
                  <geom name="right_ankle_bracket_visual" class="visual" type="box" pos="0 0 -0.055" size="0.04 0.05 0.03" material="leg_right"/>
                  <!-- sole plate below the JR3 (massless, EST) -->
                  <body name="right_foot" pos="0 0 -0.113">
                    <site name="right_ft" pos="0 0 0"/>
                    <site name="right_sole" pos="0.0525 0 -0.010"/>
                    <geom name="right_sole_geom" class="sole" pos="0.0525 0 -0.005" size="0.1225 0.07 0.005"/>
                    <!-- foot plate on the sole (0.245 x 0.14 m) and the JR3 F/T sensor on it, at the right_ft site -->
                    <geom name="right_foot_visual" class="visual" type="box" pos="0.0525 0 0.006" size="0.122 0.069 0.006" material="foot"/>
                    <geom name="right_ft_visual" class="visual" type="cylinder" pos="0 0 0.0185" size="0.047 0.0065" material="ft_sensor"/>
                  </body>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>

      <!-- Left leg: AxialLeftHip ... SagittalLeftAnkle -->
      <body name="left_hip_yaw_link" pos="0 0.146 0">
        <joint name="left_hip_yaw" axis="0 0 1" range="-27.9 32.8"/>
        <inertial mass="0.84945" pos="0.0001 -0.0004 -0.0660" fullinertia="0.001564 0.002645 0.001706 -2.5e-06 0 0"/>
        <!-- AxialHip bounding box x -0.056..0.057, y +-0.043, z -0.135..0.008 (OR) -->
        <geom name="left_hip_yaw_visual" class="visual" type="box" pos="0.0005 0 -0.0635" size="0.0565 0.043 0.0715" material="joint"/>
        <body name="left_hip_roll_link" pos="0 0 -0.092">
          <joint name="left_hip_roll" axis="1 0 0" range="-12.5 14.2"/>
          <inertial mass="1.45459" pos="-0.0001 -0.0010 0.0002" fullinertia="0.001546 0.001192 0.00227 2.97e-06 0 0"/>
          <body name="left_thigh" pos="0 0 0">
            <joint name="left_hip_pitch" axis="0 1 0" range="-31.6 42.3"/>
            <inertial mass="1.89152" pos="-0.0109 0 -0.1612" fullinertia="0.01508 0.01511 0.007473 0 0.0004421 0"/>
            <geom name="left_thigh_collision" class="leg_collision" type="capsule" fromto="-0.0215 0 -0.030 -0.0215 0 -0.302" size="0.073"/>
            <!-- SagittalHip bounding box x +-0.056, y +-0.073, z +-0.028; thigh (FrontalHip) x -0.105..0.062,
                 y +-0.073, z -0.375..0.043 (OR) -->
            <geom name="left_hip_roll_visual" class="visual" type="box" size="0.056 0.073 0.028" material="joint"/>
            <geom name="left_thigh_visual" class="visual" type="capsule" fromto="-0.0215 0 -0.030 -0.0215 0 -0.302" size="0.07" material="leg_left"/>
            <body name="left_shank" pos="0 0 -0.330">
              <joint name="left_knee" axis="0 1 0" range="-61.3 82.4"/>
              <inertial mass="1.94824" pos="-0.0066 -0.0004 -0.1464" fullinertia="0.02186 0.02141 0.003844 0 -3.16e-06 0"/>
              <geom name="left_shank_collision" class="leg_collision" type="capsule" fromto="-0.012 0 -0.015 -0.012 0 -0.284" size="0.058"/>
              <!-- shank (FrontalKnee): x -0.072..0.048, y +-0.058, z -0.342..0.043 (OR); knee axis housing EST -->
              <geom name="left_shank_visual" class="visual" type="capsule" fromto="-0.012 0 -0.015 -0.012 0 -0.284" size="0.056" material="leg_left"/>
              <geom name="left_knee_visual" class="visual" type="cylinder" fromto="0 -0.075 0 0 0.075 0" size="0.045" material="joint"/>
              <body name="left_ankle_pitch_link" pos="0 -0.0175 -0.300">
                <!-- FrontalAnkle bounding box x -0.061..0.066, y -0.040..0.075, z +-0.028 (OR) -->
                <geom name="left_ankle_pitch_visual" class="visual" type="box" pos="0.0025 0.0175 0" size="0.0635 0.0575 0.028" material="joint"/>
                <joint name="left_ankle_pitch" axis="0 1 0" range="-23.1 25.4"/>
                <inertial mass="1.50359" pos="0.0020 0.0138 0.0000" fullinertia="0.001392 0.00159 0.002416 1.21e-05 0 0"/>
                <body name="left_ankle_roll_link" pos="0 0 0">
                  <joint name="left_ankle_roll" axis="1 0 0" range="-42.5 19.9"/>
                  <inertial mass="3.1334" pos="0.0101 -0.0008 -0.0669" fullinertia="0.007764 0.01459 0.01316 0.0005243 0.001425 -0.0001739"/>
                  <!-- ankle bracket from the ankle axes down to the JR3 (EST, inside the foot bounding box
                       x -0.070..0.175, y +-0.070, z -0.123..0.043 of the OR mesh) -->
                  <geom name="left_ankle_bracket_visual" class="visual" type="box" pos="0 0 -0.055" size="0.04 0.05 0.03" material="leg_left"/>
                  <body name="left_foot" pos="0 0 -0.113">
                    <site name="left_ft" pos="0 0 0"/>
                    <site name="left_sole" pos="0.0525 0 -0.010"/>
                    <geom name="left_sole_geom" class="sole" pos="0.0525 0 -0.005" size="0.1225 0.07 0.005"/>
                    <!-- foot plate on the sole (0.245 x 0.14 m) and the JR3 F/T sensor on it, at the left_ft site -->
                    <geom name="left_foot_visual" class="visual" type="box" pos="0.0525 0 0.006" size="0.122 0.069 0.006" material="foot"/>
                    <geom name="left_ft_visual" class="visual" type="cylinder" pos="0 0 0.0185" size="0.047 0.0065" material="ft_sensor"/>
                  </body>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <!-- Gains, force and control ranges: set by build_teo_model (teo.py). -->
  <actuator>
    <position name="right_hip_yaw" joint="right_hip_yaw"/>
    <position name="right_hip_roll" joint="right_hip_roll"/>
    <position name="right_hip_pitch" joint="right_hip_pitch"/>
    <position name="right_knee" joint="right_knee"/>
    <position name="right_ankle_pitch" joint="right_ankle_pitch"/>
    <position name="right_ankle_roll" joint="right_ankle_roll"/>
    <position name="left_hip_yaw" joint="left_hip_yaw"/>
    <position name="left_hip_roll" joint="left_hip_roll"/>
    <position name="left_hip_pitch" joint="left_hip_pitch"/>
    <position name="left_knee" joint="left_knee"/>
    <position name="left_ankle_pitch" joint="left_ankle_pitch"/>
    <position name="left_ankle_roll" joint="left_ankle_roll"/>
    <position name="trunk_yaw" joint="trunk_yaw"/>
    <position name="trunk_pitch" joint="trunk_pitch"/>
  </actuator>

  <sensor>
    <jointpos name="right_hip_yaw_pos" joint="right_hip_yaw"/>
    <jointpos name="right_hip_roll_pos" joint="right_hip_roll"/>
    <jointpos name="right_hip_pitch_pos" joint="right_hip_pitch"/>
    <jointpos name="right_knee_pos" joint="right_knee"/>
    <jointpos name="right_ankle_pitch_pos" joint="right_ankle_pitch"/>
    <jointpos name="right_ankle_roll_pos" joint="right_ankle_roll"/>
    <jointpos name="left_hip_yaw_pos" joint="left_hip_yaw"/>
    <jointpos name="left_hip_roll_pos" joint="left_hip_roll"/>
    <jointpos name="left_hip_pitch_pos" joint="left_hip_pitch"/>
    <jointpos name="left_knee_pos" joint="left_knee"/>
    <jointpos name="left_ankle_pitch_pos" joint="left_ankle_pitch"/>
    <jointpos name="left_ankle_roll_pos" joint="left_ankle_roll"/>
    <jointvel name="right_hip_yaw_vel" joint="right_hip_yaw"/>
    <jointvel name="right_hip_roll_vel" joint="right_hip_roll"/>
    <jointvel name="right_hip_pitch_vel" joint="right_hip_pitch"/>
    <jointvel name="right_knee_vel" joint="right_knee"/>
    <jointvel name="right_ankle_pitch_vel" joint="right_ankle_pitch"/>
    <jointvel name="right_ankle_roll_vel" joint="right_ankle_roll"/>
    <jointvel name="left_hip_yaw_vel" joint="left_hip_yaw"/>
    <jointvel name="left_hip_roll_vel" joint="left_hip_roll"/>
    <jointvel name="left_hip_pitch_vel" joint="left_hip_pitch"/>
    <jointvel name="left_knee_vel" joint="left_knee"/>
    <jointvel name="left_ankle_pitch_vel" joint="left_ankle_pitch"/>
    <jointvel name="left_ankle_roll_vel" joint="left_ankle_roll"/>
    <jointpos name="trunk_yaw_pos" joint="trunk_yaw"/>
    <jointpos name="trunk_pitch_pos" joint="trunk_pitch"/>
    <jointvel name="trunk_yaw_vel" joint="trunk_yaw"/>
    <jointvel name="trunk_pitch_vel" joint="trunk_pitch"/>

    <force name="right_foot_force" site="right_ft"/>
    <torque name="right_foot_torque" site="right_ft"/>
    <force name="left_foot_force" site="left_ft"/>
    <torque name="left_foot_torque" site="left_ft"/>
    <contact name="right_foot_contact" geom1="floor" body2="right_foot" data="found force torque pos" reduce="netforce" num="1"/>
    <contact name="left_foot_contact" geom1="floor" body2="left_foot" data="found force torque pos" reduce="netforce" num="1"/>

    <!-- Fall detection: floor contact of a non-foot body (data "found" = the number of matching contacts).
         The upper-body sensor covers the trunk links, head and arms (the subtree above the trunk yaw joint). -->
    <contact name="pelvis_floor_contact" geom1="floor" body2="pelvis" data="found" num="1"/>
    <contact name="upper_body_floor_contact" geom1="floor" subtree2="trunk_yaw_link" data="found" num="1"/>
    <contact name="right_thigh_floor_contact" geom1="floor" body2="right_thigh" data="found" num="1"/>
    <contact name="right_shank_floor_contact" geom1="floor" body2="right_shank" data="found" num="1"/>
    <contact name="left_thigh_floor_contact" geom1="floor" body2="left_thigh" data="found" num="1"/>
    <contact name="left_shank_floor_contact" geom1="floor" body2="left_shank" data="found" num="1"/>
    <!-- Sole-site poses (read by the TEOBalance task instead of its forward kinematics). -->
    <framepos name="right_sole_pos" objtype="site" objname="right_sole"/>
    <framexaxis name="right_sole_xaxis" objtype="site" objname="right_sole"/>
    <framepos name="left_sole_pos" objtype="site" objname="left_sole"/>
    <framexaxis name="left_sole_xaxis" objtype="site" objname="left_sole"/>
    <!-- JR3 sensor frames, to express the ankle F/T readings in the world frame. -->
    <framepos name="right_ft_pos" objtype="site" objname="right_ft"/>
    <framequat name="right_ft_quat" objtype="site" objname="right_ft"/>
    <framepos name="left_ft_pos" objtype="site" objname="left_ft"/>
    <framequat name="left_ft_quat" objtype="site" objname="left_ft"/>

    <accelerometer name="imu_acc" site="imu"/>
    <gyro name="imu_gyro" site="imu"/>
    <framequat name="imu_quat" objtype="site" objname="imu"/>
    <framepos name="pelvis_pos" objtype="site" objname="pelvis"/>
    <framequat name="pelvis_quat" objtype="site" objname="pelvis"/>
    <framelinvel name="pelvis_linvel" objtype="site" objname="pelvis"/>
    <subtreecom name="com" body="pelvis"/>
    <subtreelinvel name="com_vel" body="pelvis"/>
    <subtreeangmom name="angmom" body="pelvis"/>
  </sensor>
</mujoco>
