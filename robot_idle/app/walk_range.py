"""The walking range measured on a robot's own simulation (``robot-idle walk-range``).

The gait works its range out from the robot's dimensions and servos (``WalkController.gait_range``), with shares
and powers fitted on the robots it was measured on; a robot of other proportions can fall inside it (a 2:1 geared
knee fell at its range's top in every direction, docs/walking.md, "Known limits"). This walks the robot in
simulation, in each direction, at shares of the gait's top found by bisection, and keeps the fastest that every
seed walked without a fall or a loaded sole sliding past the limit. Written into the robot's description
(``walk_range``), it caps the gait's range from then on, in simulation and on the servos alike.

The edge need not be monotone in the speed (a slower gait can land a step worse): the bisection finds a speed that
walked and one above it that did not, not a guarantee for every speed below.
"""

from __future__ import annotations

import contextlib
import dataclasses
import math
import os
import re
import tempfile
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from enum import Enum
from pathlib import Path

from robot_idle.app.simulate import SimOptions, run_simulation, walking_controller
from robot_idle.app.walk_command import ConstantCommand
from robot_idle.errors import ConfigError
from robot_idle.pipeline.control.footsteps import WalkCommand
from robot_idle.pipeline.control.walk import WalkController
from robot_idle.robot.description import WalkRange, resolve_robot_path
from robot_idle.runtime.behaviour import Behaviour
from robot_idle.runtime.loop import TickRecord
from robot_idle.simulation.gait_probe import GaitProbe
from robot_idle.simulation.mujoco_backend import MujocoSim

START_S = 1.0  # the walk starts after a second standing, as `--walk` does


class Direction(Enum):
    FORWARD = "forward"
    BACKWARD = "backward"
    LEFT = "left"
    RIGHT = "right"
    TURN_LEFT = "turn-left"
    TURN_RIGHT = "turn-right"


# Each direction's command per unit of speed, and which of the gait range's four figures is its top.
_UNIT: dict[Direction, tuple[tuple[float, float, float], int]] = {
    Direction.FORWARD: ((1.0, 0.0, 0.0), 0),
    Direction.BACKWARD: ((-1.0, 0.0, 0.0), 1),
    Direction.LEFT: ((0.0, 1.0, 0.0), 2),
    Direction.RIGHT: ((0.0, -1.0, 0.0), 2),
    Direction.TURN_LEFT: ((0.0, 0.0, 1.0), 3),
    Direction.TURN_RIGHT: ((0.0, 0.0, -1.0), 3),
}


@dataclass(frozen=True)
class RangeSearch:
    robot: str  # a shipped robot's name or a path to its description
    seconds: float = 8.0  # simulated per trial, the walk from START_S on
    seeds: tuple[int, ...] = (0, 1)
    bisections: int = 4  # halvings of the share of the gait's top; the least share tried is 2^-bisections
    max_slip_mm: float = 3.0  # a loaded sole sliding further fails the trial (the walking goal's figure)
    mood: str | None = None  # the gestures' default mood

    def __post_init__(self) -> None:
        if not self.seconds > START_S + 1.0:
            raise ConfigError("--seconds", str(self.seconds), f"must leave the walk at least 1 s after {START_S:g} s")
        if not self.seeds:
            raise ConfigError("--seeds", "", "needs at least one seed")
        if not 1 <= self.bisections <= 12:
            raise ConfigError("--bisections", str(self.bisections), "must be 1 to 12")
        if not self.max_slip_mm > 0.0:
            raise ConfigError("--max-slip-mm", str(self.max_slip_mm), "must be positive")


@dataclass(frozen=True)
class Trial:
    direction: Direction
    speed: float  # m/s, or rad/s turning
    seed: int
    fell: bool
    slip_mm: float
    walked_command: WalkCommand  # what the gait followed at the end: the command asked, inside the gait's range

    def walked(self, max_slip_mm: float) -> bool:
        return not self.fell and self.slip_mm <= max_slip_mm


@dataclass(frozen=True)
class DirectionEdge:
    direction: Direction
    gait_top: float  # the gait's own top in this direction
    walked: float  # the fastest speed every seed walked (0: none tried)
    failed: float | None  # the slowest speed tried that a seed did not (None: the gait's top walked)


@dataclass(frozen=True)
class RangeResult:
    gait_tops: tuple[float, float, float, float]  # the gait's own range: forward, backward, sideways, turning
    edges: tuple[DirectionEdge, ...]  # of the directions measured
    trials: tuple[Trial, ...]

    def walk_range(self, previous: WalkRange | None = None) -> WalkRange:
        """The range to write: left and right (and the two turns) as the lesser of the two. A figure none of whose
        directions was measured keeps ``previous``'s (a range written before), else the gait's own top."""
        tops = self.gait_tops

        def walked(directions: tuple[Direction, ...], index: int, kept: float | None) -> float:
            edges = [e.walked for e in self.edges if e.direction in directions]
            if edges:
                return min(edges)
            return kept if kept is not None else tops[index]

        return WalkRange(
            forward_m_s=walked((Direction.FORWARD,), 0, previous.forward_m_s if previous else None),
            backward_m_s=walked((Direction.BACKWARD,), 1, previous.backward_m_s if previous else None),
            sideways_m_s=walked((Direction.LEFT, Direction.RIGHT), 2, previous.sideways_m_s if previous else None),
            turn_rad_s=walked(
                (Direction.TURN_LEFT, Direction.TURN_RIGHT), 3, previous.turn_rad_s if previous else None
            ),
        )


