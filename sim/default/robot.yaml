# Robot description of the default robot_idle humanoid. Every robot the stack runs is an
# MJCF plus a file like this one; nothing in code names a particular robot.
name: default
mjcf: humanoid.xml            # relative to this file
trunk_body: pelvis            # the rigid trunk (carries the IMU); its free joint is the floating base

# Joint order here is the order of every joint array in the stack (and on the bus).
# servo names a model of the servo catalogue (robot_idle/servos/models.yaml), whose speed,
# encoder and stall torque the stack uses; the MJCF actuator must agree with it (forcerange =
# stall torque; `robot-idle check` compares them). A hardware file may fit another model
# (its servo_substitutions key). actuator defaults to the joint's name; limits_rad defaults
# to the MJCF range (and must lie inside it).
joints:
  l_hip_yaw:        {servo: XL430-W250}
  l_hip_roll:       {servo: XM430-W350}
  l_hip_pitch:      {servo: XM430-W350}
  l_knee:           {servo: XM430-W350}
  l_ankle_pitch:    {servo: XM430-W350}
  l_ankle_roll:     {servo: XM430-W350}
  r_hip_yaw:        {servo: XL430-W250}
  r_hip_roll:       {servo: XM430-W350}
  r_hip_pitch:      {servo: XM430-W350}
  r_knee:           {servo: XM430-W350}
  r_ankle_pitch:    {servo: XM430-W350}
  r_ankle_roll:     {servo: XM430-W350}
  l_shoulder_pitch: {servo: XL430-W250}
  l_shoulder_roll:  {servo: XL430-W250}
  l_elbow:          {servo: XL430-W250}
  r_shoulder_pitch: {servo: XL430-W250}
  r_shoulder_roll:  {servo: XL430-W250}
  r_elbow:          {servo: XL430-W250}
  head_pan:         {servo: XL430-W250}
  head_tilt:        {servo: XL430-W250}

# The five end-effector frames of the whole-body IK (sites, or bodies).
effectors:
  left_foot:  {site: l_sole}
  right_foot: {site: r_sole}
  pelvis:     {site: pelvis_frame}
  left_hand:  {site: l_hand}
  right_hand: {site: r_hand}
  head:       {site: head_gaze}     # the site's +x axis is the line of sight

feet:
  left:  {site: l_sole, length_m: 0.10, width_m: 0.064}
  right: {site: r_sole, length_m: 0.10, width_m: 0.064}

imu:
  site: imu
  sensors: {quat: imu_quat, gyro: imu_gyro, acc: imu_acc}

# Nominal stance: a slight crouch keeps the knees off their limit and leaves room to balance.
stance_rad:
  l_hip_pitch: -0.35
  l_knee: 0.70
  l_ankle_pitch: -0.35
  r_hip_pitch: -0.35
  r_knee: 0.70
  r_ankle_pitch: -0.35
  l_shoulder_pitch: 0.05
  l_shoulder_roll: 0.12
  l_elbow: -0.35
  r_shoulder_pitch: 0.05
  r_shoulder_roll: -0.12
  r_elbow: -0.35
