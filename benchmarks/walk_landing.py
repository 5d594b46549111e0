"""Walk landing: where each swing foot was aimed, where it landed, and when it became the support.

Runs one walk in MuJoCo (the same simulation as benchmarks/walk.py) and prints, per step (each change of the
IK's base, the support sole; lengths along the walking direction, mm):

  aimed      the swing foot's last goal in the air (its aim), from the sole it stepped from
  record     where the controller recorded it at its timed touchdown (the encoders then), from the same sole
  encoders   the step as the joint encoders see it 50 ms after the foot truly carries weight
  true       the same step in the simulator's truth
  over       true - aimed: how far past its aim the foot came down
  early ms   how long before the foot truly carried >= 10 % of the weight it became the support
  up mm      how high its sole truly was then

and, over the run: the mean speed of the centre of mass (truth) and how fast the plan frame slides, i.e. the
support sole's true position minus where the controller records it (cm/s): a support taken while its foot still
moves carries the frame along with it.

    python benchmarks/walk_landing.py [--robot default] [--walk -0.1] [--seconds 10] [--seed 0]
        [--terrain uneven|ramp] [--quick]
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from walk_diagnostic import QUICK_S, run_label, run_walk, walk_parser  # beside this script

from robot_idle.geometry.side import Side
from robot_idle.pipeline.control.output import Phase
from robot_idle.runtime.loop import TickRecord
from robot_idle.simulation.gait_probe import LOADED_FRACTION, GaitProbe
from robot_idle.simulation.mujoco_backend import MujocoSim

JUDGED_FROM_S = 3.0  # the start's first steps left out
AFTER_LOAD_S = 0.05


@dataclass
class Tick:
    t: float
    support: Side
    support_x: np.ndarray  # the support sole's record (plan frame, xy)
    goal_xy: np.ndarray  # the free foot's goal
    other_xy: np.ndarray  # the free sole as the encoders see it
    true_xy: dict[Side, np.ndarray]
    true_z: dict[Side, float]
    load_n: dict[Side, float]
    heading: np.ndarray  # the support sole's forward axis (xy)
    swinging: bool  # the free foot is in its swing (single support)


@dataclass
class Landing:
    sim: MujocoSim | None = None
    behaviour: object | None = None
    probe: GaitProbe | None = None
    ticks: list[Tick] = field(default_factory=list)

    def ready(self, sim: MujocoSim) -> None:
        self.sim = sim
        self.probe = GaitProbe(sim)

    def got(self, behaviour: object) -> None:
        self.behaviour = behaviour

    def on_tick(self, tick: TickRecord) -> None:
        sim, last = self.sim, getattr(self.behaviour, "last", None)
        if sim is None or self.probe is None:
            return
        self.probe.on_tick(tick)
        if last is None or last.state.other_sole_m is None:
            return
        truth = sim.truth()
        out = last.controller
        self.ticks.append(
            Tick(
                t=truth.t_s,
                support=out.support,
                support_x=out.support_pose.pos_m[:2].copy(),
                goal_xy=out.swing_foot.pos_m[:2].copy(),
                other_xy=np.asarray(last.state.other_sole_m, dtype=float)[:2].copy(),
                true_xy={s: truth.foot_pos_m[s][:2].copy() for s in Side},
                true_z={s: float(truth.foot_pos_m[s][2]) for s in Side},
                load_n=dict(truth.foot_normal_force_n),
                heading=out.support_pose.rot[:2, 0].copy(),
                swinging=out.phase is Phase.SINGLE_SUPPORT,
            )
        )


def steps(ticks: list[Tick], weight_n: float) -> list[tuple[float, ...]]:
    """(t, aimed, record, encoders, true, over, early ms, up mm) per support change."""
    rows: list[tuple[float, ...]] = []
    loaded = LOADED_FRACTION * weight_n
    last_swing: Tick | None = None
    for i in range(1, len(ticks)):
        before, now = ticks[i - 1], ticks[i]
        if before.swinging:
            last_swing = before
        if now.support is before.support or now.t < JUDGED_FROM_S or last_swing is None:
            continue
        new, old = now.support, before.support
        h = before.heading
        aimed = float(h @ (last_swing.goal_xy - last_swing.support_x))
        record = float(h @ (before.goal_xy - before.support_x))
        j = i
        while j < len(ticks) and ticks[j].load_n[new] < loaded:
            j += 1
        k = next(
            (m for m in range(j, len(ticks)) if ticks[m].t >= ticks[min(j, len(ticks) - 1)].t + AFTER_LOAD_S), None
        )
        if k is None or ticks[k].support is not new:
            continue  # not loaded before the next support change (or the run ended)
        after = ticks[k]
        encoders = float(h @ (after.support_x - after.other_xy))
        true = float(h @ (after.true_xy[new] - after.true_xy[old]))
        up = now.true_z[new] - now.true_z[old]
        rows.append((now.t, aimed, record, encoders, true, true - aimed, ticks[j].t - now.t, up))
    return rows


def slide_m_s(ticks: list[Tick]) -> float:
    """How fast the support sole's true place runs from its record, along the walking direction (m/s)."""
    t = np.array([k.t for k in ticks if k.t >= JUDGED_FROM_S])
    if len(t) < 2:
        return 0.0
    off = np.array([float(k.heading @ (k.true_xy[k.support] - k.support_x)) for k in ticks if k.t >= JUDGED_FROM_S])
    return float(np.polyfit(t, off, 1)[0])


def main() -> int:
    ap = walk_parser(__doc__.splitlines()[0], walk="-0.1", seconds=10.0)
    args = ap.parse_args()
    seconds = QUICK_S if args.quick else args.seconds
    if seconds <= JUDGED_FROM_S + 0.5:
        ap.error(f"--seconds {seconds:g}: needs more than {JUDGED_FROM_S + 0.5:g} (the first steps are left out)")
    rec = Landing()
    outcome = run_walk(args, seconds, rec, rec.ready, rec.got)
    if rec.sim is None or rec.probe is None or not rec.ticks:
        raise SystemExit("walk_landing: the run produced no ticks")
    report = outcome.report
    end = report.fall_time if report.fell and report.fall_time is not None else seconds
    speed = rec.probe.velocity(JUDGED_FROM_S, max(end, JUDGED_FROM_S + 0.5))[0]
    rows = steps(rec.ticks, rec.sim.robot_mass_kg * 9.81)
    print(
        f"{run_label(args)}, {seconds:g} s: fell {report.fell}"
        f"{f' at {report.fall_time:.2f} s' if report.fell and report.fall_time is not None else ''}; "
        f"centre of mass {speed:+.3f} m/s; plan frame slides {100 * slide_m_s(rec.ticks):+.2f} cm/s; "
        f"largest loaded-sole slip {1000 * rec.probe.max_slip_m:.1f} mm"
    )
    print("   t s |  aimed | record | encoders |   true | over (mm) | early ms | up mm")
    for r in rows:
        print(
            f"{r[0]:6.2f} | "
            + " | ".join(f"{1000 * v:+6.1f}" for v in r[1:6])
            + f" | {1000 * r[6]:+4.0f} | {1000 * r[7]:+5.1f}"
        )
    if rows:
        m = np.median(np.array(rows), axis=0)
        print(
            "median | "
            + " | ".join(f"{1000 * v:+6.1f}" for v in m[1:6])
            + f" | {1000 * m[6]:+4.0f} | {1000 * m[7]:+5.1f}   ({len(rows)} steps)"
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
