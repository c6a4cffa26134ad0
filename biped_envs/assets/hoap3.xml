<!--
  HOAP-3 (Fujitsu miniature humanoid, about 0.60 m, 8.8 kg, 28 joints) on a floating pelvis.
  Authored from the figures of the Fujitsu "HOAP-3 instruction manual" (2006): section 6.1 Table 6.1-2
  (link lengths, DH), section 6.2 and the attached mass sheet (link masses, CoMs, inertias, as reproduced
  in the published HOAP-3 dynamics and SL models), Table 6.4-1 (joint ranges), Table 6.5-1 (joint torques),
  section 6.6 (posture sensor, FSR foot sensors); the foot outline of the SL HOAP-3 model (SL_user.h) and
  the FSR geometry of the hoap3_read_sensors driver (sensors.h).  No third-party model file was used.

  Conventions: x forward, y left, z up.  Every body frame sits on its joint with world-aligned axes at the
  zero pose: legs straight, feet flat, ARMS HANGING DOWN (the manual's arm-forward shoulder-pitch zero is
  shifted by -90 deg, so the shoulder-pitch range -91...151 deg becomes -181...61 deg and the arm CoMs and
  inertias of the arm-forward mass sheet are rotated by +90 deg about y).
  The root frame is the manual's WAIST frame: the waist-pitch joint, 0.305 m above the soles at the zero pose.

  * Joint order per chain follows the manual's numbering (RLEG_JOINT[1..6] = hip yaw, roll, pitch, knee,
    ankle pitch, roll; RARM_JOINT[1..6] = shoulder pitch, roll, yaw, elbow, fingers, hand torsion;
    BODY_JOINT[1] = waist pitch; HEAD_JOINT[1..3] = pan, tilt, roll).
  * Ranges: manual Table 6.4-1, in degrees (compiler angle="degree"; the builder converts them to radians).
  * Masses, CoMs (m, from the link's joint, world axes at the zero pose) and diagonal inertias (kg m^2 about
    the CoM): the mass sheet; products of inertia are not used (their sign convention is unknown).
    The chest CoM is z = +0.0842 above the waist joint, as every copy of the sheet in the manual's own
    WAIST frame gives it (a copy with -0.0408 in a shifted frame would put it outside the chest's hull).
    The head tilt link is massless on the sheet, so tilt and roll are two hinges of one body (head).
  * Feet: the sole outline 0.108 x 0.073 m (ankle 0.040 m from the heel, 0.0415 m from the outer edge) as a
    box 0.010 m thick (FOOTTHICK) whose bottom sits 1 mm above the sole plane; the robot stands on four FSR
    pads per sole (spheres of radius 4 mm, bottoms on the sole plane, 0.040 m below the ankle axes) at the
    FSR positions of the driver: 55.5 mm forward / 27.5 mm back, 28.5 mm outward / 18.5 mm inward of the
    ankle.  A touch sensor on each pad reads its normal force (the FSR).  The pad protrusion (1 mm) is EST:
    the sole box touches the floor only once the foot tilts by about 4 deg.  Soles and pads use a stiffer
    contact (solref 0.008 s instead of 0.02 s; EST) so that the pads sink by about 0.15 mm, not 1 mm, in stance.
  * Posture sensor (IMU): on the chest at (-0.0325, 0, 0.1095) from the waist joint (EST, the mc_rtc HOAP-3
    module's accelerometer frame; the manual gives no position).
  * Visual geoms (contype 0): boxes/capsules with the links' real extents; collision primitives in group 3.

  Armature, damping, actuator gains and torque limits are set by biped_envs.robots.hoap3.build_hoap3_model.
-->
<mujoco model="hoap3">
  <compiler angle="degree" inertiafromgeom="false" autolimits="true"/>
  <option timestep="0.002" integrator="implicitfast"/>
  <statistic extent="1" center="0 0 0.3"/>

  <visual>
    <global offwidth="1280" offheight="960"/>
    <headlight ambient="0.35 0.35 0.35" diffuse="0.5 0.5 0.5"/>
    <quality shadowsize="8192"/>
    <map znear="0.01"/>
  </visual>

  <asset>
    <texture name="grid" type="2d" builtin="checker" rgb1="0.2 0.3 0.4" rgb2="0.3 0.4 0.5" width="512" height="512"/>
    <material name="grid" texture="grid" texrepeat="10 10" reflectance="0.1"/>
    <material name="shell" rgba="0.93 0.93 0.95 1" specular="0.4"/>
    <material name="trim" rgba="0.12 0.27 0.65 1" specular="0.4"/>
    <material name="dark" rgba="0.12 0.12 0.14 1"/>
    <material name="visor" rgba="0.05 0.08 0.15 1" specular="0.8"/>
    <material name="sole" rgba="0.15 0.15 0.15 1"/>
    <material name="collision" rgba="0.55 0.6 0.7 0.5"/>
  </asset>

  <default>
    <joint limited="true"/>
    <geom condim="3" friction="1 0.005 0.0001"/>
    <site group="4" size="0.005" rgba="1 0.2 0.2 1"/>
    <!-- Collision filter (as TEO's model): floor ct=1 ca=1; upper body ct=2 ca=1 (floor only);
         legs ct=6 ca=5 (floor and the other leg). -->
    <default class="body_collision">
      <geom contype="2" conaffinity="1" group="3" material="collision"/>
    </default>
    <default class="leg_collision">
      <geom contype="6" conaffinity="5" group="3" material="collision"/>
    </default>
    <default class="sole">
      <geom type="box" contype="6" conaffinity="5" group="0" material="sole" solref="0.008 1"/>
    </default>
    <default class="fsr_pad">
      <geom type="sphere" size="0.004" contype="6" conaffinity="5" group="0" material="dark" solref="0.008 1"/>
    </default>
    <default class="fsr">
      <site type="sphere" size="0.0065" group="4" rgba="1 0.6 0 0.6"/>
    </default>
    <default class="visual">
      <geom contype="0" conaffinity="0" group="2" material="shell"/>
    </default>
  </default>

  <worldbody>
    <light name="sun" pos="0 0 3" dir="0.2 0.3 -1" directional="true" castshadow="true" diffuse="0.6 0.6 0.6"/>
    <geom name="floor" type="plane" size="0 0 0.05" material="grid" contype="1" conaffinity="1"/>

    <!-- WAIST link (pelvis), root at the waist-pitch joint -->
    <body name="pelvis" pos="0 0 0.305">
      <freejoint name="root"/>
      <inertial mass="0.417" pos="-0.0323 0.0003 0.0111" diaginertia="0.000661 0.000170 0.000642"/>
      <site name="pelvis" pos="0 0 0"/>
      <camera name="tracking" mode="trackcom" pos="0.75 -0.75 0.22" xyaxes="0.7071 0.7071 0 -0.1414 0.1414 0.98"/>
      <camera name="side" mode="trackcom" pos="0 -1.0 0.0" xyaxes="1 0 0 0 0 1"/>
      <camera name="front" mode="trackcom" pos="1.0 0 0.0" xyaxes="0 1 0 0 0 1"/>
      <geom class="visual" material="trim" type="box" pos="-0.035 0 -0.026" size="0.038 0.062 0.026"/>
      <geom name="pelvis_collision" class="body_collision" type="box" pos="-0.035 0 -0.022" size="0.038 0.062 0.022"/>

      <!-- BODY_JOINT[1] waist pitch: the chest (upper body) -->
      <body name="chest" pos="0 0 0">
        <joint name="waist_pitch" axis="0 1 0" range="-1 90"/>
        <inertial mass="3.26" pos="-0.0495 0.0009 0.0842" diaginertia="0.0122 0.0176 0.0157"/>
        <site name="imu" pos="-0.0325 0 0.1095"/>
        <geom class="visual" type="box" pos="-0.03 0 0.09" size="0.05 0.083 0.092"/>
        <geom class="visual" material="trim" type="box" pos="0.019 0 0.105" size="0.003 0.055 0.05"/>
        <geom class="visual" material="trim" type="box" pos="-0.1 0 0.088" size="0.022 0.068 0.085"/>
        <geom class="visual" material="trim" type="cylinder" fromto="0 0 -0.004 -0.07 0 -0.004" size="0.03"/>
        <geom name="chest_collision" class="body_collision" type="box" pos="-0.052 0 0.088" size="0.072 0.085 0.1"/>

        <!-- HEAD_JOINT[1] pan (RC servo) -->
        <body name="head_pan_link" pos="-0.035 0 0.125">
          <joint name="head_pan" axis="0 0 1" range="-60 60"/>
          <inertial mass="0.071" pos="0.0054 -0.0016 0.0564" diaginertia="6.9e-05 6.4e-05 3.3e-05"/>
          <geom class="visual" material="dark" type="cylinder" fromto="0.005 0 0 0.005 0 0.07" size="0.016"/>
          <!-- HEAD_JOINT[2] tilt and HEAD_JOINT[3] roll (RC servos) at (+0.015, 0, +0.103) from the pan joint;
               the tilt link is massless, so both hinges live in this body (tilt first). -->
          <body name="head" pos="0.015 0 0.103">
            <joint name="head_tilt" axis="0 -1 0" range="-45 15"/>
            <joint name="head_roll" axis="-1 0 0" range="-15 15"/>
            <inertial mass="0.412" pos="-0.001 0 0.0052" diaginertia="0.000552 0.000682 0.000732"/>
            <!-- the head top is 0.070 m above the tilt axis: 0.603 m above the soles at the zero pose -->
            <geom name="head_shell" class="visual" type="ellipsoid" pos="-0.005 0 0.012" size="0.055 0.056 0.058"/>
            <geom class="visual" material="trim" type="cylinder" fromto="-0.005 -0.057 0.012 -0.005 0.057 0.012" size="0.022"/>
            <geom class="visual" material="visor" type="ellipsoid" pos="0.03 0 0.0" size="0.024 0.045 0.025"/>
            <geom class="visual" material="trim" type="sphere" pos="0.05 -0.03 -0.004" size="0.009"/>
            <geom class="visual" material="trim" type="sphere" pos="0.05 0.03 -0.004" size="0.009"/>
            <geom name="head_collision" class="body_collision" type="box" pos="-0.005 0 0.01" size="0.052 0.056 0.06"/>
          </body>
        </body>

          <!-- RARM_JOINT[1] -->
          <body name="right_shoulder_pitch_link" pos="-0.035 -0.111 0.125">
            <joint name="right_shoulder_pitch" axis="0 1 0" range="-181 61"/>
            <inertial mass="0.21" pos="-0.0067 0.0063 -0.0001" diaginertia="6.7e-05 7.3e-05 8.7e-05"/>
            <geom class="visual" material="trim" type="cylinder" fromto="0 0.03 0 0 -0.022 0" size="0.026"/>
            <!-- RARM_JOINT[2] -->
            <body name="right_upper_arm" pos="0 0 0">
              <joint name="right_shoulder_roll" axis="1 0 0" range="-96 1"/>
              <inertial mass="0.234" pos="-0.0038 -0.0007 -0.0464" diaginertia="0.000167 0.00019 9.6e-05"/>
              <geom class="visual" material="shell" type="capsule" fromto="0 0 -0.025 0 0 -0.09" size="0.022"/>
              <geom name="right_upper_arm_collision" class="body_collision" type="capsule" fromto="0 0 -0.025 0 0 -0.09" size="0.022"/>
              <!-- RARM_JOINT[3] -->
              <body name="right_shoulder_yaw_link" pos="0 0 -0.111">
                <joint name="right_shoulder_yaw" axis="0 0 -1" range="-91 91"/>
                <inertial mass="0.1965" pos="-0.0027 0.0016 0.0022" diaginertia="6.5e-05 5.3e-05 6.8e-05"/>
                <geom class="visual" material="trim" type="cylinder" fromto="0 -0.02 0 0 0.02 0" size="0.019"/>
                <!-- RARM_JOINT[4] elbow: forearm, hand and fingers share the published 0.216 kg forearm link
                     (mass sheet); the hand (0.012 kg) and finger (0.004 kg) shares are EST, all three CoMs at the
                     published forearm CoM and the inertia split in proportion to mass, so the sum is the sheet value. -->
                <body name="right_forearm" pos="0 0 0">
                  <joint name="right_elbow" axis="0 1 0" range="-115 1"/>
                  <inertial mass="0.2" pos="0.001 -0.0006 -0.0664" diaginertia="0.000334259 0.000312037 9.53704e-05"/>
                  <geom class="visual" material="shell" type="capsule" fromto="0 0 -0.012 0 0 -0.045" size="0.02"/>
                  <geom name="right_forearm_collision" class="body_collision" type="capsule" fromto="0 0 -0.012 0 0 -0.13" size="0.02"/>
                  <!-- RARM_JOINT[6] hand torsion (RC servo), 0.0478 m beyond the elbow (JD) -->
                  <body name="right_hand" pos="0 0 -0.0478">
                    <joint name="right_wrist_yaw" axis="0 0 -1" range="-90 90"/>
                    <inertial mass="0.012" pos="0.001 -0.0006 -0.0186" diaginertia="2.00556e-05 1.87222e-05 5.72222e-06"/>
                    <geom class="visual" material="trim" type="box" pos="0 0 -0.042" size="0.018 0.014 0.042"/>
                    <!-- RARM_JOINT[5] fingers (RC-servo gripper; axis EST) -->
                    <body name="right_fingers_link" pos="0.01 0 -0.085">
                      <joint name="right_fingers" axis="0 1 0" range="-60 60"/>
                      <inertial mass="0.004" pos="-0.009 -0.0006 0.0664" diaginertia="6.68519e-06 6.24074e-06 1.90741e-06"/>
                      <geom class="visual" material="shell" type="box" pos="0 0 -0.019" size="0.006 0.013 0.019"/>
                    </body>
                  </body>
                </body>
              </body>
            </body>
          </body>
          <!-- LARM_JOINT[1] -->
          <body name="left_shoulder_pitch_link" pos="-0.035 0.111 0.125">
            <joint name="left_shoulder_pitch" axis="0 1 0" range="-181 61"/>
            <inertial mass="0.21" pos="-0.0067 -0.0063 -0.0001" diaginertia="6.7e-05 7.3e-05 8.7e-05"/>
            <geom class="visual" material="trim" type="cylinder" fromto="0 -0.03 0 0 0.022 0" size="0.026"/>
            <!-- LARM_JOINT[2] -->
            <body name="left_upper_arm" pos="0 0 0">
              <joint name="left_shoulder_roll" axis="1 0 0" range="-1 96"/>
              <inertial mass="0.234" pos="-0.0038 0.0007 -0.0464" diaginertia="0.000167 0.00019 9.6e-05"/>
              <geom class="visual" material="shell" type="capsule" fromto="0 0 -0.025 0 0 -0.09" size="0.022"/>
              <geom name="left_upper_arm_collision" class="body_collision" type="capsule" fromto="0 0 -0.025 0 0 -0.09" size="0.022"/>
              <!-- LARM_JOINT[3] -->
              <body name="left_shoulder_yaw_link" pos="0 0 -0.111">
                <joint name="left_shoulder_yaw" axis="0 0 -1" range="-91 91"/>
                <inertial mass="0.1965" pos="-0.0027 -0.0016 0.0022" diaginertia="6.5e-05 5.3e-05 6.8e-05"/>
                <geom class="visual" material="trim" type="cylinder" fromto="0 0.02 0 0 -0.02 0" size="0.019"/>
                <!-- LARM_JOINT[4] elbow: forearm, hand and fingers share the published 0.216 kg forearm link
                     (mass sheet); the hand (0.012 kg) and finger (0.004 kg) shares are EST, all three CoMs at the
                     published forearm CoM and the inertia split in proportion to mass, so the sum is the sheet value. -->
                <body name="left_forearm" pos="0 0 0">
                  <joint name="left_elbow" axis="0 1 0" range="-115 1"/>
                  <inertial mass="0.2" pos="0.001 0.0006 -0.0664" diaginertia="0.000334259 0.000312037 9.53704e-05"/>
                  <geom class="visual" material="shell" type="capsule" fromto="0 0 -0.012 0 0 -0.045" size="0.02"/>
                  <geom name="left_forearm_collision" class="body_collision" type="capsule" fromto="0 0 -0.012 0 0 -0.13" size="0.02"/>
                  <!-- LARM_JOINT[6] hand torsion (RC servo), 0.0478 m beyond the elbow (JD) -->
                  <body name="left_hand" pos="0 0 -0.0478">
                    <joint name="left_wrist_yaw" axis="0 0 -1" range="-90 90"/>
                    <inertial mass="0.012" pos="0.001 0.0006 -0.0186" diaginertia="2.00556e-05 1.87222e-05 5.72222e-06"/>
                    <geom class="visual" material="trim" type="box" pos="0 0 -0.042" size="0.018 0.014 0.042"/>
                    <!-- LARM_JOINT[5] fingers (RC-servo gripper; axis EST) -->
                    <body name="left_fingers_link" pos="0.01 0 -0.085">
                      <joint name="left_fingers" axis="0 1 0" range="-60 60"/>
                      <inertial mass="0.004" pos="-0.009 0.0006 0.0664" diaginertia="6.68519e-06 6.24074e-06 1.90741e-06"/>
                      <geom class="visual" material="shell" type="box" pos="0 0 -0.019" size="0.006 0.013 0.019"/>
                    </body>
                  </body>
                </body>
              </body>
            </body>
          </body>
      </body>

      <!-- RLEG_JOINT[1] -->
      <body name="right_hip_yaw_link" pos="-0.035 -0.039 -0.055">
        <joint name="right_hip_yaw" axis="0 0 1" range="-91 31"/>
        <inertial mass="0.0587" pos="0.0022 -0.003 0.0336" diaginertia="4.3e-05 6e-05 3e-05"/>
        <geom class="visual" material="trim" type="box" pos="0 0 0.012" size="0.022 0.02 0.012"/>
        <!-- RLEG_JOINT[2] -->
        <body name="right_hip_roll_link" pos="0 0 0">
          <joint name="right_hip_roll" axis="1 0 0" range="-31 21"/>
          <inertial mass="0.21" pos="0.0024 -0.0011 -0.0027" diaginertia="5.5e-05 5.9e-05 6.9e-05"/>
          <geom class="visual" material="trim" type="cylinder" fromto="-0.024 0 0 0.024 0 0" size="0.02"/>
          <!-- RLEG_JOINT[3] -->
          <body name="right_thigh" pos="0 0 0">
            <joint name="right_hip_pitch" axis="0 1 0" range="-82 71"/>
            <inertial mass="0.519" pos="0.0062 -0.0033 -0.0698" diaginertia="0.000715 0.00067 0.000333"/>
            <geom class="visual" material="trim" type="cylinder" fromto="0 -0.026 0 0 0.026 0" size="0.021"/>
            <geom class="visual" material="shell" type="box" pos="0.002 0 -0.055" size="0.027 0.025 0.038"/>
            <geom name="right_thigh_collision" class="leg_collision" type="capsule" fromto="0 0 -0.02 0 0 -0.085" size="0.025"/>
            <!-- RLEG_JOINT[4] -->
            <body name="right_shank" pos="0 0 -0.105">
              <joint name="right_knee" axis="0 1 0" range="-1 130"/>
              <inertial mass="0.328" pos="0.0054 -0.0047 -0.0509" diaginertia="0.000335 0.000273 0.000214"/>
              <geom class="visual" material="trim" type="cylinder" fromto="0 -0.026 0 0 0.026 0" size="0.019"/>
              <geom class="visual" material="shell" type="box" pos="0.003 0 -0.052" size="0.026 0.024 0.036"/>
              <geom name="right_shank_collision" class="leg_collision" type="capsule" fromto="0 0 -0.02 0 0 -0.085" size="0.024"/>
              <!-- RLEG_JOINT[5] -->
              <body name="right_ankle_pitch_link" pos="0 0 -0.105">
                <joint name="right_ankle_pitch" axis="0 1 0" range="-61 61"/>
                <inertial mass="0.195" pos="0.0037 -0.0013 0.0029" diaginertia="5.3e-05 5.3e-05 6.4e-05"/>
                <geom class="visual" material="trim" type="cylinder" fromto="0 -0.024 0 0 0.024 0" size="0.017"/>
                <!-- RLEG_JOINT[6] -->
                <body name="right_foot" pos="0 0 0">
                  <joint name="right_ankle_roll" axis="1 0 0" range="-25 25"/>
                  <inertial mass="0.154" pos="0.0083 -0.0032 -0.0292" diaginertia="8.2e-05 0.000178 0.000219"/>
                  <geom class="visual" material="shell" type="box" pos="0.008 -0.005 -0.019" size="0.04 0.028 0.01"/>
                  <site name="right_sole" pos="0.014 -0.005 -0.040"/>
                  <geom name="right_sole_geom" class="sole" pos="0.014 -0.005 -0.034" size="0.054 0.0365 0.005"/>
                  <geom name="right_fsr_front_outer_pad" class="fsr_pad" pos="0.0555 -0.0285 -0.036"/>
                  <site name="right_fsr_front_outer" class="fsr" pos="0.0555 -0.0285 -0.036"/>
                  <geom name="right_fsr_front_inner_pad" class="fsr_pad" pos="0.0555 0.0185 -0.036"/>
                  <site name="right_fsr_front_inner" class="fsr" pos="0.0555 0.0185 -0.036"/>
                  <geom name="right_fsr_back_outer_pad" class="fsr_pad" pos="-0.0275 -0.0285 -0.036"/>
                  <site name="right_fsr_back_outer" class="fsr" pos="-0.0275 -0.0285 -0.036"/>
                  <geom name="right_fsr_back_inner_pad" class="fsr_pad" pos="-0.0275 0.0185 -0.036"/>
                  <site name="right_fsr_back_inner" class="fsr" pos="-0.0275 0.0185 -0.036"/>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
      <!-- LLEG_JOINT[1] -->
      <body name="left_hip_yaw_link" pos="-0.035 0.039 -0.055">
        <joint name="left_hip_yaw" axis="0 0 1" range="-31 91"/>
        <inertial mass="0.0587" pos="0.0022 0.003 0.0336" diaginertia="4.3e-05 6e-05 3e-05"/>
        <geom class="visual" material="trim" type="box" pos="0 0 0.012" size="0.022 0.02 0.012"/>
        <!-- LLEG_JOINT[2] -->
        <body name="left_hip_roll_link" pos="0 0 0">
          <joint name="left_hip_roll" axis="1 0 0" range="-21 31"/>
          <inertial mass="0.21" pos="0.0024 0.0011 -0.0027" diaginertia="5.5e-05 5.9e-05 6.9e-05"/>
          <geom class="visual" material="trim" type="cylinder" fromto="-0.024 0 0 0.024 0 0" size="0.02"/>
          <!-- LLEG_JOINT[3] -->
          <body name="left_thigh" pos="0 0 0">
            <joint name="left_hip_pitch" axis="0 1 0" range="-82 71"/>
            <inertial mass="0.519" pos="0.0062 0.0033 -0.0698" diaginertia="0.000715 0.00067 0.000333"/>
            <geom class="visual" material="trim" type="cylinder" fromto="0 0.026 0 0 -0.026 0" size="0.021"/>
            <geom class="visual" material="shell" type="box" pos="0.002 0 -0.055" size="0.027 0.025 0.038"/>
            <geom name="left_thigh_collision" class="leg_collision" type="capsule" fromto="0 0 -0.02 0 0 -0.085" size="0.025"/>
            <!-- LLEG_JOINT[4] -->
            <body name="left_shank" pos="0 0 -0.105">
              <joint name="left_knee" axis="0 1 0" range="-1 130"/>
              <inertial mass="0.328" pos="0.0054 0.0047 -0.0509" diaginertia="0.000335 0.000273 0.000214"/>
              <geom class="visual" material="trim" type="cylinder" fromto="0 0.026 0 0 -0.026 0" size="0.019"/>
              <geom class="visual" material="shell" type="box" pos="0.003 0 -0.052" size="0.026 0.024 0.036"/>
              <geom name="left_shank_collision" class="leg_collision" type="capsule" fromto="0 0 -0.02 0 0 -0.085" size="0.024"/>
              <!-- LLEG_JOINT[5] -->
              <body name="left_ankle_pitch_link" pos="0 0 -0.105">
                <joint name="left_ankle_pitch" axis="0 1 0" range="-61 61"/>
                <inertial mass="0.195" pos="0.0037 0.0013 0.0029" diaginertia="5.3e-05 5.3e-05 6.4e-05"/>
                <geom class="visual" material="trim" type="cylinder" fromto="0 0.024 0 0 -0.024 0" size="0.017"/>
                <!-- LLEG_JOINT[6] -->
                <body name="left_foot" pos="0 0 0">
                  <joint name="left_ankle_roll" axis="1 0 0" range="-25 25"/>
                  <inertial mass="0.154" pos="0.0083 0.0032 -0.0292" diaginertia="8.2e-05 0.000178 0.000219"/>
                  <geom class="visual" material="shell" type="box" pos="0.008 0.005 -0.019" size="0.04 0.028 0.01"/>
                  <site name="left_sole" pos="0.014 0.005 -0.040"/>
                  <geom name="left_sole_geom" class="sole" pos="0.014 0.005 -0.034" size="0.054 0.0365 0.005"/>
                  <geom name="left_fsr_front_outer_pad" class="fsr_pad" pos="0.0555 0.0285 -0.036"/>
                  <site name="left_fsr_front_outer" class="fsr" pos="0.0555 0.0285 -0.036"/>
                  <geom name="left_fsr_front_inner_pad" class="fsr_pad" pos="0.0555 -0.0185 -0.036"/>
                  <site name="left_fsr_front_inner" class="fsr" pos="0.0555 -0.0185 -0.036"/>
                  <geom name="left_fsr_back_outer_pad" class="fsr_pad" pos="-0.0275 0.0285 -0.036"/>
                  <site name="left_fsr_back_outer" class="fsr" pos="-0.0275 0.0285 -0.036"/>
                  <geom name="left_fsr_back_inner_pad" class="fsr_pad" pos="-0.0275 -0.0185 -0.036"/>
                  <site name="left_fsr_back_inner" class="fsr" pos="-0.0275 -0.0185 -0.036"/>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <!-- Gains, force and control ranges: set by build_hoap3_model (hoap3.py). -->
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
    <position name="right_shoulder_pitch" joint="right_shoulder_pitch"/>
    <position name="right_shoulder_roll" joint="right_shoulder_roll"/>
    <position name="right_shoulder_yaw" joint="right_shoulder_yaw"/>
    <position name="right_elbow" joint="right_elbow"/>
    <position name="right_fingers" joint="right_fingers"/>
    <position name="right_wrist_yaw" joint="right_wrist_yaw"/>
    <position name="left_shoulder_pitch" joint="left_shoulder_pitch"/>
    <position name="left_shoulder_roll" joint="left_shoulder_roll"/>
    <position name="left_shoulder_yaw" joint="left_shoulder_yaw"/>
    <position name="left_elbow" joint="left_elbow"/>
    <position name="left_fingers" joint="left_fingers"/>
    <position name="left_wrist_yaw" joint="left_wrist_yaw"/>
    <position name="waist_pitch" joint="waist_pitch"/>
    <position name="head_pan" joint="head_pan"/>
    <position name="head_tilt" joint="head_tilt"/>
    <position name="head_roll" joint="head_roll"/>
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
    <jointpos name="right_shoulder_pitch_pos" joint="right_shoulder_pitch"/>
    <jointpos name="right_shoulder_roll_pos" joint="right_shoulder_roll"/>
    <jointpos name="right_shoulder_yaw_pos" joint="right_shoulder_yaw"/>
    <jointpos name="right_elbow_pos" joint="right_elbow"/>
    <jointpos name="right_fingers_pos" joint="right_fingers"/>
    <jointpos name="right_wrist_yaw_pos" joint="right_wrist_yaw"/>
    <jointpos name="left_shoulder_pitch_pos" joint="left_shoulder_pitch"/>
    <jointpos name="left_shoulder_roll_pos" joint="left_shoulder_roll"/>
    <jointpos name="left_shoulder_yaw_pos" joint="left_shoulder_yaw"/>
    <jointpos name="left_elbow_pos" joint="left_elbow"/>
    <jointpos name="left_fingers_pos" joint="left_fingers"/>
    <jointpos name="left_wrist_yaw_pos" joint="left_wrist_yaw"/>
    <jointpos name="waist_pitch_pos" joint="waist_pitch"/>
    <jointpos name="head_pan_pos" joint="head_pan"/>
    <jointpos name="head_tilt_pos" joint="head_tilt"/>
    <jointpos name="head_roll_pos" joint="head_roll"/>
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
    <jointvel name="right_shoulder_pitch_vel" joint="right_shoulder_pitch"/>
    <jointvel name="right_shoulder_roll_vel" joint="right_shoulder_roll"/>
    <jointvel name="right_shoulder_yaw_vel" joint="right_shoulder_yaw"/>
    <jointvel name="right_elbow_vel" joint="right_elbow"/>
    <jointvel name="right_fingers_vel" joint="right_fingers"/>
    <jointvel name="right_wrist_yaw_vel" joint="right_wrist_yaw"/>
    <jointvel name="left_shoulder_pitch_vel" joint="left_shoulder_pitch"/>
    <jointvel name="left_shoulder_roll_vel" joint="left_shoulder_roll"/>
    <jointvel name="left_shoulder_yaw_vel" joint="left_shoulder_yaw"/>
    <jointvel name="left_elbow_vel" joint="left_elbow"/>
    <jointvel name="left_fingers_vel" joint="left_fingers"/>
    <jointvel name="left_wrist_yaw_vel" joint="left_wrist_yaw"/>
    <jointvel name="waist_pitch_vel" joint="waist_pitch"/>
    <jointvel name="head_pan_vel" joint="head_pan"/>
    <jointvel name="head_tilt_vel" joint="head_tilt"/>
    <jointvel name="head_roll_vel" joint="head_roll"/>

    <!-- FSR foot sensors: normal force on each pad -->
    <touch name="right_fsr_front_outer" site="right_fsr_front_outer"/>
    <touch name="right_fsr_front_inner" site="right_fsr_front_inner"/>
    <touch name="right_fsr_back_outer" site="right_fsr_back_outer"/>
    <touch name="right_fsr_back_inner" site="right_fsr_back_inner"/>
    <touch name="left_fsr_front_outer" site="left_fsr_front_outer"/>
    <touch name="left_fsr_front_inner" site="left_fsr_front_inner"/>
    <touch name="left_fsr_back_outer" site="left_fsr_back_outer"/>
    <touch name="left_fsr_back_inner" site="left_fsr_back_inner"/>
    <contact name="right_foot_contact" geom1="floor" body2="right_foot" data="found force torque pos" reduce="netforce" num="1"/>
    <contact name="left_foot_contact" geom1="floor" body2="left_foot" data="found force torque pos" reduce="netforce" num="1"/>

    <!-- Fall detection: floor contact of a non-foot body (data "found" = the number of matching contacts). -->
    <contact name="pelvis_floor_contact" geom1="floor" body2="pelvis" data="found" num="1"/>
    <contact name="upper_body_floor_contact" geom1="floor" subtree2="chest" data="found" num="1"/>
    <contact name="right_thigh_floor_contact" geom1="floor" body2="right_thigh" data="found" num="1"/>
    <contact name="right_shank_floor_contact" geom1="floor" body2="right_shank" data="found" num="1"/>
    <contact name="left_thigh_floor_contact" geom1="floor" body2="left_thigh" data="found" num="1"/>
    <contact name="left_shank_floor_contact" geom1="floor" body2="left_shank" data="found" num="1"/>
    <!-- Sole-site poses -->
    <framepos name="right_sole_pos" objtype="site" objname="right_sole"/>
    <framexaxis name="right_sole_xaxis" objtype="site" objname="right_sole"/>
    <framezaxis name="right_sole_zaxis" objtype="site" objname="right_sole"/>
    <framepos name="left_sole_pos" objtype="site" objname="left_sole"/>
    <framexaxis name="left_sole_xaxis" objtype="site" objname="left_sole"/>
    <framezaxis name="left_sole_zaxis" objtype="site" objname="left_sole"/>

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
