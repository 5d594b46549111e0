# Tunable for `robot-idle tune --objective push --space push_stepping`: corrective steps (balance.strategies.step
# on for the study; the shipped default keeps them off). Score as push.yaml: the weakest direction's largest
# survived 0.1 s trunk impulse, here over the four axes and the two forward diagonals, where steps lost
# to riding the push out (docs/balance.md). Lengths in leg lengths, times in 1/omega: robot-free.
description: quiet-stance push recovery with corrective steps, calm mood
objective: push
push:
  behaviour: alive
  mood: calm
  strategies: {step: true}
  directions_deg: [0, 45, 90, 180, 270, 315]
  iterations: 4                # bisection steps per direction: 4.0 / 16 = 0.25 N s resolution
  max_impulse_ns: 4.0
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
