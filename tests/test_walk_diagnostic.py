"""The walk diagnostics' shared options (benchmarks/walk_diagnostic.py): the walk runs on the ground asked for; the
stall phase diagnostic (benchmarks/walk_stall_phase.py) reads the right servos."""

from __future__ import annotations

import math
import sys
from pathlib import Path

import mujoco
import numpy as np
import pytest

from robot_idle.geometry.side import Side
from robot_idle.runtime.loop import TickRecord
from robot_idle.simulation.mujoco_backend import MujocoSim

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO / "benchmarks"))
from walk_diagnostic import run_walk, walk_parser  # noqa: E402


class _Ticks:
    def __init__(self) -> None:
        self.sim: MujocoSim | None = None
        self.ticks = 0

    def ready(self, sim: MujocoSim) -> None:
        self.sim = sim

    def on_tick(self, tick: TickRecord) -> None:
        self.ticks += 1


def _geom_names(sim: MujocoSim) -> set[str]:
    model = sim.model
    return {mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_GEOM, i) for i in range(model.ngeom)}


def _walked(argv: list[str]) -> _Ticks:
    args = walk_parser("test", walk="0.1", seconds=1.0).parse_args(argv)
    watch = _Ticks()
    run_walk(args, 0.2, watch, watch.ready)
    assert watch.sim is not None and watch.ticks > 0
    return watch


def test_the_diagnostic_walk_runs_on_the_terrain_asked_for() -> None:
    ramp = _walked(["--terrain", "ramp"])
    assert ramp.sim is not None and "ramp" in _geom_names(ramp.sim)
    tiles = _walked(["--terrain", "uneven", "--seed", "2"])
    assert tiles.sim is not None and any(str(n).startswith("tile_") for n in _geom_names(tiles.sim))
    plain = _walked([])
    assert plain.sim is not None and "ramp" not in _geom_names(plain.sim)


def test_an_unknown_terrain_is_refused_by_name(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit):
        walk_parser("test", walk="0.1", seconds=1.0).parse_args(["--terrain", "moon"])
    err = capsys.readouterr().err
    assert "--terrain" in err and "'moon'" in err and "ramp" in err


def test_the_stall_phase_diagnostic_bins_the_legs_servos_by_stance_and_swing() -> None:
    from walk_stall_phase import Recorder, leg_servos

    args = walk_parser("test", walk="0.15", seconds=2.0).parse_args([])
    rec = Recorder()
    run_walk(args, 2.0, rec, rec.ready, rec.behaviour)
    sim = rec.sim
    assert sim is not None
    names = {int(a): n for n, a in zip(sim.robot.joint_names, sim.robot.actuator_ids, strict=True)}
    for side, prefix in ((Side.LEFT, "l_"), (Side.RIGHT, "r_")):
        hip, knee = (names[a] for a in leg_servos(sim, side))
        assert hip.startswith(prefix) and hip.endswith("hip_pitch")
        assert knee.startswith(prefix) and knee.endswith("knee")
    assert len(rec.rows) > 20  # the walk's steps (not its start) were recorded
    for _t, fraction, shares, _pitch, ik_dz in rec.rows:
        assert 0.0 <= fraction < 1.0
        assert shares.shape == (4,) and np.all(shares >= 0.0) and np.all(shares <= 1.0 + 1e-9)
        assert math.isfinite(ik_dz)
