# Servo catalogue: what the stack knows about each servo model, as data.
#
# A control table lists registers by canonical name (the same name on every vendor, so the
# stack asks for "goal_position" whatever the servo): [address, size_bytes, area, access,
# default, encoding]. area: eeprom | ram. access: r | rw. encoding of multi-byte values:
# unsigned | twos (two's complement) | sign_bit10 | sign_bit11 | sign_bit15 (sign-magnitude,
# the sign in that bit). Defaults are the factory values; "model_number" defaults are set
# from the model below. Byte order follows the protocol (little-endian except Feetech SCS).
#
# Sources: ROBOTIS e-Manual control tables (X series Protocol 2.0, AX-12A and MX-28
# Protocol 1.0), Feetech SMS/STS and SCSCL memory tables (feetech-servo-sdk, lerobot's
# tables used as a cross-check). Values differing per model are set in each model's
# `defaults`.
#
# A model's actuator figures are the one place the stack learns a servo's physics: the IK's
# speed cap, the safety filter's per-tick travel, bring-up moves and the simulator's encoder
# read no_load_speed_rad_s and the encoder (resolution_ticks over span_deg) of the servo on
# each joint, and `robot-idle check` compares an MJCF's actuators with stall_torque_nm
# (forcerange) and position_stiffness_nm_per_rad (a position actuator's kp). The stiffness is
# the shaft's N m/rad holding a position at the factory P gain, as the shipped MJCFs' MuJoCo
# identifications give it; it is optional (no stiffness, no kp check).

