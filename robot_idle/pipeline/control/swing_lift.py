"""The swing sole's clearance led against the servos: the height goal raised by what the measured sole lacks.

The swing path already runs ``step.servo_lead_lags`` servo lags ahead of the clock (a first-order lag of time
constant damping / kp followed a path shifted by it). That lead assumes the leg servos follow their goals as the
first-order model says. They do not while the swing is fast: the carry asks the swing hip for more than its stall
torque gives (its error past stall torque / kp), the hip lags its goal by 0.2-0.3 rad, and the knee, which the IK
straightens to carry the sole forward at height, follows its own goal at once, so the lagging leg holds the sole on
the ground. Measured from the simulator's true sole (benchmarks/step_truth.py, push.py's ``lift`` column) the sole
rose 1.6-1.8 mm of the 20 mm asked on sim/default's forward and backward steps, 5.6-6.5 of 30 mm on sim/tall's.

So while the foot rises and travels the height goal is raised by ``gain`` x (the clearance the swing's own clock
asks now - the sole's height the encoders and IMU measure, TippedBodyState.other_sole_m), at most by the clearance
itself: the servos are asked harder exactly where, and as much as, they fall behind the model, from the controller's
own senses. Nothing here is robot-specific: the clearance is the robot's (``step.lift_legs`` of its leg), the
shortfall its own measured sole's.
"""

from __future__ import annotations


def led_height(planned_m: float, asked_rise_m: float, measured_rise_m: float, gain: float, max_m: float) -> float:
    """The swing sole's height goal: ``planned_m`` raised by ``gain`` x the shortfall of the measured rise over the
    ground (``measured_rise_m``) against the rise the clock asks now (``asked_rise_m``), at most by ``max_m``; never
    lowered (a sole above its path is left to the path)."""
    return planned_m + min(gain * max(asked_rise_m - measured_rise_m, 0.0), max_m)
