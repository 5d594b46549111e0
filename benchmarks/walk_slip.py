"""Walk slip: where and when a loaded sole slides, and against what share of its friction cone.

Runs one walk in MuJoCo (the same simulation and ground truth as benchmarks/walk.py's slip) and splits every
loaded phase of each sole (>= 10 % of the weight, as the gait probe counts it) into its parts:

  landing    the first 40 ms after the sole takes weight (the impact of the new foot)
  taking     the other sole is loaded too and this one took weight last (the weight moving onto it)
  single     the other sole carries less than 10 % (one foot on the ground)
  leaving    both loaded and this sole is the older one (the weight moving off it, push-off)

For each phase whose slip (largest travel from where it was first loaded, the gait probe's figure) passes
``--show-mm`` it prints: which sole, when, how far, in which direction (forward / left in the sole's heading),
how much of the sole's path each part holds, the sole's yaw turn over the phase, and at the fastest-sliding
tick: the tangential / normal force ratio (against the contact's friction coefficient), the load share, the
sole's pitch and roll and its contact count. The summary sums the sliding path over all phases by part.

    python benchmarks/walk_slip.py [--robot default] [--walk 0.3] [--seconds 20] [--seed 0]
        [--terrain uneven|ramp] [--quick]
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import mujoco
import numpy as np
from walk_diagnostic import QUICK_S, run_label, run_walk, walk_parser  # beside this script

from robot_idle.geometry.side import Side
from robot_idle.runtime.loop import TickRecord
from robot_idle.simulation.gait_probe import LOADED_FRACTION
from robot_idle.simulation.mujoco_backend import MujocoSim

LANDING_S = 0.04
PARTS = ("landing", "taking", "single", "leaving")


@dataclass
class SoleTick:
    pos: np.ndarray  # the sole frame's origin (world)
    yaw: float
    pitch: float  # + toe down
    roll: float
    normal_n: float
    tangential_n: np.ndarray  # world xy, the ground's force on the sole
    contacts: int


@dataclass
class Recorder:
    sim: MujocoSim | None = None
    t: list[float] = field(default_factory=list)
    soles: list[dict[Side, SoleTick]] = field(default_factory=list)
    capture_xy: list[np.ndarray] = field(default_factory=list)  # the true capture point, com + v / omega (com height)
    friction: float = math.nan

    def ready(self, sim: MujocoSim) -> None:
        self.sim = sim
        bodies = {sim.robot.feet[s].frame.body_id(sim.model) for s in Side}
        mus = [
            float(sim.model.geom_friction[g, 0]) for g in range(sim.model.ngeom) if sim.model.geom_bodyid[g] in bodies
        ]
        self.friction = min(mus) if mus else math.nan  # MuJoCo takes the larger of the pair: the floor's may be above

    def on_tick(self, tick: TickRecord) -> None:
        sim = self.sim
        if sim is None:
            return
        m, d = sim.model, sim.data
        force = {s: np.zeros(3) for s in Side}
        count = dict.fromkeys(Side, 0)
        body = {sim.robot.feet[s].frame.body_id(m): s for s in Side}
        f6 = np.zeros(6)
        for i in range(d.ncon):
            c = d.contact[i]
            b1, b2 = int(m.geom_bodyid[c.geom1]), int(m.geom_bodyid[c.geom2])
            side = body.get(b1, body.get(b2))
            if side is None or c.efc_address < 0:
                continue
            mujoco.mj_contactForce(m, d, i, f6)
            world = c.frame.reshape(3, 3).T @ f6[:3]
            if world[2] < 0:  # the force on whichever geom: turned to the ground's push on the sole
                world = -world
            force[side] += world
            count[side] += 1
        soles = {}
        for s in Side:
            pos, rot = sim.robot.feet[s].frame.pose(d)
            soles[s] = SoleTick(
                pos=np.asarray(pos, dtype=float).copy(),
                yaw=math.atan2(rot[1, 0], rot[0, 0]),
                pitch=math.asin(max(-1.0, min(1.0, -float(rot[2, 0])))),
                roll=math.atan2(float(rot[2, 1]), float(rot[2, 2])),
                normal_n=float(force[s][2]),
                tangential_n=force[s][:2].copy(),
                contacts=count[s],
            )
        truth = sim.truth()
        omega = math.sqrt(9.81 / max(float(truth.com_pos_m[2]), 1e-3))
        self.t.append(float(d.time))
        self.soles.append(soles)
        self.capture_xy.append(truth.com_pos_m[:2] + truth.com_vel_m_s[:2] / omega)


@dataclass
class Phase:
    side: Side
    t0: float
    t1: float
    slip_m: float
    at_s: float
    direction: np.ndarray  # the slip's forward / left share in the sole's heading at load
    path_by_part: dict[str, float]
    yaw_turn_rad: float
    capture_at_load: np.ndarray  # the true capture point from the sole's centre at load (forward, left)
    few_contacts_share: float  # share of the loaded ticks the sole touched on at most 2 points (an edge or corner)
    fastest: dict[str, float]


def _part(i: int, i0: int, t: list[float], own: float, other: float, other_since: int | None, thr: float) -> str:
    if t[i] - t[i0] < LANDING_S:
        return "landing"
    if other < thr:
        return "single"
    return "taking" if other_since is not None and other_since < i0 else "leaving"


def phases(rec: Recorder, weight_n: float, from_s: float) -> list[Phase]:
    thr = LOADED_FRACTION * weight_n
    out: list[Phase] = []
    n = len(rec.t)
    for side in Side:
        other = side.other
        i = 0
        while i < n:
            if rec.soles[i][side].normal_n < thr:
                i += 1
                continue
            i0 = i
            while i < n and rec.soles[i][side].normal_n >= thr:
                i += 1
            i1 = i - 1
            if rec.t[i0] < from_s or i1 <= i0:
                continue
            # Since when has the other sole been loaded (continuously) at the start of this phase?
            k = i0
            while k > 0 and rec.soles[k - 1][other].normal_n >= thr:
                k -= 1
            other_since: int | None = k if rec.soles[i0][other].normal_n >= thr else None
            anchor = rec.soles[i0][side].pos[:2]
            travel = [float(np.linalg.norm(rec.soles[j][side].pos[:2] - anchor)) for j in range(i0, i1 + 1)]
            jmax = int(np.argmax(travel))
            path = dict.fromkeys(PARTS, 0.0)
            best, best_j = -1.0, i0
            for j in range(i0 + 1, i1 + 1):
                step = float(np.linalg.norm(rec.soles[j][side].pos[:2] - rec.soles[j - 1][side].pos[:2]))
                o = rec.soles[j][other].normal_n
                if o < thr:
                    other_since = None
                elif other_since is None:
                    other_since = j  # the other sole landed during this phase: it is the newer one
                path[_part(j, i0, rec.t, rec.soles[j][side].normal_n, o, other_since, thr)] += step
                if step > best:
                    best, best_j = step, j
            yaw0 = rec.soles[i0][side].yaw
            heading = np.array([math.cos(yaw0), math.sin(yaw0)])
            left = np.array([-heading[1], heading[0]])
            d = rec.soles[i0 + jmax][side].pos[:2] - anchor
            sj = rec.soles[best_j][side]
            ft = float(np.linalg.norm(sj.tangential_n))
            xi = rec.capture_xy[i0] - anchor
            few = sum(rec.soles[j][side].contacts <= 2 for j in range(i0, i1 + 1)) / (i1 - i0 + 1)
            out.append(
                Phase(
                    side=side,
                    t0=rec.t[i0],
                    t1=rec.t[i1],
                    slip_m=travel[jmax],
                    at_s=rec.t[i0 + jmax],
                    direction=np.array([float(d @ heading), float(d @ left)]),
                    path_by_part=path,
                    yaw_turn_rad=math.remainder(rec.soles[i1][side].yaw - yaw0, 2 * math.pi),
                    capture_at_load=np.array([float(xi @ heading), float(xi @ left)]),
                    few_contacts_share=few,
                    fastest={
                        "t": rec.t[best_j],
                        "speed_mm_s": 1000.0 * best / max(rec.t[best_j] - rec.t[best_j - 1], 1e-9),
                        "ft_over_fn": ft / max(sj.normal_n, 1e-9),
                        "load_share": sj.normal_n / weight_n,
                        "other_share": rec.soles[best_j][other].normal_n / weight_n,
                        "pitch_deg": math.degrees(sj.pitch),
                        "roll_deg": math.degrees(sj.roll),
                        "contacts": float(sj.contacts),
                        "since_load_ms": 1000.0 * (rec.t[best_j] - rec.t[i0]),
                        "before_unload_ms": 1000.0 * (rec.t[i1] - rec.t[best_j]),
                    },
                )
            )
    return sorted(out, key=lambda p: p.t0)


def main() -> int:
    ap = walk_parser(__doc__.splitlines()[0], walk="0.3", seconds=20.0)
    ap.add_argument("--from-s", type=float, default=3.0, help="phases loaded before this are left out (the start)")
    ap.add_argument("--show-mm", type=float, default=2.0, help="print the phases that slide at least this far")
    args = ap.parse_args()
    seconds = QUICK_S if args.quick else args.seconds
    if seconds <= args.from_s:
        ap.error(f"--seconds {seconds:g}: must be beyond --from-s {args.from_s:g}")
    rec = Recorder()
    outcome = run_walk(args, seconds, rec, rec.ready)
    if rec.sim is None or not rec.t:
        raise SystemExit("walk_slip: the run produced no ticks")
    report = outcome.report
    weight = rec.sim.robot_mass_kg * 9.81
    found = phases(rec, weight, args.from_s)
    fell = f"fell at {report.fall_time:.2f} s" if report.fell and report.fall_time is not None else "no fall"
    worst = max((p.slip_m for p in found), default=0.0)
    print(
        f"{run_label(args)}, {seconds:g} s, {fell}; friction coefficient of the soles "
        f"{rec.friction:.2f}; {len(found)} loaded phases from {args.from_s:g} s, largest slip {1000 * worst:.1f} mm"
    )
    print(
        "  side   t0-t1 s      slip mm at ms | fwd/left mm | path mm: landing taking single leaving | yaw deg | "
        "xi at load mm | <=2 contacts | "
        "fastest: ms in / before end, mm/s, Ft/Fn, load, other, pitch, roll, contacts"
    )
    for p in found:
        if p.slip_m < args.show_mm / 1000.0:
            continue
        f = p.fastest
        print(
            f"  {p.side.value:5s} {p.t0:6.2f}-{p.t1:5.2f} {1000 * p.slip_m:6.1f} {1000 * (p.at_s - p.t0):5.0f} | "
            f"{1000 * p.direction[0]:+5.1f} {1000 * p.direction[1]:+5.1f} | "
            + " ".join(f"{1000 * p.path_by_part[k]:5.1f}" for k in PARTS)
            + f" | {math.degrees(p.yaw_turn_rad):+5.1f} | {1000 * p.capture_at_load[0]:+5.1f} "
            f"| {100 * p.few_contacts_share:3.0f} % | {f['since_load_ms']:4.0f} / {f['before_unload_ms']:4.0f}, "
            f"{f['speed_mm_s']:5.0f}, {f['ft_over_fn']:4.2f}, {f['load_share']:4.2f}, {f['other_share']:4.2f}, "
            f"{f['pitch_deg']:+5.1f}, {f['roll_deg']:+5.1f}, {f['contacts']:.0f}"
        )
    total = {k: sum(p.path_by_part[k] for p in found) for k in PARTS}
    print("sliding path over all phases, mm: " + ", ".join(f"{k} {1000 * v:.1f}" for k, v in total.items()))
    big = [p for p in found if p.slip_m >= args.show_mm / 1000.0]
    if big:
        by = {k: sum(p.path_by_part[k] for p in big) for k in PARTS}
        print(
            f"  in the {len(big)} phases over {args.show_mm:g} mm: "
            + ", ".join(f"{k} {1000 * v:.1f}" for k, v in by.items())
        )
    small = [p for p in found if p.slip_m < args.show_mm / 1000.0]
    for name, group in (("sliding", big), ("the others", small)):
        if group:
            print(
                f"  {name} ({len(group)}): median slip {1000 * np.median([p.slip_m for p in group]):.1f} mm, yaw turn "
                f"{np.median([abs(math.degrees(p.yaw_turn_rad)) for p in group]):.1f} deg, capture point at load "
                f"{1000 * np.median([p.capture_at_load[0] for p in group]):+.1f} mm from the sole's centre, on <= 2 "
                f"contacts {100 * np.median([p.few_contacts_share for p in group]):.0f} % of the loaded ticks"
            )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
