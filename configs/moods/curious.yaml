# Curious: interested in everything. Many wide glances, up and down too, the trunk
# turning after the head, leaning in, hands a little forward and up.
# Tuned with the alive measure (benchmarks/alive.py, robot-idle tune --objective alive; docs/tuning.md):
# the six moods told apart by a nearest-centroid classifier on 10 s windows trained on one seed and
# tested on another. sim/default, 60 s per mood on seeds 0 and 1: this mood 92 % (92 % on motion
# alone), all six 92 % (89 %); before tuning 75 % (58 %), all six 69 % (56 %).
# Units: rad, m, Hz, s, events per minute. Every parameter: docs/moods.md.
description: interested in everything; wide glances the trunk follows, leaning in
gaze:
  glances_per_min: 24.0
  regularity: 3.5
  fixation_min_s: 0.5
  range_yaw_rad: 0.6
  range_pitch_rad: 0.35
  centre_fraction: 0.1
  saccade_speed_rad_s: 3.5
  saccade_min_s: 0.12
  trunk_join_above_rad: 0.2
  trunk_join_fraction: 0.6
  trunk_follow_s: 1.3
gaze_drift: {amplitude_rad: 0.02, frequency_hz: 0.5, octaves: 2, persistence: 0.5}
breathing:
  rate_per_min: 30.0
  rate_wander_fraction: 0.15
  depth_wander_fraction: 0.25
  cycle_jitter_fraction: 0.12
  wander_frequency_hz: 0.04
  inhale_fraction: 0.4
  sighs_per_min: 0.2
  sigh_depth_ratio: 2.0
  pelvis_lift_m: 0.001
  trunk_pitch_rad: -0.012
  hand_lift_m: 0.002
pelvis_sway: {amplitude_xyz_m: [0.003, 0.002, 0.0005], frequency_hz: 0.45, octaves: 3, persistence: 0.5}
trunk_sway: {amplitude_rpy_rad: [0.006, 0.01, 0.015], frequency_hz: 0.35, octaves: 2, persistence: 0.5}
hand_sway: {amplitude_xyz_m: [0.006, 0.004, 0.002], frequency_hz: 0.35, octaves: 2, persistence: 0.5}
weight_shift:
  shifts_per_min: 3.0
  regularity: 2.0
  range_m: 0.008
  duration_s: 1.4
  centre_fraction: 0.3
  hip_roll_rad: 0.015
  posture_pitch_range_rad: 0.03
  posture_yaw_range_rad: 0.06
arm_poses:
  poses_per_min: 3.0
  regularity: 2.0
  range_xyz_m: [0.025, 0.012, 0.02]
  transition_s: 1.8
  rest_fraction: 0.3
  mirror_fraction: 0.6
posture:
  head_pitch_rad: -0.02
  pelvis_xyz_m: [0.008, 0.0, 0.0]
  trunk_rpy_rad: [0.0, 0.07, 0.0]
  hands_xyz_m: [0.015, 0.0, 0.008]
shuffle: {shuffles_per_min: 0.3, regularity: 2.0, settle_s: 0.5, step_m: 0.008, lift_m: 0.005, duration_s: 0.6}
walk: {period_scale: 0.95, length_scale: 0.95, lift_scale: 1.05, pelvis_drop_leg_fraction: 0.0}  # light, slightly quick
