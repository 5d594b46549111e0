<!-- A humanoid whose knee servos drive the knees through a 2:1 gear (the servo turns twice
     per knee turn: actuator gear="2", ctrlrange in servo radians), a differential waist (two
     servos on fixed tendons: waist_a = pitch + yaw, waist_b = pitch - yaw), elbows and a neck
     tilt driven through linkages (each servo turns a horn joint of its own, tied to the joint
     by a linear joint equality: elbow servo = 1.5 x elbow, neck tilt = 0.05 + 0.5 x its
     servo), and a passive sprung flag on its back that no servo drives. 0.50 m tall, about
     2.4 kg, no floor, no keyframe. -->
<mujoco model="geared">
  <compiler angle="radian"/>
  <option timestep="0.002" integrator="implicitfast"/>
  <default>
    <geom contype="2" conaffinity="1" condim="3" friction="0.9 0.02 0.001" rgba="0.6 0.62 0.7 1"/>
    <default class="leg">
      <joint damping="1.0" armature="0.04" frictionloss="0.03"/>
      <position kp="20" forcerange="-4.1 4.1"/>
    </default>
    <default class="upper">
      <joint damping="0.6" armature="0.015" frictionloss="0.03"/>
      <position kp="8" forcerange="-1.4 1.4"/>
    </default>
    <!-- A joint a linkage moves: the servo's gearbox is on the horn joint. -->
    <default class="linked">
      <joint damping="0.05" armature="0.001"/>
    </default>
    <default class="horn">
      <geom type="cylinder" size="0.008 0.004" contype="0" conaffinity="0" mass="0.005" rgba="0.1 0.1 0.1 1"/>
    </default>
  </default>
  <worldbody>
    <body name="hips" pos="0 0 0.3">
      <freejoint name="floating_base"/>
      <geom name="hip_block" type="box" size="0.035 0.055 0.02" mass="0.3"/>
      <site name="imu" pos="0 0 0.01"/>
      <body name="torso" pos="0 0 0.03">
        <joint name="waist_pitch" class="upper" axis="0 1 0" range="-0.3 0.3"/>
        <joint name="waist_yaw" class="upper" axis="0 0 1" range="-0.8 0.8"/>
        <geom name="torso" type="box" size="0.035 0.06 0.07" pos="0 0 0.075" mass="0.7" rgba="0.3 0.5 0.7 1"/>
        <body name="neck" pos="0 0 0.15">
          <joint name="neck_pan" class="upper" axis="0 0 1" range="-1.3 1.3"/>
          <geom type="cylinder" size="0.012 0.01" pos="0 0 0.01" mass="0.04"/>
          <body name="neck_horn" pos="-0.015 0 0.012">
            <joint name="neck_tilt_servo" class="upper" axis="0 1 0" range="-1.2 1.8"/>
            <geom class="horn" euler="1.5708 0 0"/>
          </body>
          <body name="head" pos="0 0 0.025">
            <joint name="neck_tilt" class="linked" axis="0 1 0" range="-0.5 0.9"/>
            <geom name="head" type="box" size="0.03 0.035 0.03" pos="0.005 0 0.03" mass="0.12"/>
          </body>
        </body>
        <body name="flag" pos="-0.04 0 0.12">
          <joint name="flag_hinge" axis="0 1 0" range="-0.6 0.6" stiffness="0.4" damping="0.02"/>
          <geom type="capsule" fromto="0 0 0 -0.01 0 0.06" size="0.004" mass="0.01" rgba="0.9 0.8 0.1 1"/>
        </body>
        <body name="arm_l" pos="0 0.075 0.13">
          <joint name="shoulder_l" class="upper" axis="0 1 0" range="-2.8 1.0"/>
          <geom type="capsule" fromto="0 0 0 0 0 -0.08" size="0.013" mass="0.09"/>
          <body name="elbow_horn_l" pos="0 0 -0.03">
            <joint name="elbow_servo_l" class="upper" axis="0 1 0" range="-3.1 0.1"/>
            <geom class="horn" euler="1.5708 0 0"/>
          </body>
          <body name="forearm_l" pos="0 0 -0.09">
            <joint name="elbow_l" class="linked" axis="0 1 0" range="-2.0 0.0"/>
            <geom type="capsule" fromto="0 0 0 0 0 -0.08" size="0.011" mass="0.06"/>
          </body>
        </body>
        <body name="arm_r" pos="0 -0.075 0.13">
          <joint name="shoulder_r" class="upper" axis="0 1 0" range="-2.8 1.0"/>
          <geom type="capsule" fromto="0 0 0 0 0 -0.08" size="0.013" mass="0.09"/>
          <body name="elbow_horn_r" pos="0 0 -0.03">
            <joint name="elbow_servo_r" class="upper" axis="0 1 0" range="-3.1 0.1"/>
            <geom class="horn" euler="1.5708 0 0"/>
          </body>
          <body name="forearm_r" pos="0 0 -0.09">
            <joint name="elbow_r" class="linked" axis="0 1 0" range="-2.0 0.0"/>
            <geom type="capsule" fromto="0 0 0 0 0 -0.08" size="0.011" mass="0.06"/>
          </body>
        </body>
      </body>
      <body name="pelvis_l" pos="0 0.04 -0.025">
        <joint name="hip_yaw_l" class="upper" axis="0 0 1" range="-0.7 0.7"/>
        <geom type="box" size="0.016 0.016 0.01" mass="0.05"/>
        <body name="hip_l" pos="0 0 -0.025">
          <joint name="hip_roll_l" class="leg" axis="1 0 0" range="-0.35 0.7"/>
          <geom type="box" size="0.016 0.016 0.016" mass="0.08"/>
          <body name="thigh_l">
            <joint name="hip_pitch_l" class="leg" axis="0 1 0" range="-1.6 0.6"/>
            <geom type="box" size="0.016 0.02 0.045" pos="0 0 -0.05" mass="0.13"/>
            <body name="shin_l" pos="0 0 -0.1">
              <joint name="knee_l" class="leg" axis="0 1 0" range="0 2.2"/>
              <geom type="box" size="0.014 0.018 0.045" pos="0 0 -0.05" mass="0.08"/>
              <body name="ankle_l" pos="0 0 -0.1">
                <joint name="ankle_pitch_l" class="leg" axis="0 1 0" range="-1.0 1.0"/>
                <geom type="box" size="0.015 0.015 0.01" mass="0.05"/>
                <body name="foot_l">
                  <joint name="ankle_roll_l" class="leg" axis="1 0 0" range="-0.5 0.5"/>
                  <geom name="foot_l" type="box" size="0.05 0.03 0.005" pos="0.01 0.003 -0.022" mass="0.07"
                        friction="1.0 0.02 0.001" rgba="0.2 0.2 0.22 1"/>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
      <body name="pelvis_r" pos="0 -0.04 -0.025">
        <joint name="hip_yaw_r" class="upper" axis="0 0 1" range="-0.7 0.7"/>
        <geom type="box" size="0.016 0.016 0.01" mass="0.05"/>
        <body name="hip_r" pos="0 0 -0.025">
          <joint name="hip_roll_r" class="leg" axis="1 0 0" range="-0.7 0.35"/>
          <geom type="box" size="0.016 0.016 0.016" mass="0.08"/>
          <body name="thigh_r">
            <joint name="hip_pitch_r" class="leg" axis="0 1 0" range="-1.6 0.6"/>
            <geom type="box" size="0.016 0.02 0.045" pos="0 0 -0.05" mass="0.13"/>
            <body name="shin_r" pos="0 0 -0.1">
              <joint name="knee_r" class="leg" axis="0 1 0" range="0 2.2"/>
              <geom type="box" size="0.014 0.018 0.045" pos="0 0 -0.05" mass="0.08"/>
              <body name="ankle_r" pos="0 0 -0.1">
                <joint name="ankle_pitch_r" class="leg" axis="0 1 0" range="-1.0 1.0"/>
                <geom type="box" size="0.015 0.015 0.01" mass="0.05"/>
                <body name="foot_r">
                  <joint name="ankle_roll_r" class="leg" axis="1 0 0" range="-0.5 0.5"/>
                  <geom name="foot_r" type="box" size="0.05 0.03 0.005" pos="0.01 -0.003 -0.022" mass="0.07"
                        friction="1.0 0.02 0.001" rgba="0.2 0.2 0.22 1"/>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
  <tendon>
    <fixed name="waist_a"><joint joint="waist_pitch" coef="1"/><joint joint="waist_yaw" coef="1"/></fixed>
    <fixed name="waist_b"><joint joint="waist_pitch" coef="1"/><joint joint="waist_yaw" coef="-1"/></fixed>
  </tendon>
  <equality>
    <!-- joint1 = c0 + c1 * joint2: written either way round, as CAD exports do. -->
    <joint name="elbow_link_l" joint1="elbow_servo_l" joint2="elbow_l" polycoef="0 1.5 0 0 0"/>
    <joint name="elbow_link_r" joint1="elbow_servo_r" joint2="elbow_r" polycoef="0 1.5 0 0 0"/>
    <joint name="neck_link" joint1="neck_tilt" joint2="neck_tilt_servo" polycoef="0.05 0.5 0 0 0"/>
  </equality>
  <actuator>
    <position name="hip_yaw_l" joint="hip_yaw_l" class="upper" ctrlrange="-0.7 0.7"/>
    <position name="hip_roll_l" joint="hip_roll_l" class="leg" ctrlrange="-0.35 0.7"/>
    <position name="hip_pitch_l" joint="hip_pitch_l" class="leg" ctrlrange="-1.6 0.6"/>
    <position name="knee_l" joint="knee_l" class="leg" gear="2" kp="5" ctrlrange="0 4.4"/>
    <position name="ankle_pitch_l" joint="ankle_pitch_l" class="leg" ctrlrange="-1.0 1.0"/>
    <position name="ankle_roll_l" joint="ankle_roll_l" class="leg" ctrlrange="-0.5 0.5"/>
    <position name="hip_yaw_r" joint="hip_yaw_r" class="upper" ctrlrange="-0.7 0.7"/>
    <position name="hip_roll_r" joint="hip_roll_r" class="leg" ctrlrange="-0.7 0.35"/>
    <position name="hip_pitch_r" joint="hip_pitch_r" class="leg" ctrlrange="-1.6 0.6"/>
    <position name="knee_r" joint="knee_r" class="leg" gear="2" kp="5" ctrlrange="0 4.4"/>
    <position name="ankle_pitch_r" joint="ankle_pitch_r" class="leg" ctrlrange="-1.0 1.0"/>
    <position name="ankle_roll_r" joint="ankle_roll_r" class="leg" ctrlrange="-0.5 0.5"/>
    <position name="waist_a" tendon="waist_a" class="upper" ctrlrange="-1.2 1.2"/>
    <position name="waist_b" tendon="waist_b" class="upper" ctrlrange="-1.2 1.2"/>
    <position name="shoulder_l" joint="shoulder_l" class="upper" ctrlrange="-2.8 1.0"/>
    <position name="elbow_l" joint="elbow_servo_l" class="upper" ctrlrange="-3.0 0.0"/>
    <position name="shoulder_r" joint="shoulder_r" class="upper" ctrlrange="-2.8 1.0"/>
    <position name="elbow_r" joint="elbow_servo_r" class="upper" ctrlrange="-3.0 0.0"/>
    <position name="neck_pan" joint="neck_pan" class="upper" ctrlrange="-1.3 1.3"/>
    <position name="neck_tilt" joint="neck_tilt_servo" class="upper" ctrlrange="-1.1 1.5"/>
  </actuator>
</mujoco>
