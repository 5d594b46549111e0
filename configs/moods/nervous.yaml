# Nervous: on edge. Many quick darting glances, fast shallow breathing, jittery sway,
# fidgeting hands held up and in, quick small weight shifts, feet shuffling often.
# Tuned with the alive measure (benchmarks/alive.py, robot-idle tune --objective alive; docs/tuning.md):
# the six moods told apart by a nearest-centroid classifier on 10 s windows trained on one seed and
# tested on another. sim/default, 60 s per mood on seeds 0 and 1: this mood 92 % (92 % on motion
# alone), all six 92 % (89 %); before tuning 33 % (25 %), all six 69 % (56 %).
# Units: rad, m, Hz, s, events per minute. Every parameter: docs/moods.md.
description: on edge; quick darting glances, fast shallow breathing, jittery sway, fidgeting hands and feet
gaze:
  glances_per_min: 50.0
  regularity: 2.0
  fixation_min_s: 0.2
  range_yaw_rad: 0.4
  range_pitch_rad: 0.2
  centre_fraction: 0.4
  saccade_speed_rad_s: 5.0
  saccade_min_s: 0.1
  trunk_join_above_rad: 0.3
  trunk_join_fraction: 0.2
  trunk_follow_s: 0.6
gaze_drift: {amplitude_rad: 0.015, frequency_hz: 1.5, octaves: 3, persistence: 0.6}
breathing:
  rate_per_min: 44.0
  rate_wander_fraction: 0.2
  depth_wander_fraction: 0.3
  cycle_jitter_fraction: 0.18
  wander_frequency_hz: 0.05
  inhale_fraction: 0.45
  sighs_per_min: 0.2
  sigh_depth_ratio: 1.8
  pelvis_lift_m: 0.0005
  trunk_pitch_rad: -0.008
  hand_lift_m: 0.0012
pelvis_sway: {amplitude_xyz_m: [0.0015, 0.0015, 0.0005], frequency_hz: 1.2, octaves: 4, persistence: 0.6}
trunk_sway: {amplitude_rpy_rad: [0.005, 0.006, 0.01], frequency_hz: 1.0, octaves: 3, persistence: 0.55}
hand_sway: {amplitude_xyz_m: [0.005, 0.004, 0.002], frequency_hz: 1.4, octaves: 4, persistence: 0.6}
weight_shift:
  shifts_per_min: 14.0
  regularity: 2.5
  range_m: 0.005
  duration_s: 0.6
  centre_fraction: 0.3
  hip_roll_rad: 0.015
  posture_pitch_range_rad: 0.01
  posture_yaw_range_rad: 0.03
arm_poses:
  poses_per_min: 12.0
  regularity: 2.5
  range_xyz_m: [0.012, 0.008, 0.01]
  transition_s: 0.5
  rest_fraction: 0.3
  mirror_fraction: 0.2
posture:
  head_pitch_rad: 0.0
  pelvis_xyz_m: [0.0, 0.0, -0.003]
  trunk_rpy_rad: [0.0, 0.02, 0.0]
  hands_xyz_m: [0.012, -0.006, 0.01]
shuffle: {shuffles_per_min: 6.0, regularity: 3.0, settle_s: 0.2, step_m: 0.008, lift_m: 0.005, duration_s: 0.6}
walk: {period_scale: 0.8, length_scale: 0.8, lift_scale: 1.0, pelvis_drop_leg_fraction: 0.0}  # quick short steps
