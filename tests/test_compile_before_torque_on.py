"""The compiled kernels compile before the servos are powered, not in the loop's first tick.

A fresh install has no numba cache: each kernel compiles at its first call, seconds in all. In the
loop's first tick that came after torque on, where the watchdog feeder rides through 500 ms and the
servos' bus watchdog then stops them. Here a fresh process, with an empty numba cache of its own,
runs ``alive`` on the real-robot path (the vendor SDK over a pty to the emulated Dynamixel X
servos, at the stance, and the emulated WitMotion IMU, level and still: no physics, which would
let the limp robot fall through the seconds of compiling before torque on), and numba's own
compile events are timed against the run's "bus watchdog armed" line (said right after torque on).

And an install where no numba cache can be written (numba's locators all refuse; here by numba's
own NUMBA_CACHE_LOCATOR_CLASSES) still imports and runs, compiling without a cache.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

from bus_support import DYNAMIXEL_FILE

from robot_idle.app.run_hardware import HardwareOptions, assemble
from robot_idle.app.walk_command import ConstantCommand
from robot_idle.pipeline.control.footsteps import WalkCommand

TESTS = Path(__file__).resolve().parent

_FIRST_RUN = r"""
import json, sys, time
sys.path.insert(0, sys.argv[1])
from pathlib import Path
from numba.core import event
from bus_support import DYNAMIXEL_FILE, emulator_for, load_for_tests, write_hardware
from robot_idle.app.run_hardware import HardwareOptions, run_on_hardware
from robot_idle.emulator.witmotion import WitMotionEmulator, level_and_still
from robot_idle.robot.model import RobotModel

class Compiles(event.Listener):
    def __init__(self):
        self.started = []
    def on_start(self, ev):
        self.started.append((time.monotonic(), ev.data["dispatcher"].py_func.__qualname__))
    def on_end(self, ev):
        pass

tmp = Path(sys.argv[2])
robot = RobotModel.load("default")
hw = load_for_tests(DYNAMIXEL_FILE)  # the shipped 100 ms bus watchdog, 500 ms ride-through
said = []
compiles = Compiles()
event.register("numba:compile", compiles)
with emulator_for(hw, DYNAMIXEL_FILE, robot, q_rad=robot.stance_rad) as bus:
    with WitMotionEmulator(sample=level_and_still) as imu:
        path = write_hardware(
            tmp, DYNAMIXEL_FILE, imu={"kind": "witmotion", "port": imu.device_path, "max_age_s": 0.5},
            startup={"stance_move_s": 0.3}, shutdown={"rest_move_s": 0.3},
        )
        options = HardwareOptions(hardware=path, port=bus.port, seconds=1.0, behaviour="alive")
        result = run_on_hardware(options, say=lambda m: said.append((time.monotonic(), m)))
armed = [t for t, m in said if m.startswith("bus watchdog armed")]
print(json.dumps({
    "outcome": result.outcome.name, "message": result.message, "ticks": result.ticks,
    "lapses": result.bus_stats.watchdog_lapses, "rearms": result.bus_stats.watchdog_rearms,
    "armed": armed, "compiles": compiles.started,
}))
"""


def _fresh_process(script: str, *args: str, **env: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-c", script, *args],
        env={**os.environ, **env},
        capture_output=True,
        text=True,
        timeout=600,
        cwd=TESTS,
    )


def test_a_first_run_compiles_before_torque_on_and_the_watchdog_never_lapses(tmp_path) -> None:
    run = _fresh_process(_FIRST_RUN, str(TESTS), str(tmp_path), NUMBA_CACHE_DIR=str(tmp_path / "numba-cache"))
    assert run.returncode == 0, run.stderr[-3000:]
    out = json.loads(run.stdout.strip().splitlines()[-1])
    assert out["outcome"] == "COMPLETED", out["message"]
    assert out["ticks"] > 0 and len(out["armed"]) == 1
    torque_on = out["armed"][0]
    # The empty cache made this process compile the kernels (else the check below would show nothing).
    assert len(out["compiles"]) >= 10
    late = [name for t, name in out["compiles"] if t > torque_on]
    assert late == [], f"compiled after torque on: {late}"
    assert out["lapses"] == 0  # the servos' watchdog never ran out


_NO_CACHE = r"""
import sys
from robot_idle.app.simulate import SimOptions, run_simulation
outcome = run_simulation(SimOptions(robot="default", seconds=0.2, behaviour="alive"))
print(outcome.report.ticks, outcome.report.fell)
"""


def test_an_install_where_no_numba_cache_can_be_written_still_runs() -> None:
    # IPythonCacheLocator only takes functions typed at an IPython prompt: no locator is left for
    # the package's files, as on a read-only install whose user has no writable home.
    run = _fresh_process(_NO_CACHE, NUMBA_CACHE_LOCATOR_CLASSES="IPythonCacheLocator")
    assert run.returncode == 0, run.stderr[-3000:]
    assert run.stdout.split() == ["20", "False"]
    assert "no writable cache directory for the compiled kernels" in run.stderr
    assert "set NUMBA_CACHE_DIR" in run.stderr
    assert "compiled the control stack's kernels in" in run.stderr  # before the loop, and said


def test_the_dry_tick_leaves_a_walk_commands_clock_to_the_loop() -> None:
    """A walk command counts its time from its first query, which must be the loop's first tick (on a
    robot the clock has run since boot): the dry tick's copy of the behaviour walks on a command of its own."""
    command = ConstantCommand(WalkCommand(0.1), start_s=1.0)
    assemble(HardwareOptions(hardware=DYNAMIXEL_FILE, imu_off=True, walk=command), say=lambda _m: None)
    assert command(5000.0) == WalkCommand()  # the first query: 0 s in, before the start
    assert command(5001.5) == WalkCommand(0.1)