tables:
  x_series:        # XL330 / XL430 / XM430 / XM540, Protocol 2.0
    model_number:          [0,   2, eeprom, r,  0,    unsigned]
    model_information:     [2,   4, eeprom, r,  0,    unsigned]
    firmware_version:      [6,   1, eeprom, r,  48,   unsigned]
    id:                    [7,   1, eeprom, rw, 1,    unsigned]
    baud_rate:             [8,   1, eeprom, rw, 1,    unsigned]
    return_delay_time:     [9,   1, eeprom, rw, 250,  unsigned]
    drive_mode:            [10,  1, eeprom, rw, 0,    unsigned]
    operating_mode:        [11,  1, eeprom, rw, 3,    unsigned]
    secondary_id:          [12,  1, eeprom, rw, 255,  unsigned]
    protocol_type:         [13,  1, eeprom, rw, 2,    unsigned]
    homing_offset:         [20,  4, eeprom, rw, 0,    twos]
    moving_threshold:      [24,  4, eeprom, rw, 10,   unsigned]
    temperature_limit:     [31,  1, eeprom, rw, 72,   unsigned]
    max_voltage_limit:     [32,  2, eeprom, rw, 140,  unsigned]
    min_voltage_limit:     [34,  2, eeprom, rw, 60,   unsigned]
    pwm_limit:             [36,  2, eeprom, rw, 885,  unsigned]
    velocity_limit:        [44,  4, eeprom, rw, 265,  unsigned]
    max_position_limit:    [48,  4, eeprom, rw, 4095, unsigned]
    min_position_limit:    [52,  4, eeprom, rw, 0,    unsigned]
    startup_configuration: [60,  1, eeprom, rw, 0,    unsigned]
    shutdown:              [63,  1, eeprom, rw, 52,   unsigned]
    torque_enable:         [64,  1, ram,    rw, 0,    unsigned]
    led:                   [65,  1, ram,    rw, 0,    unsigned]
    status_return_level:   [68,  1, ram,    rw, 2,    unsigned]
    registered_instruction: [69, 1, ram,    r,  0,    unsigned]
    hardware_error_status: [70,  1, ram,    r,  0,    unsigned]
    velocity_i_gain:       [76,  2, ram,    rw, 1000, unsigned]
    velocity_p_gain:       [78,  2, ram,    rw, 100,  unsigned]
    position_d_gain:       [80,  2, ram,    rw, 4000, unsigned]
    position_i_gain:       [82,  2, ram,    rw, 0,    unsigned]
    position_p_gain:       [84,  2, ram,    rw, 640,  unsigned]
    feedforward_2nd_gain:  [88,  2, ram,    rw, 0,    unsigned]
    feedforward_1st_gain:  [90,  2, ram,    rw, 0,    unsigned]
    bus_watchdog:          [98,  1, ram,    rw, 0,    unsigned]
    goal_pwm:              [100, 2, ram,    rw, 885,  twos]
    goal_velocity:         [104, 4, ram,    rw, 0,    twos]
    profile_acceleration:  [108, 4, ram,    rw, 0,    unsigned]
    profile_velocity:      [112, 4, ram,    rw, 0,    unsigned]
    goal_position:         [116, 4, ram,    rw, 2048, twos]
    realtime_tick:         [120, 2, ram,    r,  0,    unsigned]
    moving:                [122, 1, ram,    r,  0,    unsigned]
    moving_status:         [123, 1, ram,    r,  0,    unsigned]
    present_pwm:           [124, 2, ram,    r,  0,    twos]
    present_velocity:      [128, 4, ram,    r,  0,    twos]
    present_position:      [132, 4, ram,    r,  2048, twos]
    velocity_trajectory:   [136, 4, ram,    r,  0,    twos]
    position_trajectory:   [140, 4, ram,    r,  2048, twos]
    present_input_voltage: [144, 2, ram,    r,  0,    unsigned]
    present_temperature:   [146, 1, ram,    r,  0,    unsigned]

  ax_series:       # AX-12A, Protocol 1.0
    model_number:          [0,  2, eeprom, r,  0,    unsigned]
    firmware_version:      [2,  1, eeprom, r,  24,   unsigned]
    id:                    [3,  1, eeprom, rw, 1,    unsigned]
    baud_rate:             [4,  1, eeprom, rw, 1,    unsigned]
    return_delay_time:     [5,  1, eeprom, rw, 250,  unsigned]
    min_position_limit:    [6,  2, eeprom, rw, 0,    unsigned]   # CW Angle Limit
    max_position_limit:    [8,  2, eeprom, rw, 1023, unsigned]   # CCW Angle Limit
    temperature_limit:     [11, 1, eeprom, rw, 70,   unsigned]
    min_voltage_limit:     [12, 1, eeprom, rw, 60,   unsigned]
    max_voltage_limit:     [13, 1, eeprom, rw, 140,  unsigned]
    max_torque:            [14, 2, eeprom, rw, 1023, unsigned]
    status_return_level:   [16, 1, eeprom, rw, 2,    unsigned]
    alarm_led:             [17, 1, eeprom, rw, 36,   unsigned]
    shutdown:              [18, 1, eeprom, rw, 36,   unsigned]
    torque_enable:         [24, 1, ram,    rw, 0,    unsigned]
    led:                   [25, 1, ram,    rw, 0,    unsigned]
    cw_compliance_margin:  [26, 1, ram,    rw, 1,    unsigned]
    ccw_compliance_margin: [27, 1, ram,    rw, 1,    unsigned]
    cw_compliance_slope:   [28, 1, ram,    rw, 32,   unsigned]
    ccw_compliance_slope:  [29, 1, ram,    rw, 32,   unsigned]
    goal_position:         [30, 2, ram,    rw, 512,  unsigned]
    moving_speed:          [32, 2, ram,    rw, 0,    unsigned]
    torque_limit:          [34, 2, ram,    rw, 1023, unsigned]
    present_position:      [36, 2, ram,    r,  512,  unsigned]
    present_velocity:      [38, 2, ram,    r,  0,    sign_bit10]  # Present Speed
    present_load:          [40, 2, ram,    r,  0,    sign_bit10]
    present_input_voltage: [42, 1, ram,    r,  0,    unsigned]   # Present Voltage
    present_temperature:   [43, 1, ram,    r,  0,    unsigned]
    registered_instruction: [44, 1, ram,   r,  0,    unsigned]
    moving:                [46, 1, ram,    r,  0,    unsigned]
    lock:                  [47, 1, ram,    rw, 0,    unsigned]
    punch:                 [48, 2, ram,    rw, 32,   unsigned]

  mx_series_p1:    # MX-28 with Protocol 1.0 firmware
    model_number:          [0,  2, eeprom, r,  0,    unsigned]
    firmware_version:      [2,  1, eeprom, r,  36,   unsigned]
    id:                    [3,  1, eeprom, rw, 1,    unsigned]
    baud_rate:             [4,  1, eeprom, rw, 34,   unsigned]
    return_delay_time:     [5,  1, eeprom, rw, 250,  unsigned]
    min_position_limit:    [6,  2, eeprom, rw, 0,    unsigned]   # CW Angle Limit
    max_position_limit:    [8,  2, eeprom, rw, 4095, unsigned]   # CCW Angle Limit
    temperature_limit:     [11, 1, eeprom, rw, 80,   unsigned]
    min_voltage_limit:     [12, 1, eeprom, rw, 60,   unsigned]
    max_voltage_limit:     [13, 1, eeprom, rw, 160,  unsigned]
    max_torque:            [14, 2, eeprom, rw, 1023, unsigned]
    status_return_level:   [16, 1, eeprom, rw, 2,    unsigned]
    alarm_led:             [17, 1, eeprom, rw, 36,   unsigned]
    shutdown:              [18, 1, eeprom, rw, 36,   unsigned]
    multi_turn_offset:     [20, 2, eeprom, rw, 0,    twos]
    resolution_divider:    [22, 1, eeprom, rw, 1,    unsigned]
    torque_enable:         [24, 1, ram,    rw, 0,    unsigned]
    led:                   [25, 1, ram,    rw, 0,    unsigned]
    position_d_gain:       [26, 1, ram,    rw, 0,    unsigned]
    position_i_gain:       [27, 1, ram,    rw, 0,    unsigned]
    position_p_gain:       [28, 1, ram,    rw, 32,   unsigned]
    goal_position:         [30, 2, ram,    rw, 2048, unsigned]
    moving_speed:          [32, 2, ram,    rw, 0,    unsigned]
    torque_limit:          [34, 2, ram,    rw, 1023, unsigned]
    present_position:      [36, 2, ram,    r,  2048, unsigned]
    present_velocity:      [38, 2, ram,    r,  0,    sign_bit10]  # Present Speed
    present_load:          [40, 2, ram,    r,  0,    sign_bit10]
    present_input_voltage: [42, 1, ram,    r,  0,    unsigned]   # Present Voltage
    present_temperature:   [43, 1, ram,    r,  0,    unsigned]
    registered_instruction: [44, 1, ram,   r,  0,    unsigned]
    moving:                [46, 1, ram,    r,  0,    unsigned]
    lock:                  [47, 1, ram,    rw, 0,    unsigned]
    punch:                 [48, 2, ram,    rw, 0,    unsigned]
    goal_acceleration:     [73, 1, ram,    rw, 0,    unsigned]

  sts_series:      # Feetech STS/SMS (e.g. STS3215), little-endian
    firmware_version:      [0,  1, eeprom, r,  3,    unsigned]   # Firmware Major Version
    firmware_minor_version: [1, 1, eeprom, r,  10,   unsigned]
    model_number:          [3,  2, eeprom, r,  0,    unsigned]   # Servo Major/Minor Version
    id:                    [5,  1, eeprom, rw, 1,    unsigned]
    baud_rate:             [6,  1, eeprom, rw, 0,    unsigned]
    return_delay_time:     [7,  1, eeprom, rw, 250,  unsigned]
    status_return_level:   [8,  1, eeprom, rw, 1,    unsigned]   # Response Status Level
    min_position_limit:    [9,  2, eeprom, rw, 0,    unsigned]
    max_position_limit:    [11, 2, eeprom, rw, 4095, unsigned]
    temperature_limit:     [13, 1, eeprom, rw, 70,   unsigned]   # Max Temperature Limit
    max_voltage_limit:     [14, 1, eeprom, rw, 140,  unsigned]
    min_voltage_limit:     [15, 1, eeprom, rw, 40,   unsigned]
    max_torque_limit:      [16, 2, eeprom, rw, 1000, unsigned]
    phase:                 [18, 1, eeprom, rw, 12,   unsigned]
    shutdown:              [19, 1, eeprom, rw, 44,   unsigned]   # Unloading Condition
    led_alarm_condition:   [20, 1, eeprom, rw, 47,   unsigned]
    position_p_gain:       [21, 1, eeprom, rw, 32,   unsigned]   # P Coefficient
    position_d_gain:       [22, 1, eeprom, rw, 32,   unsigned]   # D Coefficient
    position_i_gain:       [23, 1, eeprom, rw, 0,    unsigned]   # I Coefficient
    minimum_startup_force: [24, 2, eeprom, rw, 16,   unsigned]
    cw_dead_zone:          [26, 1, eeprom, rw, 1,    unsigned]
    ccw_dead_zone:         [27, 1, eeprom, rw, 1,    unsigned]
    protection_current:    [28, 2, eeprom, rw, 500,  unsigned]
    angular_resolution:    [30, 1, eeprom, rw, 1,    unsigned]
    homing_offset:         [31, 2, eeprom, rw, 0,    sign_bit11]
    operating_mode:        [33, 1, eeprom, rw, 0,    unsigned]
    protective_torque:     [34, 1, eeprom, rw, 20,   unsigned]
    protection_time:       [35, 1, eeprom, rw, 200,  unsigned]
    overload_torque:       [36, 1, eeprom, rw, 80,   unsigned]
    torque_enable:         [40, 1, ram,    rw, 0,    unsigned]
    acceleration:          [41, 1, ram,    rw, 0,    unsigned]
    goal_position:         [42, 2, ram,    rw, 2048, sign_bit15]
    goal_time:             [44, 2, ram,    rw, 0,    unsigned]
    goal_velocity:         [46, 2, ram,    rw, 0,    sign_bit15]
    torque_limit:          [48, 2, ram,    rw, 1000, unsigned]
    lock:                  [55, 1, ram,    rw, 1,    unsigned]
    present_position:      [56, 2, ram,    r,  2048, sign_bit15]
    present_velocity:      [58, 2, ram,    r,  0,    sign_bit15]
    present_load:          [60, 2, ram,    r,  0,    sign_bit10]
    present_input_voltage: [62, 1, ram,    r,  0,    unsigned]   # Present Voltage
    present_temperature:   [63, 1, ram,    r,  0,    unsigned]
    hardware_error_status: [65, 1, ram,    r,  0,    unsigned]   # Status (same bits as the error byte)
    moving:                [66, 1, ram,    r,  0,    unsigned]
    present_current:       [69, 2, ram,    r,  0,    sign_bit15]

  scs_series:      # Feetech SCS (e.g. SCS0009), big-endian
    firmware_version:      [0,  1, eeprom, r,  1,    unsigned]   # Firmware Major Version
    firmware_minor_version: [1, 1, eeprom, r,  0,    unsigned]
    model_number:          [3,  2, eeprom, r,  0,    unsigned]
    id:                    [5,  1, eeprom, rw, 1,    unsigned]
    baud_rate:             [6,  1, eeprom, rw, 0,    unsigned]
    return_delay_time:     [7,  1, eeprom, rw, 0,    unsigned]
    status_return_level:   [8,  1, eeprom, rw, 1,    unsigned]   # Response Status Level
    min_position_limit:    [9,  2, eeprom, rw, 0,    unsigned]   # Min Angle Limit
    max_position_limit:    [11, 2, eeprom, rw, 1023, unsigned]   # Max Angle Limit
    temperature_limit:     [13, 1, eeprom, rw, 70,   unsigned]
    max_voltage_limit:     [14, 1, eeprom, rw, 80,   unsigned]
    min_voltage_limit:     [15, 1, eeprom, rw, 40,   unsigned]
    max_torque_limit:      [16, 2, eeprom, rw, 1000, unsigned]
    phase:                 [18, 1, eeprom, rw, 0,    unsigned]
    shutdown:              [19, 1, eeprom, rw, 37,   unsigned]   # Unloading Condition
    led_alarm_condition:   [20, 1, eeprom, rw, 37,   unsigned]
    position_p_gain:       [21, 1, eeprom, rw, 15,   unsigned]   # P Coefficient
    position_d_gain:       [22, 1, eeprom, rw, 0,    unsigned]
    position_i_gain:       [23, 1, eeprom, rw, 0,    unsigned]
    minimum_startup_force: [24, 2, eeprom, rw, 0,    unsigned]
    cw_dead_zone:          [26, 1, eeprom, rw, 2,    unsigned]
    ccw_dead_zone:         [27, 1, eeprom, rw, 2,    unsigned]
    protective_torque:     [37, 1, eeprom, rw, 20,   unsigned]
    protection_time:       [38, 1, eeprom, rw, 200,  unsigned]
    torque_enable:         [40, 1, ram,    rw, 0,    unsigned]
    acceleration:          [41, 1, ram,    rw, 0,    unsigned]
    goal_position:         [42, 2, ram,    rw, 512,  unsigned]
    goal_time:             [44, 2, ram,    rw, 0,    unsigned]   # Running Time
    goal_velocity:         [46, 2, ram,    rw, 0,    unsigned]
    lock:                  [48, 1, ram,    rw, 1,    unsigned]
    present_position:      [56, 2, ram,    r,  512,  unsigned]
    present_velocity:      [58, 2, ram,    r,  0,    sign_bit15]
    present_load:          [60, 2, ram,    r,  0,    sign_bit10]
    present_input_voltage: [62, 1, ram,    r,  0,    unsigned]   # Present Voltage
    present_temperature:   [63, 1, ram,    r,  0,    unsigned]
    hardware_error_status: [65, 1, ram,    r,  0,    unsigned]   # Status
    moving:                [66, 1, ram,    r,  0,    unsigned]

