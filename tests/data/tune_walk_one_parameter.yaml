# tests/test_tune.py: one walk parameter, one short forward walk. The test's base behaviour file caps the
# swing foot's reach at 0.05 hip heights ahead of the stance foot, too short a step for 0.1 m/s.
description: forward walking with the step's reach as the only parameter
objective: walk
walk:
  commands:
    - [0.1, 0.0, 0.0]
  seconds: 6
  ladder_m_s: [0.1]
parameters:
  - {file: behaviour, key: walk.max_forward_leg_fraction, low: 0.05, high: 0.5}
