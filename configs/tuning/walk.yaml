# Tunable for `robot-idle tune --objective walk`: walking where it is told, without sliding.
# Score: 1 - mean tracking error over the commands - slip_weight x largest loaded-foot slip / max_slip_mm,
# measured as benchmarks/walk.py measures it (robot_idle/app/walk_measure.py): each command held from 1 s,
# the centre of mass's velocity averaged from 3 s to the end, the error of the largest commanded component
# relative to it. Constraints: no fall, no joint-limit violation, no loaded sole sliding past max_slip_mm.
# The walk settings are robot-free (times in 1/omega, lengths in hip heights or sole widths; the deadband below is
# one of three left in metres by measurement, docs/walking.md), so one space serves any robot;
# keys the base file leaves to their defaults are written in (under walk:) by the trial's copy.
description: the walking controller's gait timing and its measured-state feedback
objective: walk
walk:
  commands:                    # (forward m/s, left m/s, turn rad/s)
    - [0.1, 0.0, 0.0]
    - [0.0, 0.05, 0.0]
    - [0.0, 0.0, 0.3]
  seconds: 10
  max_slip_mm: 8.0
  slip_weight: 0.2
  ladder_m_s: [0.05, 0.1, 0.15, 0.2, 0.25, 0.3]   # after the study: highest forward speed held, before and after
parameters:
  # The gait's timing: step period (1/omega) and the share of it with both feet down.
  - {file: behaviour, key: walk.step_period_omega, low: 1.4, high: 3.0}
  - {file: behaviour, key: walk.double_support_fraction, low: 0.1, high: 0.4}
  # Capture-point tracking through the CoP, and how far the footholds follow the measured state.
  - {file: behaviour, key: walk.dcm_gain, low: 1.0, high: 4.0}
  - {file: behaviour, key: walk.step_adjust_gain, low: 0.0, high: 2.0}
  - {file: behaviour, key: walk.deviation_deadband_m, low: 0.0, high: 0.03}
  # The servos' lag as the model assumes it, and how far the pelvis goal leads the model.
  - {file: behaviour, key: walk.servo_lag_s, low: 0.0, high: 0.15}
  - {file: behaviour, key: walk.body_lead_s, low: 0.0, high: 0.15}
