# Bored: nothing holds the attention. Slow lazy glances and long stares, head tipped back,
# sighs, big slow weight shifts from hip to hip, restless arms drifting slowly, a slight slump.
# Tuned with the alive measure (benchmarks/alive.py, robot-idle tune --objective alive; docs/tuning.md):
# the six moods told apart by a nearest-centroid classifier on 10 s windows trained on one seed and
# tested on another. sim/default, 60 s per mood on seeds 0 and 1: this mood 83 % (75 % on motion
# alone), all six 92 % (89 %); before tuning 75 % (58 %), all six 69 % (56 %).
# Units: rad, m, Hz, s, events per minute. Every parameter: docs/moods.md.
description: nothing holds the attention; lazy glances, long stares, sighs, slow weight shifts, restless arms
gaze:
  glances_per_min: 5.0
  regularity: 2.0
  fixation_min_s: 2.0
  range_yaw_rad: 0.5
  range_pitch_rad: 0.25
  centre_fraction: 0.25
  saccade_speed_rad_s: 1.2
  saccade_min_s: 0.4
  trunk_join_above_rad: 0.25
  trunk_join_fraction: 0.4
  trunk_follow_s: 1.5
gaze_drift: {amplitude_rad: 0.04, frequency_hz: 0.15, octaves: 2, persistence: 0.5}
breathing:
  rate_per_min: 20.0
  rate_wander_fraction: 0.2
  depth_wander_fraction: 0.3
  cycle_jitter_fraction: 0.15
  wander_frequency_hz: 0.03
  inhale_fraction: 0.4
  sighs_per_min: 2.5
  sigh_depth_ratio: 2.8
  pelvis_lift_m: 0.0015
  trunk_pitch_rad: -0.014
  hand_lift_m: 0.0025
pelvis_sway: {amplitude_xyz_m: [0.004, 0.005, 0.0005], frequency_hz: 0.15, octaves: 3, persistence: 0.5}
trunk_sway: {amplitude_rpy_rad: [0.008, 0.01, 0.02], frequency_hz: 0.15, octaves: 2, persistence: 0.5}
hand_sway: {amplitude_xyz_m: [0.008, 0.005, 0.0025], frequency_hz: 0.15, octaves: 2, persistence: 0.5}
weight_shift:
  shifts_per_min: 6.0
  regularity: 2.5
  range_m: 0.013
  duration_s: 3.5
  centre_fraction: 0.1
  hip_roll_rad: 0.045
  posture_pitch_range_rad: 0.02
  posture_yaw_range_rad: 0.05
arm_poses:
  poses_per_min: 8.0
  regularity: 3.0
  range_xyz_m: [0.035, 0.022, 0.018]
  transition_s: 4.0
  rest_fraction: 0.2
  mirror_fraction: 0.3
posture:
  head_pitch_rad: -0.1
  pelvis_xyz_m: [0.0, 0.0, -0.003]
  trunk_rpy_rad: [0.0, 0.025, 0.0]
  hands_xyz_m: [-0.003, 0.0, 0.0]
shuffle: {shuffles_per_min: 0.5, regularity: 3.0, settle_s: 0.3, step_m: 0.006, lift_m: 0.005, duration_s: 1.0}
walk: {period_scale: 1.15, length_scale: 0.85, lift_scale: 0.8, pelvis_drop_leg_fraction: 0.0}  # dawdling, shuffling
