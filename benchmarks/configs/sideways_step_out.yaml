# Behaviour and tuning of the robot_idle stack. Every value carries its unit in its name.
loop:
  rate_hz: 100.0               # control ticks per second (physics runs at the MJCF timestep below it)

safety:
  limit_margin_rad: 0.02       # targets stay this far inside every joint limit
  speed_scale: 0.9             # per tick, a target moves at most this fraction of the servo's no-load speed

sim:                           # how the simulator mimics real servos and IMU
  command_latency_ticks: 1     # a goal position takes effect this many ticks after it is written
  velocity_step_rad_s: 0.024   # servo velocity reports are quantised (Dynamixel: 0.229 rpm)
  imu_gyro_noise_rad_s: 0.0
  imu_acc_noise_m_s2: 0.0
  imu_quat_noise_rad: 0.0

stand:                         # quiet stance (robot_idle/control/stand.py, settle_shuffle.py)
  support_switch_hysteresis_soles: 0.0625  # the IK's base moves to the other foot once the CoM is this far (sole widths) past the middle
  shuffles:                    # settling shuffles: the weight goes onto one foot, the other shuffles (docs/moods.md)
    enabled: true
    shift_s: 1.4               # pelvis glide over the support foot, and back
    unload_margin_soles: 0.235 # free the foot only once the capture point is this deep (sole widths) inside the support sole
    abort_margin_soles: 0.0    # the free foot comes down at once if the capture point leaves the support sole
    set_down_s: 0.3            # the foot rests unloaded on its new place while the servos catch up
    quiet_between_s: 2.0       # quiet double stance between two cycles
    home_radius_soles: 0.19    # a foot's new place stays this near (sole widths) its home spot

balance:                       # ankle, hip (trunk) and stepping strategies against pushes (docs/balance.md)
  # Robot-free: lengths in leg lengths or sole sizes, times in 1/omega (the pendulum's time constant);
  # robot_idle/pipeline/control/balance_settings.py turns them into one robot's metres and seconds.
  strategies:
    ankle: true                # capture-point feedback through the ankles (CoP inside the sole)
    hip: true                  # the VPP trunk law turns the trunk during a recovery
    step: true                 # corrective steps (robot-idle sim/run --no-step turns them off)
  trigger:
    outside_support_soles: 0.0 # step when the capture point leaves the loaded soles by this much
    max_steps: 4               # corrective steps in a row before the robot has stood settled
    two_step: true             # experiment: the sideways two-step path on
    two_step_first: out        # the free foot steps out wide first (a counterweight and a base for the rebound)
  step:
    swing_pendulum_times: 1.3  # lift-off to touchdown
    lift_legs: 0.09            # swing clearance
    step_gain: 1.15            # r_P: landing = stance + r_P (capture point at touchdown - stance)
    max_backward_legs: 0.42
    max_forward_legs: 0.45

ik:                            # whole-body IK (docs/ik.md); saved edits apply while running
  iterations_per_tick: 4       # at most; a tick usually needs 1
  damping_weight_per_rad: 0.05
  stance_weight_per_rad: 0.002 # pull toward the stance for redundant joints and out-of-reach targets
  position_tolerance_m: 0.00005
  orientation_tolerance_rad: 0.0005
  speed_cap_scale: 0.9         # per tick, a joint moves at most this fraction of its servo's no-load speed
  max_position_error_per_iteration_m: 0.05
  max_orientation_error_per_iteration_rad: 0.5
  # Priorities (weights): swing foot > pelvis > hands, gaze. The support foot is the base.
  swing_foot: {position_weight_per_m: 3000.0, orientation_weight_per_rad: 1000.0}
  pelvis:     {position_weight_per_m: 1000.0, orientation_weight_per_rad: 300.0}
  head:       {direction_weight_per_rad: 3.0}
  left_hand:  {position_weight_per_m: 30.0, orientation_weight_per_rad: 1.0}
  right_hand: {position_weight_per_m: 30.0, orientation_weight_per_rad: 1.0}

feedback:                      # IK -> controller: the CoM of the achieved pose is pulled back over the feet
  gain_per_s: 4.0
  max_correction_soles: 0.234375
  leak_per_s: 0.2
