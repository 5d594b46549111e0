# A small push study for the tests: one parameter, one direction, four bisection steps.
description: backward push envelope against the calm mood's pelvis posture (fore-aft)
objective: push
push:
  behaviour: alive
  mood: calm
  directions_deg: [180]
  iterations: 4
  max_impulse_ns: 2.0
  push_at_s: 2.5
  settle_s: 1.5
parameters:
  - {file: moods/calm, key: "posture.pelvis_xyz_m[0]", low: -0.012, high: 0.012}
