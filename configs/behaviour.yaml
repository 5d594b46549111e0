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

stand:                         # quiet stance (robot_idle/pipeline/control/stand.py, settle_shuffle.py)
  support_switch_hysteresis_soles: 0.0625  # the support foot (the IK's base) switches once the CoM (in a balance step: the capture point) is this far (sole widths) past the feet's midline; stand, walk and balance read it
  shuffles:                    # settling shuffles: the weight goes onto one foot, the other shuffles (docs/moods.md)
    enabled: true
    shift_s: 1.4               # pelvis glide over the support foot, and back
    unload_margin_soles: 0.235 # free the foot only once the capture point is this deep (sole widths) inside the support sole
    abort_margin_soles: 0.0    # the free foot comes down at once if the capture point leaves the support sole
    set_down_s: 0.3            # the foot rests unloaded on its new place while the servos catch up
    quiet_between_s: 2.0       # quiet double stance between two cycles
    home_radius_soles: 0.19    # a foot's new place stays this near (sole widths) its home spot

balance:                       # the default alive behaviour: ankle, hip (trunk) and stepping strategies against pushes (docs/balance.md)
  # Robot-free: lengths in leg lengths or sole sizes, times in 1/omega (the pendulum's time constant);
  # robot_idle/pipeline/control/balance_settings.py turns them into one robot's metres and seconds.
  strategies:
    ankle: true                # capture-point feedback through the ankles (CoP inside the sole)
    hip: true                  # the trunk leans toward a fall past the soles' edge; the VPP trunk law during a recovery
    step: true                 # corrective steps (robot-idle sim/run --no-step turns them off)
  trigger:
    # Early steps (docs/balance.md): a step starts once the capture point looked at 1 / omega ahead on its rate reaches
    # the loaded soles' edge, from the push's onset, so the foot is down about 0.25-0.3 s after the push (the LIPM's
    # window) rather than 0.5-0.6 s. (The old trigger, the capture point itself 0.2 sole widths out, paid nowhere.)
    outside_support_soles: 0.0
    predict_pendulum_times: 1.0
    max_steps: 4               # corrective steps in a row before the robot has stood settled
    two_step: true             # sideways, the capture point past the loaded sole's outer edge: two steps (docs/balance.md)
    two_step_first: out        # where no step captures (LIPM): the free foot out wide and high first (a counterweight), then the loaded one
  shift:
    # The weight shift before a step: the foot lifts once the capture point is past the stance sole's inner edge, at
    # the latest after 0.5 / omega (was 0.75), and the pelvis target then comes back sideways to where the body is:
    # a target still ahead had the legs push on through the swing foot, which lifted loaded (docs/balance.md).
    max_pendulum_times: 0.5
    stop_at_body: true
  ankle:
    untip_in_steps: false      # the untipping pelvis move stays out of a step (it threw the robot into the rebound)
  step:
    swing_pendulum_times: 1.1  # lift-off to touchdown (1.3 left holes at 1.2-1.25 N s at 45 and 315 deg)
    lift_legs: 0.09            # swing clearance
    toe_lead: 0.5              # swing sole toe up by half the stance's toe-down tilt beyond level (a stubbed toe turned the body)
    # While a recovery's rocking holds the IK's base sole in the air, its ankle pitch goal is turned by twice the pitch
    # that would level it: it hung toe up on the lagging leg servos, came down on its heel corner and the body turned
    # about that corner (robot_idle/pipeline/control/airborne_base.py; docs/balance.md "The base sole levelled in the air").
    airborne_base_level: 2.0
    # A step straight ahead (the capture point ahead of the stance toe, within the sole's diagonal of straight ahead
    # seen from between the feet; docs/history/balance.md "The step straight ahead"): it lands nearer the capture point, its sole
    # goes further toe up and is raised by half the heel's drop that turn causes. 45/315 deg keep step_gain and toe_lead.
    ahead_step_gain: 0.8
    ahead_toe_lead: 0.7
    ahead_heel_raise: 0.5
    # And (docs/balance.md "The forward edge"): the step may reach 0.55 leg (the step back's limit), then the robot
    # stands 6 / omega on the new stance before another step may start.
    ahead_max_forward_legs: 0.55
    # During the swing the pelvis turns forward about the stance sole by 0.2 of that sole's toe-down tilt, so the stance
    # ankle gives with the body, ramped in from 0.15 to 0.3 of the swing time: from lift-off, the lagging swing hip
    # also had the lean's turn to make up and sim/tall's swing toe struck the ground (robot_idle/pipeline/control/
    # ahead_step.py; docs/balance.md "The stance lean from early in the swing").
    ahead_stance_lean: 0.2
    ahead_stance_lean_from: 0.15
    ahead_stance_lean_full: 0.3
    ahead_transfer_pendulum_times: 6.0
    step_gain: 0.7             # r_P: short of the capture point (at 0.8 and above the early steps over-caught: rebound)
    in_past_one_step: true     # a step one step cannot finish (LIPM) goes in under the body (docs/balance.md "The step in under the body")
    # A step back (the capture point behind the stance sole at lift-off; docs/history/balance.md "The step back"): the body rolls
    # onto its heels during the swing, so the swing sole goes toe down by 1.5 times the stance sole's tilt (level again by
    # touchdown), and it lands nearer the capture point, up to 0.55 leg back (was 0.42).
    backward_step_gain: 0.9
    backward_toe_down_tilts: 1.5
    max_backward_legs: 0.55
    max_forward_legs: 0.45
  recovered_stance:
    keep_leg_reach: true       # the stance pelvis goes down over feet a step apart fore and aft: each leg keeps its stance length (straight legs rocked the robot, docs/balance.md)
    leg_reach_slack_legs: 0.01 # less this: not the fraction of a millimetre a sideways two-step's feet ask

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
