# Calm: relaxed and content. Unhurried glances, gaze a little lowered, even breathing,
# gentle sway with loose arms, few weight shifts, a foot settles now and then.
# Tuned with the alive measure (benchmarks/alive.py, robot-idle tune --objective alive; docs/tuning.md):
# the six moods told apart by a nearest-centroid classifier on 10 s windows trained on one seed and
# tested on another. sim/default, 60 s per mood on seeds 0 and 1: this mood 83 % (75 % on motion
# alone), all six 92 % (89 %); before tuning 42 % (33 %), all six 69 % (56 %).
# Units: rad, m, Hz, s, events per minute. Every parameter: docs/moods.md.
description: relaxed and content; unhurried glances, even breathing, gentle sway
gaze:
  glances_per_min: 10.0
  regularity: 2.0
  fixation_min_s: 0.6
  range_yaw_rad: 0.3
  range_pitch_rad: 0.12
  centre_fraction: 0.35
  saccade_speed_rad_s: 2.5
  saccade_min_s: 0.15
  trunk_join_above_rad: 0.3
  trunk_join_fraction: 0.3
  trunk_follow_s: 1.0
gaze_drift: {amplitude_rad: 0.02, frequency_hz: 0.4, octaves: 2, persistence: 0.5}
breathing:
  rate_per_min: 26.0
  rate_wander_fraction: 0.12
  depth_wander_fraction: 0.2
  cycle_jitter_fraction: 0.2
  wander_frequency_hz: 0.03
  inhale_fraction: 0.4
  sighs_per_min: 0.3
  sigh_depth_ratio: 2.0
  pelvis_lift_m: 0.001
  trunk_pitch_rad: -0.012
  hand_lift_m: 0.002
pelvis_sway: {amplitude_xyz_m: [0.004, 0.0035, 0.0005], frequency_hz: 0.35, octaves: 3, persistence: 0.5}
trunk_sway: {amplitude_rpy_rad: [0.006, 0.006, 0.012], frequency_hz: 0.25, octaves: 2, persistence: 0.5}
hand_sway: {amplitude_xyz_m: [0.01, 0.006, 0.002], frequency_hz: 0.3, octaves: 2, persistence: 0.5}
weight_shift:
  shifts_per_min: 1.0
  regularity: 2.0
  range_m: 0.01
  duration_s: 1.8
  centre_fraction: 0.35
  hip_roll_rad: 0.02
  posture_pitch_range_rad: 0.012
  posture_yaw_range_rad: 0.025
arm_poses:
  poses_per_min: 2.5
  regularity: 2.0
  range_xyz_m: [0.02, 0.012, 0.012]
  transition_s: 2.0
  rest_fraction: 0.35
  mirror_fraction: 0.5
posture:
  head_pitch_rad: 0.1
  pelvis_xyz_m: [0.0, 0.0, 0.0]
  trunk_rpy_rad: [0.0, 0.0, 0.0]
  hands_xyz_m: [0.0, 0.0, 0.0]
shuffle: {shuffles_per_min: 0.3, regularity: 2.0, settle_s: 0.5, step_m: 0.008, lift_m: 0.005, duration_s: 0.7}
walk: {period_scale: 1.0, length_scale: 1.0, lift_scale: 1.0, pelvis_drop_leg_fraction: 0.0}  # the robot's own gait
