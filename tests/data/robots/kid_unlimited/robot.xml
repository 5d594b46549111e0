<!-- A kid-size servo humanoid as a URDF conversion leaves it: no sites, no sensors, joints
     without ranges (the actuators' ctrlrange holds the limits, the neck has none at all),
     mirrored pitch axes on the right side, feet whose body frames are turned 90 degrees.
     0.55 m tall standing straight, about 3 kg, 20 position servos of the 2.5 N m class. -->
<mujoco model="kid_unlimited">
  <compiler angle="radian"/>
  <option timestep="0.002" integrator="implicitfast"/>
  <default>
    <geom contype="2" conaffinity="1" condim="3" friction="0.9 0.02 0.001" rgba="0.8 0.55 0.25 1"/>
    <joint damping="0.5" armature="0.012" frictionloss="0.02" limited="false"/>
    <position kp="14" forcerange="-2.5 2.5"/>
    <default class="small">
      <joint damping="0.25" armature="0.006"/>
      <position kp="6" forcerange="-1.5 1.5"/>
    </default>
  </default>
  <worldbody>
    <body name="base_link" pos="0 0 0.34">
      <freejoint/>
      <geom name="hips" type="box" pos="0 0 0" size="0.04 0.07 0.02" mass="0.35"/>
      <geom name="chest" type="box" pos="0 0 0.1" size="0.045 0.075 0.08" mass="0.85" rgba="0.2 0.3 0.35 1"/>
      <body name="neck_link" pos="0 0 0.19">
        <joint name="HeadYaw" axis="0 0 1" class="small"/>
        <geom type="cylinder" size="0.015 0.012" pos="0 0 0.01" mass="0.04"/>
        <body name="head_link" pos="0 0 0.03">
          <joint name="HeadPitch" axis="0 1 0" class="small"/>
          <geom name="skull" type="sphere" size="0.05" pos="0.005 0 0.045" mass="0.22"/>
          <geom name="visor" type="box" size="0.008 0.035 0.012" pos="0.05 0 0.05" mass="0.01" rgba="0.1 0.1 0.1 1"/>
        </body>
      </body>
      <body name="LShoulder" pos="0 0.095 0.15">
        <joint name="LShoulderPitch" axis="0 1 0" class="small"/>
        <geom type="box" size="0.015 0.015 0.015" mass="0.05"/>
        <body name="LUpperArm" pos="0 0.02 0">
          <joint name="LShoulderRoll" axis="1 0 0" class="small"/>
          <geom type="capsule" fromto="0 0 0 0 0 -0.09" size="0.015" mass="0.09"/>
          <body name="LLowerArm" pos="0 0 -0.1">
            <joint name="LElbow" axis="0 1 0" class="small"/>
            <geom type="capsule" fromto="0 0 0 0 0 -0.09" size="0.013" mass="0.07"/>
            <geom name="LFist" type="sphere" size="0.018" pos="0 0 -0.1" mass="0.02"/>
          </body>
        </body>
      </body>
      <body name="RShoulder" pos="0 -0.095 0.15">
        <joint name="RShoulderPitch" axis="0 -1 0" class="small"/>
        <geom type="box" size="0.015 0.015 0.015" mass="0.05"/>
        <body name="RUpperArm" pos="0 -0.02 0">
          <joint name="RShoulderRoll" axis="1 0 0" class="small"/>
          <geom type="capsule" fromto="0 0 0 0 0 -0.09" size="0.015" mass="0.09"/>
          <body name="RLowerArm" pos="0 0 -0.1">
            <joint name="RElbow" axis="0 -1 0" class="small"/>
            <geom type="capsule" fromto="0 0 0 0 0 -0.09" size="0.013" mass="0.07"/>
            <geom name="RFist" type="sphere" size="0.018" pos="0 0 -0.1" mass="0.02"/>
          </body>
        </body>
      </body>
      <body name="LHip" pos="0 0.05 -0.03">
        <joint name="LHipYaw" axis="0 0 1"/>
        <geom type="box" size="0.02 0.02 0.01" mass="0.06"/>
        <body name="LHipRollLink" pos="0 0 -0.03">
          <joint name="LHipRoll" axis="1 0 0"/>
          <geom type="box" size="0.018 0.018 0.018" mass="0.08"/>
          <body name="LThigh" pos="0 0 0">
            <joint name="LHipPitch" axis="0 1 0"/>
            <geom type="box" size="0.02 0.022 0.06" pos="0 0 -0.06" mass="0.18"/>
            <body name="LShin" pos="0 0 -0.12">
              <joint name="LKnee" axis="0 1 0"/>
              <geom type="box" size="0.018 0.02 0.055" pos="0 0 -0.06" mass="0.14"/>
              <body name="LAnkle" pos="0 0 -0.12">
                <joint name="LAnklePitch" axis="0 1 0"/>
                <geom type="box" size="0.015 0.015 0.012" mass="0.05"/>
                <body name="LFoot" pos="0 0 0" quat="0.7071068 0 0 0.7071068">
                  <joint name="LAnkleRoll" axis="0 -1 0"/>
                  <!-- In this body's frame x points left and y backward: the sole is 0.13 long in -y. -->
                  <geom name="LSole" type="box" size="0.038 0.065 0.006" pos="0.005 -0.012 -0.028" mass="0.09"
                        friction="1.0 0.02 0.001" rgba="0.15 0.15 0.15 1"/>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
      <body name="RHip" pos="0 -0.05 -0.03">
        <joint name="RHipYaw" axis="0 0 1"/>
        <geom type="box" size="0.02 0.02 0.01" mass="0.06"/>
        <body name="RHipRollLink" pos="0 0 -0.03">
          <joint name="RHipRoll" axis="1 0 0"/>
          <geom type="box" size="0.018 0.018 0.018" mass="0.08"/>
          <body name="RThigh" pos="0 0 0">
            <joint name="RHipPitch" axis="0 -1 0"/>
            <geom type="box" size="0.02 0.022 0.06" pos="0 0 -0.06" mass="0.18"/>
            <body name="RShin" pos="0 0 -0.12">
              <joint name="RKnee" axis="0 -1 0"/>
              <geom type="box" size="0.018 0.02 0.055" pos="0 0 -0.06" mass="0.14"/>
              <body name="RAnkle" pos="0 0 -0.12">
                <joint name="RAnklePitch" axis="0 -1 0"/>
                <geom type="box" size="0.015 0.015 0.012" mass="0.05"/>
                <body name="RFoot" pos="0 0 0" quat="0.7071068 0 0 0.7071068">
                  <joint name="RAnkleRoll" axis="0 -1 0"/>
                  <geom name="RSole" type="box" size="0.038 0.065 0.006" pos="-0.005 -0.012 -0.028" mass="0.09"
                        friction="1.0 0.02 0.001" rgba="0.15 0.15 0.15 1"/>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
  <actuator>
    <position name="LHipYaw" joint="LHipYaw" ctrlrange="-0.9 0.9"/>
    <position name="LHipRoll" joint="LHipRoll" ctrlrange="-0.5 0.8"/>
    <position name="LHipPitch" joint="LHipPitch" ctrlrange="-1.8 0.8"/>
    <position name="LKnee" joint="LKnee" ctrlrange="-0.05 2.3"/>
    <position name="LAnklePitch" joint="LAnklePitch" ctrlrange="-1.1 1.1"/>
    <position name="LAnkleRoll" joint="LAnkleRoll" ctrlrange="-0.6 0.6"/>
    <position name="RHipYaw" joint="RHipYaw" ctrlrange="-0.9 0.9"/>
    <position name="RHipRoll" joint="RHipRoll" ctrlrange="-0.8 0.5"/>
    <position name="RHipPitch" joint="RHipPitch" ctrlrange="-0.8 1.8"/>
    <position name="RKnee" joint="RKnee" ctrlrange="-2.3 0.05"/>
    <position name="RAnklePitch" joint="RAnklePitch" ctrlrange="-1.1 1.1"/>
    <position name="RAnkleRoll" joint="RAnkleRoll" ctrlrange="-0.6 0.6"/>
    <position name="LShoulderPitch" joint="LShoulderPitch" class="small" ctrlrange="-3.0 1.5"/>
    <position name="LShoulderRoll" joint="LShoulderRoll" class="small" ctrlrange="-0.2 1.6"/>
    <position name="LElbow" joint="LElbow" class="small" ctrlrange="-2.2 0.1"/>
    <position name="RShoulderPitch" joint="RShoulderPitch" class="small" ctrlrange="-1.5 3.0"/>
    <position name="RShoulderRoll" joint="RShoulderRoll" class="small" ctrlrange="-1.6 0.2"/>
    <position name="RElbow" joint="RElbow" class="small" ctrlrange="-0.1 2.2"/>
    <position name="HeadYaw" joint="HeadYaw" class="small"/>
    <position name="HeadPitch" joint="HeadPitch" class="small"/>
  </actuator>
</mujoco>