def gait_range(search: RangeSearch) -> tuple[float, float, float, float]:
    """The gait's own range for the robot and mood (forward, backward, sideways m/s, turning rad/s), read off the
    walking controller of a run of one tick."""
    behaviours: list[Behaviour] = []
    run_simulation(
        SimOptions(robot=search.robot, seconds=0.01, mood=search.mood, walk=ConstantCommand(WalkCommand())),
        on_behaviour=behaviours.append,
    )
    return _walking(behaviours[0]).gait_range()


def _walking(behaviour: Behaviour) -> WalkController:
    walk = walking_controller(behaviour)
    if walk is None:
        raise TypeError(f"a walking run made a {type(behaviour).__name__}, not a walking behaviour")
    return walk


# The block: its key at the top level and the indented lines under it.
_BLOCK = re.compile(r"^walk_range:.*\n(?:[ \t]+.*\n)*", re.MULTILINE)


@contextlib.contextmanager
def _gait_range_only(description: Path) -> Iterator[Path]:
    """The description without a ``walk_range`` it has (a copy beside it, so that its relative paths hold, removed
    after): trials past a range measured before must walk what they ask, not be clipped to the old figures."""
    text = description.read_text()
    if not _BLOCK.search(text):
        yield description
        return
    handle, name = tempfile.mkstemp(prefix=".walk-range-", suffix=".yaml", dir=description.parent)
    try:
        with os.fdopen(handle, "w") as copy:
            copy.write(_BLOCK.sub("", text, count=1))
        yield Path(name)
    finally:
        os.unlink(name)


class _Probe:
    """A GaitProbe on the run's simulator, made once the simulator is (it reads its truth every tick)."""

    def __init__(self) -> None:
        self.probe: GaitProbe | None = None

    def ready(self, sim: MujocoSim) -> None:
        self.probe = GaitProbe(sim)

    def on_tick(self, tick: TickRecord) -> None:
        if self.probe is not None:
            self.probe.on_tick(tick)


def trial(search: RangeSearch, direction: Direction, speed: float, seed: int) -> Trial:
    """One walk at ``speed`` in ``direction``: did it fall, and how far did a loaded sole slide."""
    (ux, uy, uz), _ = _UNIT[direction]
    watch = _Probe()
    behaviours: list[Behaviour] = []
    out = run_simulation(
        SimOptions(
            robot=search.robot,
            seconds=search.seconds,
            seed=seed,
            mood=search.mood,
            walk=ConstantCommand(WalkCommand(ux * speed, uy * speed, uz * speed), start_s=START_S),
        ),
        extra_observers=(watch,),
        on_sim_ready=watch.ready,
        on_behaviour=behaviours.append,
    )
    slip_m = watch.probe.max_slip_m if watch.probe is not None else math.inf
    return Trial(direction, speed, seed, out.report.fell, 1000.0 * slip_m, _walking(behaviours[0]).command)


def measure(
    search: RangeSearch,
    directions: tuple[Direction, ...] = tuple(Direction),
    progress: Callable[[Trial], None] = lambda _t: None,
) -> RangeResult:
    """Each direction's edge: the gait's top first; where a seed fails there, bisection on the share of it. A
    ``walk_range`` the description has already is left out of the trials (it would clip them)."""
    with _gait_range_only(resolve_robot_path(search.robot)) as trial_robot:
        return _measure(dataclasses.replace(search, robot=str(trial_robot)), directions, progress)


def _measure(search: RangeSearch, directions: tuple[Direction, ...], progress: Callable[[Trial], None]) -> RangeResult:
    tops = gait_range(search)
    trials: list[Trial] = []

    def walks(direction: Direction, speed: float) -> bool:
        for seed in search.seeds:  # the first seed that fails decides
            t = trial(search, direction, speed, seed)
            trials.append(t)
            progress(t)
            if not t.walked(search.max_slip_mm):
                return False
        return True

    edges = []
    for direction in directions:
        top = tops[_UNIT[direction][1]]
        if top <= 0.0 or walks(direction, top):
            edges.append(DirectionEdge(direction, top, top, None))
            continue
        low, high = 0.0, 1.0
        for _ in range(search.bisections):
            share = 0.5 * (low + high)
            if walks(direction, share * top):
                low = share
            else:
                high = share
        edges.append(DirectionEdge(direction, top, low * top, high * top))
    return RangeResult(tops, tuple(edges), tuple(trials))


def _down(value: float) -> float:
    """Rounded down to the four decimals written: the file never says more than was walked."""
    return math.floor(value * 1e4) / 1e4


def write_walk_range(description: Path, measured: WalkRange, how: str) -> None:
    """Put ``walk_range`` into the robot description at ``description``, replacing one it has; the rest of the
    file (its comments too) is left as it is."""
    text = description.read_text()
    block = (
        f"walk_range:                   # measured: {how}\n"
        f"  forward_m_s: {_down(measured.forward_m_s):.4f}\n"
        f"  backward_m_s: {_down(measured.backward_m_s):.4f}\n"
        f"  sideways_m_s: {_down(measured.sideways_m_s):.4f}\n"
        f"  turn_rad_s: {_down(measured.turn_rad_s):.4f}\n"
    )
    if _BLOCK.search(text):
        text = _BLOCK.sub(lambda _m: block, text, count=1)
    else:
        text = text + ("" if text.endswith("\n") else "\n") + "\n" + block
    description.write_text(text)
