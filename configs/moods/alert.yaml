# Alert: watchful and ready. Upright and still, fast steady scanning across a wide arc,
# steady breathing, little sway, hands up and ready; the feet stay put (no shuffles).
# Tuned with the alive measure (benchmarks/alive.py, robot-idle tune --objective alive; docs/tuning.md):
# the six moods told apart by a nearest-centroid classifier on 10 s windows trained on one seed and
# tested on another. sim/default, 60 s per mood on seeds 0 and 1: this mood 100 % (100 % on motion
# alone), all six 92 % (89 %); before tuning 92 % (83 %), all six 69 % (56 %).
# Units: rad, m, Hz, s, events per minute. Every parameter: docs/moods.md.
description: watchful and ready; upright and still, fast steady scanning, hands ready
gaze:
  glances_per_min: 22.0
  regularity: 3.0
  fixation_min_s: 0.4
  range_yaw_rad: 0.6
  range_pitch_rad: 0.1
  centre_fraction: 0.2
  saccade_speed_rad_s: 5.0
  saccade_min_s: 0.1
  trunk_join_above_rad: 0.3
  trunk_join_fraction: 0.35
  trunk_follow_s: 0.6
gaze_drift: {amplitude_rad: 0.008, frequency_hz: 0.6, octaves: 2, persistence: 0.5}
breathing:
  rate_per_min: 32.0
  rate_wander_fraction: 0.2
  depth_wander_fraction: 0.15
  cycle_jitter_fraction: 0.2
  wander_frequency_hz: 0.03
  inhale_fraction: 0.4
  sighs_per_min: 0.05
  sigh_depth_ratio: 1.5
  pelvis_lift_m: 0.0008
  trunk_pitch_rad: -0.008
  hand_lift_m: 0.0015
pelvis_sway: {amplitude_xyz_m: [0.0015, 0.0012, 0.0003], frequency_hz: 0.5, octaves: 2, persistence: 0.5}
trunk_sway: {amplitude_rpy_rad: [0.003, 0.003, 0.005], frequency_hz: 0.4, octaves: 2, persistence: 0.5}
hand_sway: {amplitude_xyz_m: [0.003, 0.002, 0.001], frequency_hz: 0.4, octaves: 2, persistence: 0.5}
weight_shift:
  shifts_per_min: 0.5
  regularity: 2.0
  range_m: 0.005
  duration_s: 1.0
  centre_fraction: 0.5
  hip_roll_rad: 0.01
  posture_pitch_range_rad: 0.005
  posture_yaw_range_rad: 0.01
arm_poses:
  poses_per_min: 0.8
  regularity: 2.0
  range_xyz_m: [0.01, 0.006, 0.008]
  transition_s: 1.0
  rest_fraction: 0.5
  mirror_fraction: 0.7
posture:
  head_pitch_rad: -0.05
  pelvis_xyz_m: [0.0, 0.0, 0.002]
  trunk_rpy_rad: [0.0, -0.02, 0.0]
  hands_xyz_m: [0.005, 0.004, 0.006]
shuffle: {shuffles_per_min: 0.0, regularity: 2.0, settle_s: 0.3, step_m: 0.006, lift_m: 0.004, duration_s: 0.5}
walk: {period_scale: 0.9, length_scale: 1.0, lift_scale: 1.1, pelvis_drop_leg_fraction: 0.0}  # brisk, feet well up
