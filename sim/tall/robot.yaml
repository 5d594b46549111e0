# Robot description of the "tall" robot_idle humanoid: 66 cm, longer legs and arms than the
# default robot and a torso yaw joint (21 joints). Same schema as sim/default/robot.yaml.
name: tall
mjcf: humanoid.xml            # relative to this file
trunk_body: pelvis            # the rigid trunk (carries the IMU); its free joint is the floating base

joints:
  l_hip_yaw:        {servo: XM430-W350}
  l_hip_roll:       {servo: XM540-W270}
  l_hip_pitch:      {servo: XM540-W270}
  l_knee:           {servo: XM540-W270}
  l_ankle_pitch:    {servo: XM540-W270}
  l_ankle_roll:     {servo: XM430-W350}
  r_hip_yaw:        {servo: XM430-W350}
  r_hip_roll:       {servo: XM540-W270}
  r_hip_pitch:      {servo: XM540-W270}
  r_knee:           {servo: XM540-W270}
  r_ankle_pitch:    {servo: XM540-W270}
  r_ankle_roll:     {servo: XM430-W350}
  torso_yaw:        {servo: XM430-W350}
  l_shoulder_pitch: {servo: XL430-W250}
  l_shoulder_roll:  {servo: XL430-W250}
  l_elbow:          {servo: XL430-W250}
  r_shoulder_pitch: {servo: XL430-W250}
  r_shoulder_roll:  {servo: XL430-W250}
  r_elbow:          {servo: XL430-W250}
  head_pan:         {servo: XL430-W250}
  head_tilt:        {servo: XL430-W250}

effectors:
  left_foot:  {site: l_sole}
  right_foot: {site: r_sole}
  pelvis:     {site: pelvis_frame}
  left_hand:  {site: l_hand}
  right_hand: {site: r_hand}
  head:       {site: head_gaze}     # the site's +x axis is the line of sight

feet:
  left:  {site: l_sole, length_m: 0.13, width_m: 0.08}
  right: {site: r_sole, length_m: 0.13, width_m: 0.08}

imu:
  site: imu
  sensors: {quat: imu_quat, gyro: imu_gyro, acc: imu_acc}

stance_rad:
  l_hip_pitch: -0.3
  l_knee: 0.6
  l_ankle_pitch: -0.3
  r_hip_pitch: -0.3
  r_knee: 0.6
  r_ankle_pitch: -0.3
  l_shoulder_pitch: 0.05
  l_shoulder_roll: 0.12
  l_elbow: -0.35
  r_shoulder_pitch: 0.05
  r_shoulder_roll: -0.12
  r_elbow: -0.35
