# Hardware file: the default robot on Dynamixel X servos (XM430-W350 in the legs,
# XL430-W250 in hips' yaw, arms and head), Protocol 2.0 at 1 Mbps on a U2D2 or any
# FTDI-based USB-TTL adapter, powered at 12 V. See docs/bring-up.md.
robot: default

bus:
  vendor: dynamixel
  protocol: 2.0
  port: /dev/ttyUSB0          # better: /dev/serial/by-id/usb-FTDI_... (stable across replugs)
  baud_bps: 1000000
  return_delay_us: 0          # written by `robot-idle setup`; the factory 500 us costs 10 ms a tick
  status_timeout_ms: 4.0      # silence allowed before/between replies: the SDKs' 2 x latency timer (1 ms) + 2 ms
  status_timeout_max_ms: 25.0 # ...rising to 1.5x the longest reply silence of the last 10 s, up to this
  retries: 1
  fast_sync_read: auto        # one status frame for all servos where the firmware has it
  read_velocity: true
  watchdog_ms: 100            # servos stop if the host goes quiet for 100 ms

imu:
  kind: witmotion             # a WT901-class serial AHRS on its own USB-TTL adapter; `none` to go without
  port: /dev/ttyUSB1
  baud_bps: 115200
  mount_rpy_rad: [0.0, 0.0, 0.0]
  max_age_s: 0.1

joints:
  # id: servo bus id; direction: +1 when the servo's positive turn is the joint's positive
  # turn; offset_rad: servo angle at joint zero (written by `robot-idle calibrate`).
  l_hip_yaw:        {id:  1, model: XL430-W250, direction: 1, offset_rad: 0.0}
  l_hip_roll:       {id:  2, model: XM430-W350, direction: 1, offset_rad: 0.0}
  l_hip_pitch:      {id:  3, model: XM430-W350, direction: 1, offset_rad: 0.0}
  l_knee:           {id:  4, model: XM430-W350, direction: 1, offset_rad: 0.0}
  l_ankle_pitch:    {id:  5, model: XM430-W350, direction: 1, offset_rad: 0.0}
  l_ankle_roll:     {id:  6, model: XM430-W350, direction: 1, offset_rad: 0.0}
  r_hip_yaw:        {id:  7, model: XL430-W250, direction: 1, offset_rad: 0.0}
  r_hip_roll:       {id:  8, model: XM430-W350, direction: 1, offset_rad: 0.0}
  r_hip_pitch:      {id:  9, model: XM430-W350, direction: 1, offset_rad: 0.0}
  r_knee:           {id: 10, model: XM430-W350, direction: 1, offset_rad: 0.0}
  r_ankle_pitch:    {id: 11, model: XM430-W350, direction: 1, offset_rad: 0.0}
  r_ankle_roll:     {id: 12, model: XM430-W350, direction: 1, offset_rad: 0.0}
  l_shoulder_pitch: {id: 13, model: XL430-W250, direction: 1, offset_rad: 0.0}
  l_shoulder_roll:  {id: 14, model: XL430-W250, direction: 1, offset_rad: 0.0}
  l_elbow:          {id: 15, model: XL430-W250, direction: 1, offset_rad: 0.0}
  r_shoulder_pitch: {id: 16, model: XL430-W250, direction: 1, offset_rad: 0.0}
  r_shoulder_roll:  {id: 17, model: XL430-W250, direction: 1, offset_rad: 0.0}
  r_elbow:          {id: 18, model: XL430-W250, direction: 1, offset_rad: 0.0}
  head_pan:         {id: 19, model: XL430-W250, direction: 1, offset_rad: 0.0}
  head_tilt:        {id: 20, model: XL430-W250, direction: 1, offset_rad: 0.0}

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
  max_temperature_c: 70       # safe stop above this (the servo itself shuts down at 72-80)
  derate_temperature_c: 60    # above this the servo's output is limited to derate_torque_fraction
  derate_torque_fraction: 0.6
  min_voltage_v: 10.0         # XM430 needs 10 V; a 3S LiPo is empty at about 10.5 V
  max_voltage_v: 12.8
  voltage_trip_samples: 3     # a dip under load is not a flat battery: 3 low samples in a row
  max_missed_status_in_a_row: 5
  stop_on_error_bits: true

monitoring:
  rate_hz: 2.0                # temperature, voltage and error status of every servo, twice a second