# Baud-rate register value -> bits per second.
baud_tables:
  x_series: {0: 9600, 1: 57600, 2: 115200, 3: 1000000, 4: 2000000, 5: 3000000, 6: 4000000, 7: 4500000}
  xl330: {0: 9600, 1: 57600, 2: 115200, 3: 1000000, 4: 2000000, 5: 3000000, 6: 4000000}
  # Protocol 1.0: bps = 2 Mbps / (value + 1); the values the e-Manual lists.
  dynamixel_p1: {1: 1000000, 3: 500000, 4: 400000, 7: 250000, 9: 200000, 16: 117647, 34: 57142, 103: 19230, 207: 9615}
  feetech: {0: 1000000, 1: 500000, 2: 250000, 3: 128000, 4: 115200, 5: 76800, 6: 57600, 7: 38400}

models:
  XL330-M288:
    vendor: dynamixel
    protocol: "2.0"
    model_number: 1200
    table: x_series
    baud_table: xl330
    resolution_ticks: 4096
    span_deg: 360.0
    centre_tick: 2048
    stall_torque_nm: 0.52
    no_load_speed_rad_s: 10.8      # 103 rpm at 5 V
    nominal_voltage_v: 5.0
    velocity_unit_rad_s: 0.023981  # 0.229 rpm
    eeprom_guard: torque_off
    extra_registers:
      current_limit:   [38,  2, eeprom, rw, 1750, unsigned]
      goal_current:    [102, 2, ram,    rw, 1750, twos]
      present_current: [126, 2, ram,    r,  0,    twos]
      pwm_slope:       [62,  1, eeprom, rw, 140,  unsigned]
    defaults: {temperature_limit: 70, max_voltage_limit: 70, min_voltage_limit: 35, velocity_limit: 445,
               position_p_gain: 400, position_d_gain: 0, velocity_i_gain: 1600, velocity_p_gain: 180,
               shutdown: 53}

  XL430-W250:
    vendor: dynamixel
    protocol: "2.0"
    model_number: 1060
    table: x_series
    baud_table: x_series
    resolution_ticks: 4096
    span_deg: 360.0
    centre_tick: 2048
    stall_torque_nm: 1.4
    no_load_speed_rad_s: 6.0       # 57 rpm at 11.1 V
    nominal_voltage_v: 11.1
    velocity_unit_rad_s: 0.023981
    eeprom_guard: torque_off
    position_stiffness_nm_per_rad: 8.0
    extra_registers:
      present_load:    [126, 2, ram,    r,  0,    twos]
    defaults: {}

  XM430-W350:
    vendor: dynamixel
    protocol: "2.0"
    model_number: 1020
    table: x_series
    baud_table: x_series
    resolution_ticks: 4096
    span_deg: 360.0
    centre_tick: 2048
    stall_torque_nm: 4.1
    no_load_speed_rad_s: 4.8       # 46 rpm at 12 V
    nominal_voltage_v: 12.0
    velocity_unit_rad_s: 0.023981
    eeprom_guard: torque_off
    position_stiffness_nm_per_rad: 21.1
    extra_registers:
      current_limit:   [38,  2, eeprom, rw, 1193, unsigned]
      goal_current:    [102, 2, ram,    rw, 1193, twos]
      present_current: [126, 2, ram,    r,  0,    twos]
    defaults: {temperature_limit: 80, max_voltage_limit: 160, min_voltage_limit: 95, velocity_limit: 200,
               position_p_gain: 800, position_d_gain: 0, velocity_i_gain: 1920}

  XM540-W270:
    vendor: dynamixel
    protocol: "2.0"
    model_number: 1120
    table: x_series
    baud_table: x_series
    resolution_ticks: 4096
    span_deg: 360.0
    centre_tick: 2048
    stall_torque_nm: 10.6
    no_load_speed_rad_s: 3.1       # 30 rpm at 12 V
    nominal_voltage_v: 12.0
    velocity_unit_rad_s: 0.023981
    eeprom_guard: torque_off
    position_stiffness_nm_per_rad: 40.0
    extra_registers:
      current_limit:   [38,  2, eeprom, rw, 2047, unsigned]
      goal_current:    [102, 2, ram,    rw, 2047, twos]
      present_current: [126, 2, ram,    r,  0,    twos]
    defaults: {temperature_limit: 80, max_voltage_limit: 160, min_voltage_limit: 95, velocity_limit: 128,
               position_p_gain: 800, position_d_gain: 0, velocity_i_gain: 1920}

  AX-12A:
    vendor: dynamixel
    protocol: "1.0"
    model_number: 12
    table: ax_series
    baud_table: dynamixel_p1
    resolution_ticks: 1024
    span_deg: 300.0
    centre_tick: 512
    stall_torque_nm: 1.5
    no_load_speed_rad_s: 6.18      # 59 rpm at 12 V
    nominal_voltage_v: 12.0
    velocity_unit_rad_s: 0.011624  # 0.111 rpm
    eeprom_guard: lock_flag        # EEPROM writable with torque on; Lock (47) = 1 freezes it
    extra_registers: {}
    defaults: {}

  MX-28:
    vendor: dynamixel
    protocol: "1.0"
    model_number: 29
    table: mx_series_p1
    baud_table: dynamixel_p1
    resolution_ticks: 4096
    span_deg: 360.0
    centre_tick: 2048
    stall_torque_nm: 2.5
    no_load_speed_rad_s: 5.76      # 55 rpm at 12 V
    nominal_voltage_v: 12.0
    velocity_unit_rad_s: 0.011938  # 0.114 rpm
    eeprom_guard: lock_flag
    extra_registers: {}
    defaults: {}

  STS3215:
    vendor: feetech
    protocol: sts
    model_number: 777
    table: sts_series
    baud_table: feetech
    resolution_ticks: 4096
    span_deg: 360.0
    centre_tick: 2048
    stall_torque_nm: 1.91          # 19.5 kg cm at 7.4 V
    no_load_speed_rad_s: 4.72      # 0.222 s / 60 deg at 7.4 V
    nominal_voltage_v: 7.4
    velocity_unit_rad_s: 0.0015340 # 1 step/s
    eeprom_guard: lock_flag        # Lock (55) = 0 makes EEPROM writes survive a power cycle
    extra_registers: {}
    defaults: {}

  SCS0009:
    vendor: feetech
    protocol: scs
    model_number: 1284
    table: scs_series
    baud_table: feetech
    resolution_ticks: 1024
    span_deg: 300.0
    centre_tick: 512
    stall_torque_nm: 0.23          # 2.3 kg cm at 6 V
    no_load_speed_rad_s: 10.5      # 0.1 s / 60 deg at 6 V
    nominal_voltage_v: 6.0
    velocity_unit_rad_s: 0.0051133 # 1 step/s at 1024 steps over 300 deg
    eeprom_guard: lock_flag        # Lock (48)
    extra_registers: {}
    defaults: {}
