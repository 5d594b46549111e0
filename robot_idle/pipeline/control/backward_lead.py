"""Walking backward, the swing foot's goal led against the body's travel over the servo lag.

The leg servos reach a goal one servo lag after it is sent, and by then the pelvis the goal was solved from has
moved on with the body: walking backward the foot comes down behind its aim by about the body's travel over that
lag (docs/history/walking.md, "Backward: where the steps land": at -0.15 m/s on sim/default the encoders read 51 mm for a
46 mm aim, and the gait walks -0.176 m/s whatever the command). So the whole swing goal is shifted forward by
``lag_share`` of the model's travel over ``servo_lag_s``.

How much of it, measured on sim/default at -0.15 m/s (20 s, seeds 0-2): none -0.176 to -0.178 m/s (17-19 % over)
at 1.4-2.1 mm slip; the whole lag -0.153 to -0.155 m/s but 3.5-3.9 mm; half of it -0.163 / -0.164 / -0.163 m/s at
2.7 / 2.4 / 2.8 mm; three quarters fell at 18 s (seed 0). A longer lead shortens the steps under a body that
does not slow with them: with the whole lag the capture point at each landing is 15-17 mm behind the landing sole's
centre (median), toward the heel that leads walking backward (4 mm with none), and the sole rolls onto a corner and twists under it
(benchmarks/walk_slip.py).

The lead is for legs that follow their goals a servo lag late. Legs slow for their pendulum (the same share as
the swing's lift, ``WalkController._leg_speed_share``: (leg servo speed / omega / 0.74)^2) run at their speed cap
through the swing instead and land when they can. On sim/tall (share 0.61), 20 s, seed 0, against no lead
(-0.143 m/s at 3.4 mm; -0.15 m/s fell at 6.0 s): half the lag -0.117 m/s at 8.2 mm and -0.15 fell at 3.0 s; 0.3 of
it -0.123 m/s at 6.3 mm, and -0.15 fell at 3.2 s; 0.11 of it -0.129 m/s at 6.1 mm, and -0.15 stood at -0.077 m/s
sliding 55 mm. Every share of the lead there moved the slip over the 3 mm goal, so it is taken in full only by legs
at the reference speed (share 1) and fades out below it, to none at ``min_leg_speed_share``.
"""

from __future__ import annotations

import numpy as np

from robot_idle.geometry.pose import Pose


def lead_share(lag_share: float, leg_speed_share: float, min_leg_speed_share: float) -> float:
    """The share of the servo lag the backward swing goal is led by, for legs of ``leg_speed_share`` (0 .. 1): all of
    ``lag_share`` at 1, fading linearly to none at ``min_leg_speed_share`` (< 1) and below."""
    fade = (leg_speed_share - min_leg_speed_share) / max(1.0 - min_leg_speed_share, 1e-9)
    return lag_share * min(1.0, max(0.0, fade))


def led_backward_goal(target: Pose, model_velocity_m_s: np.ndarray, servo_lag_s: float, share: float) -> Pose:
    """``target`` moved against the model's horizontal velocity by ``share`` x its travel over ``servo_lag_s``."""
    shift = -np.asarray(model_velocity_m_s, dtype=float)[:2] * servo_lag_s * share
    return Pose(target.pos_m + np.array([shift[0], shift[1], 0.0]), target.rot)
