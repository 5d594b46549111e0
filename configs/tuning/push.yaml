# Tunable for `robot-idle tune --objective push`: the push envelope's weakest direction (N s).
# file: behaviour = the behaviour settings (configs/behaviour.yaml or --config), moods/NAME = a mood file.
# Ranges stay inside each key's schema (checked at start). Units as in the keys' names.
description: quiet-stance push recovery of the alive behaviour, calm mood
objective: push
push:
  behaviour: alive
  mood: calm
  directions_deg: [0, 90, 180, 270]
  iterations: 4                # bisection steps per direction: 3.0 / 16 = 0.19 N s resolution
  max_impulse_ns: 3.0
  push_at_s: 2.5               # after the gestures' 2 s fade-in, so the mood's posture is in
  settle_s: 1.5
parameters:
  # Where the CoM sits over the soles: the envelope's inner edge moves with it.
  - {file: moods/calm, key: "posture.pelvis_xyz_m[0]", low: -0.012, high: 0.012}
  - {file: moods/calm, key: "posture.trunk_rpy_rad[1]", low: -0.06, high: 0.06}
  # The CoM feedback (the ankle-torque-like term) and the IK's base switching.
  - {file: behaviour, key: feedback.gain_per_s, low: 0.5, high: 20.0, log: true}
  - {file: behaviour, key: feedback.max_correction_soles, low: 0.047, high: 0.47}
  - {file: behaviour, key: stand.support_switch_hysteresis_soles, low: 0.016, high: 0.16}
