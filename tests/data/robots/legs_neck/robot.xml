<!-- A small robot with no arms: a box trunk on two 5-joint legs (no hip yaw) and a one-joint
     neck that turns a sensor head left and right. 0.33 m tall, about 1.4 kg, STS3215-class
     servos (1.9 N m) in the legs, a smaller one in the neck. Joint ranges in the MJCF;
     an IMU site with sensors; no sole, gaze or pelvis sites. -->
<mujoco model="legs_neck">
  <compiler angle="radian"/>
  <option timestep="0.002" integrator="implicitfast"/>
  <default>
    <geom contype="2" conaffinity="1" condim="3" friction="0.9 0.02 0.001" rgba="0.35 0.6 0.4 1"/>
    <joint damping="0.4" armature="0.01" frictionloss="0.02"/>
    <position kp="12" forcerange="-1.9 1.9"/>
  </default>
  <worldbody>
    <body name="body" pos="0 0 0.22">
      <freejoint/>
      <geom name="shell" type="box" size="0.045 0.055 0.045" pos="0 0 0.02" mass="0.55" rgba="0.85 0.85 0.8 1"/>
      <site name="imu_site" pos="0 0 0.03"/>
      <body name="neck" pos="0 0 0.07">
        <joint name="neck_yaw" axis="0 0 1" range="-1.3963 1.3963" damping="0.15" armature="0.003"/>
        <geom name="camera" type="box" size="0.025 0.04 0.018" pos="0.01 0 0.02" mass="0.06"/>
        <geom name="lens" type="cylinder" size="0.01 0.004" pos="0.037 0 0.02" zaxis="1 0 0" mass="0.005"
              rgba="0.05 0.05 0.05 1" contype="0" conaffinity="0"/>
      </body>
      <body name="hip_l" pos="0 0.035 -0.03">
        <joint name="hip_roll_l" axis="1 0 0" range="-0.4363 0.6981"/>
        <geom type="box" size="0.02 0.018 0.012" mass="0.05"/>
        <body name="thigh_l" pos="0 0 -0.015">
          <joint name="hip_pitch_l" axis="0 1 0" range="-1.7453 0.6109"/>
          <geom type="capsule" fromto="0 0 0 0 0 -0.075" size="0.016" mass="0.1"/>
          <body name="shin_l" pos="0 0 -0.085">
            <joint name="knee_l" axis="0 1 0" range="0.0000 2.2689"/>
            <geom type="capsule" fromto="0 0 0 0 0 -0.075" size="0.014" mass="0.07"/>
            <body name="ankle_l" pos="0 0 -0.085">
              <joint name="ankle_pitch_l" axis="0 1 0" range="-1.0472 1.0472"/>
              <geom type="box" size="0.013 0.013 0.01" mass="0.03"/>
              <body name="foot_l" pos="0 0 -0.01">
                <joint name="ankle_roll_l" axis="1 0 0" range="-0.5236 0.5236"/>
                <geom name="sole_l" type="box" size="0.045 0.028 0.005" pos="0.01 0.004 -0.012" mass="0.05"
                      friction="1.0 0.02 0.001" rgba="0.2 0.2 0.2 1"/>
              </body>
            </body>
          </body>
        </body>
      </body>
      <body name="hip_r" pos="0 -0.035 -0.03">
        <joint name="hip_roll_r" axis="1 0 0" range="-0.6981 0.4363"/>
        <geom type="box" size="0.02 0.018 0.012" mass="0.05"/>
        <body name="thigh_r" pos="0 0 -0.015">
          <joint name="hip_pitch_r" axis="0 1 0" range="-1.7453 0.6109"/>
          <geom type="capsule" fromto="0 0 0 0 0 -0.075" size="0.016" mass="0.1"/>
          <body name="shin_r" pos="0 0 -0.085">
            <joint name="knee_r" axis="0 1 0" range="0.0000 2.2689"/>
            <geom type="capsule" fromto="0 0 0 0 0 -0.075" size="0.014" mass="0.07"/>
            <body name="ankle_r" pos="0 0 -0.085">
              <joint name="ankle_pitch_r" axis="0 1 0" range="-1.0472 1.0472"/>
              <geom type="box" size="0.013 0.013 0.01" mass="0.03"/>
              <body name="foot_r" pos="0 0 -0.01">
                <joint name="ankle_roll_r" axis="1 0 0" range="-0.5236 0.5236"/>
                <geom name="sole_r" type="box" size="0.045 0.028 0.005" pos="0.01 -0.004 -0.012" mass="0.05"
                      friction="1.0 0.02 0.001" rgba="0.2 0.2 0.2 1"/>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
  <actuator>
    <position name="hip_roll_l" joint="hip_roll_l" ctrlrange="-0.4363 0.6981"/>
    <position name="hip_pitch_l" joint="hip_pitch_l" ctrlrange="-1.7453 0.6109"/>
    <position name="knee_l" joint="knee_l" ctrlrange="0.0000 2.2689"/>
    <position name="ankle_pitch_l" joint="ankle_pitch_l" ctrlrange="-1.0472 1.0472"/>
    <position name="ankle_roll_l" joint="ankle_roll_l" ctrlrange="-0.5236 0.5236"/>
    <position name="hip_roll_r" joint="hip_roll_r" ctrlrange="-0.6981 0.4363"/>
    <position name="hip_pitch_r" joint="hip_pitch_r" ctrlrange="-1.7453 0.6109"/>
    <position name="knee_r" joint="knee_r" ctrlrange="0.0000 2.2689"/>
    <position name="ankle_pitch_r" joint="ankle_pitch_r" ctrlrange="-1.0472 1.0472"/>
    <position name="ankle_roll_r" joint="ankle_roll_r" ctrlrange="-0.5236 0.5236"/>
    <position name="neck_yaw" joint="neck_yaw" kp="3" forcerange="-0.5 0.5" ctrlrange="-1.3963 1.3963"/>
  </actuator>
  <sensor>
    <framequat name="body_quat" objtype="site" objname="imu_site"/>
    <gyro name="body_gyro" site="imu_site"/>
    <accelerometer name="body_acc" site="imu_site"/>
  </sensor>
</mujoco>
