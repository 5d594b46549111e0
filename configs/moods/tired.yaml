# Tired: low energy. Head down, slumped, few slow glances, slow deep breathing with
# sighs, slow heavy sway, arms hanging still.
# Tuned with the alive measure (benchmarks/alive.py, robot-idle tune --objective alive; docs/tuning.md):
# the six moods told apart by a nearest-centroid classifier on 10 s windows trained on one seed and
# tested on another. sim/default, 60 s per mood on seeds 0 and 1: this mood 100 % (100 % on motion
# alone), all six 92 % (89 %); before tuning 100 % (75 %), all six 69 % (56 %).
# Units: rad, m, Hz, s, events per minute. Every parameter: docs/moods.md.
description: low energy; head down, slumped, slow deep breaths and sighs, few slow glances
gaze:
  glances_per_min: 4.0
  regularity: 1.5
  fixation_min_s: 1.5
  range_yaw_rad: 0.25
  range_pitch_rad: 0.1
  centre_fraction: 0.45
  saccade_speed_rad_s: 0.7
  saccade_min_s: 0.35
  trunk_join_above_rad: 0.3
  trunk_join_fraction: 0.25
  trunk_follow_s: 2.0
gaze_drift: {amplitude_rad: 0.025, frequency_hz: 0.15, octaves: 2, persistence: 0.5}
breathing:
  rate_per_min: 16.0
  rate_wander_fraction: 0.15
  depth_wander_fraction: 0.25
  cycle_jitter_fraction: 0.2
  wander_frequency_hz: 0.025
  inhale_fraction: 0.45
  sighs_per_min: 1.5
  sigh_depth_ratio: 2.5
  pelvis_lift_m: 0.002
  trunk_pitch_rad: -0.018
  hand_lift_m: 0.0025
pelvis_sway: {amplitude_xyz_m: [0.004, 0.004, 0.001], frequency_hz: 0.12, octaves: 3, persistence: 0.45}
trunk_sway: {amplitude_rpy_rad: [0.01, 0.008, 0.01], frequency_hz: 0.12, octaves: 2, persistence: 0.5}
hand_sway: {amplitude_xyz_m: [0.003, 0.002, 0.001], frequency_hz: 0.15, octaves: 2, persistence: 0.5}
weight_shift:
  shifts_per_min: 2.0
  regularity: 1.5
  range_m: 0.012
  duration_s: 4.0
  centre_fraction: 0.3
  hip_roll_rad: 0.03
  posture_pitch_range_rad: 0.015
  posture_yaw_range_rad: 0.02
arm_poses:
  poses_per_min: 0.3
  regularity: 1.5
  range_xyz_m: [0.01, 0.008, 0.006]
  transition_s: 3.0
  rest_fraction: 0.6
  mirror_fraction: 0.5
posture:
  head_pitch_rad: 0.25
  pelvis_xyz_m: [0.0, 0.0, -0.004]
  trunk_rpy_rad: [0.0, 0.05, 0.0]
  hands_xyz_m: [-0.004, -0.002, 0.0]
shuffle: {shuffles_per_min: 0.3, regularity: 1.5, settle_s: 0.8, step_m: 0.006, lift_m: 0.003, duration_s: 1.0}
walk: {period_scale: 1.25, length_scale: 0.75, lift_scale: 0.75, pelvis_drop_leg_fraction: 0.02}  # slower, shorter, lower steps; walks low
