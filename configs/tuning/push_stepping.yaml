# Tunable for `robot-idle tune --objective push --space push_stepping`: corrective steps (balance.strategies.step
# on for the study; the shipped default keeps them off). Score as push.yaml: the weakest direction's largest
# survived 0.1 s trunk impulse, here backward, forward and the two forward diagonals (where steps lost to
# riding the push out, docs/balance.md; sideways the envelope is wider on both robots), weakest first so a
# hopeless trial is stopped early. Lengths in leg lengths, times in 1/omega: robot-free.
# Six bisection steps: with four (0.25 N s) every trial of a sim/tall study scored the same, 1.75 N s
# backward, though a step measurably saves 1.875 N s there (docs/tuning.md).
description: quiet-stance push recovery with corrective steps, calm mood
objective: push
push:
  behaviour: alive
  mood: calm
  strategies: {step: true}
  directions_deg: [180, 0, 45, 315]
  iterations: 6                # bisection steps per direction: 3.0 / 64 = 0.047 N s resolution
  max_impulse_ns: 3.0
  push_at_s: 2.5
  settle_s: 2.0                # a step and the settling after it
parameters:
  # When a step is taken, and where the foot lands (r_P).
  - {file: behaviour, key: balance.trigger.outside_support_soles, low: 0.0, high: 0.5}
  - {file: behaviour, key: balance.step.step_gain, low: 0.8, high: 1.6}
  # The swing: its duration and clearance.
  - {file: behaviour, key: balance.step.swing_pendulum_times, low: 0.8, high: 2.2}
  - {file: behaviour, key: balance.step.lift_legs, low: 0.04, high: 0.16}
  - {file: behaviour, key: balance.step.max_outward_legs, low: 0.15, high: 0.5}
