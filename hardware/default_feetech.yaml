# Hardware file: the default robot on Feetech STS3215 servos (7.4 V version) at 1 Mbps on
# a Feetech URT-1 / Waveshare bus-servo adapter or any USB-TTL half-duplex adapter, powered
# from a 2S LiPo. See docs/bring-up.md.
robot: default

# The robot description names Dynamixel X servos; this build fits STS3215 on every joint.
# Declared here, the swap is checked (each joint's model below must be the substitute) and
# the IK's speed cap, the safety filter and the bring-up moves use the STS3215's 4.72 rad/s.
servo_substitutions:
  XL430-W250: STS3215
  XM430-W350: STS3215

bus:
  vendor: feetech             # STS is little-endian, SCS big-endian: taken from the servo model
  port: /dev/ttyACM0
  baud_bps: 1000000
  return_delay_us: 0          # written by `robot-idle setup`
  status_timeout_ms: 4.0      # silence allowed before/between replies: the SDKs' 2 x latency timer (1 ms) + 2 ms
  status_timeout_max_ms: 25.0 # ...rising to 1.5x the longest reply silence of the last 10 s, up to this
  retries: 1
  read_velocity: true
  watchdog_ms: 0              # STS servos have no bus watchdog

imu:
  kind: witmotion             # a WT901-class serial AHRS on its own USB-TTL adapter; `none` to go without
  port: /dev/ttyUSB1
  baud_bps: 115200
  mount_rpy_rad: [0.0, 0.0, 0.0]
  max_age_s: 0.1

joints:
  # id: servo bus id; direction: +1 when the servo's positive turn is the joint's positive
  # turn; offset_rad: servo angle at joint zero (written by `robot-idle calibrate`).
  l_hip_yaw:        {id:  1, model: STS3215, direction: 1, offset_rad: 0.0}
  l_hip_roll:       {id:  2, model: STS3215, direction: 1, offset_rad: 0.0}
  l_hip_pitch:      {id:  3, model: STS3215, direction: 1, offset_rad: 0.0}
  l_knee:           {id:  4, model: STS3215, direction: 1, offset_rad: 0.0}
  l_ankle_pitch:    {id:  5, model: STS3215, direction: 1, offset_rad: 0.0}
  l_ankle_roll:     {id:  6, model: STS3215, direction: 1, offset_rad: 0.0}
  r_hip_yaw:        {id:  7, model: STS3215, direction: 1, offset_rad: 0.0}
  r_hip_roll:       {id:  8, model: STS3215, direction: 1, offset_rad: 0.0}
  r_hip_pitch:      {id:  9, model: STS3215, direction: 1, offset_rad: 0.0}
  r_knee:           {id: 10, model: STS3215, direction: 1, offset_rad: 0.0}
  r_ankle_pitch:    {id: 11, model: STS3215, direction: 1, offset_rad: 0.0}
  r_ankle_roll:     {id: 12, model: STS3215, direction: 1, offset_rad: 0.0}
  l_shoulder_pitch: {id: 13, model: STS3215, direction: 1, offset_rad: 0.0}
  l_shoulder_roll:  {id: 14, model: STS3215, direction: 1, offset_rad: 0.0}
  l_elbow:          {id: 15, model: STS3215, direction: 1, offset_rad: 0.0}
  r_shoulder_pitch: {id: 16, model: STS3215, direction: 1, offset_rad: 0.0}
  r_shoulder_roll:  {id: 17, model: STS3215, direction: 1, offset_rad: 0.0}
  r_elbow:          {id: 18, model: STS3215, direction: 1, offset_rad: 0.0}
  head_pan:         {id: 19, model: STS3215, direction: 1, offset_rad: 0.0}
  head_tilt:        {id: 20, model: STS3215, direction: 1, offset_rad: 0.0}

startup:
  stance_move_s: 3.0          # minimum-jerk move from wherever the robot is to the stance
  max_speed_fraction: 0.25    # ...made longer if any joint would exceed 1/4 of its servo's speed

shutdown:
  # A deeper crouch than the stance: when torque goes off the robot sinks the last few cm
  # instead of falling from full height. Joints not named rest at their stance angle.
  rest_pose: {l_hip_pitch: -0.8, l_knee: 1.6, l_ankle_pitch: -0.8,
              r_hip_pitch: -0.8, r_knee: 1.6, r_ankle_pitch: -0.8}
  rest_move_s: 2.0
  torque_off: true

safety:
  max_temperature_c: 65       # STS3215 protects itself at 70
  derate_temperature_c: 55
  derate_torque_fraction: 0.6
  min_voltage_v: 6.4          # a 2S LiPo is empty at about 6.6 V
  max_voltage_v: 8.5
  voltage_trip_samples: 3
  max_missed_status_in_a_row: 5
  stop_on_error_bits: true

monitoring:
  rate_hz: 2.0                # temperature, voltage and error status of every servo, twice a second
