"""The hardware path's CPU per tick: ``robot-idle run`` against ``robot-idle emulate``.

Definition (as for the control tick in benchmarks/tick.py: process CPU, differences):

    hardware-path CPU per tick = [CPU(run, long) - CPU(run, short)] / [ticks(long) - ticks(short)]

each term the CPU time (user + system) of a fresh ``robot-idle run --behaviour hold`` process,
taken from the kernel when it exits (``wait4``: that process alone, not the emulator), against a
fresh ``robot-idle emulate`` (servos coupled to MuJoCo in real time, the file's IMU emulated
too) in its own process. ``hold`` keeps the stance: what is left is the hardware path (bus
reads and writes through the vendor SDK, the IMU, the loop, the safety filter, monitoring);
start-up and the start and rest moves cancel in the difference. The emulator's own CPU over
the same runs is printed beside it, measured apart (``/proc/<pid>/stat``), to show it is not
in the figure.

With ``--compare DIR`` the same runs are made, interleaved, with the host side (``run``)
from DIR (a checkout of another commit): its code and its data, robots and behaviour settings
(benchmarks/checkout_child.py); the emulator and the hardware file are always this checkout's,
so both talk to the same servos (DIR's copy leaves out the bus keys at this checkout's defaults, so a
checkout older than a key reads it). Medians over ``--repeats``.

    python benchmarks/hardware_tick.py [--robot default] [--bus dynamixel|feetech|both] [--compare DIR]
    python benchmarks/hardware_tick.py --quick     # 6 s - 2 s, one repeat, both buses
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import yaml

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(Path(__file__).resolve().parent))

from checkout_child import child_env, python_command  # noqa: E402
from hardware_for import hardware_for_robot, robot_reference  # noqa: E402

from robot_idle.bus.hardware_file import BusConfig  # noqa: E402

BUSES = {"dynamixel": "default_dynamixel.yaml", "feetech": "default_feetech.yaml"}
# The emulator is Python and MuJoCo in another process on the same cores: on a busy host its
# replies can take longer than a real servo's. A longer status timeout keeps those from being
# counted missing (and retried, which would add traffic), or a start-up ping from being
# refused; waiting costs no CPU either way, and retries only happen when a reply is late.
STATUS_TIMEOUT_MS = 100.0
RETRIES = 3
IMU_MAX_AGE_S = 1.0  # the emulated IMU's samples come late too when the host is busy
_TICKS = os.sysconf("SC_CLK_TCK")


@dataclass(frozen=True)
class RunCost:
    """One ``run`` process against one emulator."""

    cpu_s: float  # the run process, from wait4
    ticks: int
    emulator_cpu_s: float  # the emulator process over the run's lifetime
    outcome: str


def proc_cpu_s(pid: int) -> float:
    with open(f"/proc/{pid}/stat", encoding="ascii") as f:
        fields = f.read().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / _TICKS  # utime, stime


def start_emulator(hardware: Path, rehearsal: Path, extra: tuple[str, ...] = ()) -> subprocess.Popen[str]:
    """``robot-idle emulate`` of this checkout for ``hardware``, once it wrote ``rehearsal``
    (the file with its ports, for ``run``); ``extra``: more of its options."""
    process = subprocess.Popen(
        python_command(REPO, "-m", "robot_idle.cli", "emulate", "--hardware", str(hardware))
        + ["--write-hardware", str(rehearsal), *extra],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env=child_env(REPO),
        cwd="/",
    )
    assert process.stdout is not None and process.stderr is not None
    port = process.stdout.readline().strip()
    # The rehearsal file is written after the ports are known; its note on stderr says so.
    for line in process.stderr:
        if "wrote" in line:
            break
    if not port.startswith("/dev/") or not rehearsal.exists():
        process.kill()
        raise RuntimeError(f"emulator did not start (printed {port!r})")
    return process


def run_once(code_dir: Path, hardware: Path, seconds: float, workdir: Path, attempts: int = 3) -> RunCost:
    """A fresh emulator and a fresh ``run --behaviour hold`` of ``seconds`` against it; a start
    refused because the emulator (starved by the host) missed replies to the start-up ping is
    tried again with a fresh pair, up to ``attempts`` times."""
    for attempt in range(attempts):
        try:
            return _run_pair(code_dir, hardware, seconds, workdir)
        except StartRefusedError:
            if attempt == attempts - 1:
                raise
    raise AssertionError("unreachable")


class StartRefusedError(RuntimeError):
    pass


def without_defaults(rehearsal: Path) -> None:
    """Leave out the ``bus`` keys that are at this checkout's defaults, so that a compare checkout older than a key
    reads the file (its own default then applies; the key did not exist for it)."""
    data = yaml.safe_load(rehearsal.read_text())
    defaults = {name: field.default for name, field in BusConfig.model_fields.items() if not field.is_required()}
    data["bus"] = {key: value for key, value in data["bus"].items() if key not in defaults or value != defaults[key]}
    rehearsal.write_text(yaml.safe_dump(data, sort_keys=False))


def _run_pair(code_dir: Path, hardware: Path, seconds: float, workdir: Path) -> RunCost:
    rehearsal = workdir / "rehearsal.yaml"
    report = workdir / "report.json"
    for stale in (rehearsal, report):
        stale.unlink(missing_ok=True)
    emulator = start_emulator(hardware, rehearsal)
    if code_dir.resolve() != REPO.resolve():
        without_defaults(rehearsal)
    try:
        emulator_cpu0 = proc_cpu_s(emulator.pid)
        with open(workdir / "run.log", "w", encoding="utf-8") as log:
            run = subprocess.Popen(
                python_command(code_dir, "-m", "robot_idle.cli", "run", "--hardware", str(rehearsal))
                + ["--behaviour", "hold", "--seconds", str(seconds), "--report", str(report)],
                stdout=log,
                stderr=subprocess.STDOUT,
                env=child_env(code_dir),
                cwd="/",  # the checkout's code and data, nothing else by accident
            )
            _, status, usage = os.wait4(run.pid, 0)
            run.returncode = os.waitstatus_to_exitcode(status)
        emulator_cpu = proc_cpu_s(emulator.pid) - emulator_cpu0
    finally:
        emulator.terminate()
        emulator.communicate(timeout=30)
    if not report.exists():
        raise RuntimeError(f"run exited {run.returncode} without a report: {(workdir / 'run.log').read_text()[-2000:]}")
    data = json.loads(report.read_text())
    if data["outcome"] == "start_refused":
        raise StartRefusedError(data["message"])
    if data["outcome"] != "completed":
        raise RuntimeError(f"run ({code_dir}, {hardware.name}) ended {data['outcome']}: {data['message']}")
    return RunCost(usage.ru_utime + usage.ru_stime, int(data["ticks"]), emulator_cpu, data["outcome"])


@dataclass(frozen=True)
class PathCost:
    """The hardware path's CPU per tick from one long and one short run."""

    cpu_us_per_tick: float
    emulator_cpu_us_per_tick: float
    ticks_per_s: float  # of the long run (the loop's rate; 100 Hz when it keeps up)
    outcomes: tuple[str, str]


def one_repeat(code_dir: Path, hardware: Path, long_s: float, short_s: float, workdir: Path) -> PathCost:
    long = run_once(code_dir, hardware, long_s, workdir)
    short = run_once(code_dir, hardware, short_s, workdir)
    ticks = long.ticks - short.ticks
    return PathCost(
        cpu_us_per_tick=(long.cpu_s - short.cpu_s) / ticks * 1e6,
        emulator_cpu_us_per_tick=(long.emulator_cpu_s - short.emulator_cpu_s) / ticks * 1e6,
        ticks_per_s=long.ticks / long_s,
        outcomes=(long.outcome, short.outcome),
    )


def measure(
    robot: str, buses: list[str], variants: dict[str, Path], long_s: float, short_s: float, repeats: int
) -> dict[str, dict[str, list[PathCost]]]:
    """bus -> variant -> one PathCost per repeat, the variants interleaved."""
    rows: dict[str, dict[str, list[PathCost]]] = {bus: {name: [] for name in variants} for bus in buses}
    with tempfile.TemporaryDirectory() as tmp:
        workdir = Path(tmp)
        for bus in buses:
            hardware = hardware_for_robot(
                REPO / "hardware" / BUSES[bus],
                robot_reference(robot),
                workdir / f"{bus}.yaml",
                changes={
                    "bus": {"status_timeout_ms": STATUS_TIMEOUT_MS, "retries": RETRIES},
                    "imu": {"max_age_s": IMU_MAX_AGE_S},
                },
            )
            for _ in range(repeats):
                for name, code in variants.items():
                    rows[bus][name].append(one_repeat(code, hardware, long_s, short_s, workdir))
    return rows


def print_table(rows: dict[str, dict[str, list[PathCost]]], long_s: float, short_s: float) -> None:
    names = list(next(iter(rows.values())))
    print(
        f"hardware path: robot-idle run --behaviour hold against robot-idle emulate; process CPU per tick from "
        f"({long_s:g} s - {short_s:g} s) runs, median of {len(next(iter(next(iter(rows.values())).values())))}"
    )
    print(f"{'':<40}" + "".join(f"{n:>14}" for n in names))
    for bus, by_name in rows.items():
        lines = (
            ("run CPU us per tick", "cpu_us_per_tick", "{:.0f}"),
            ("  emulator CPU us per tick (apart)", "emulator_cpu_us_per_tick", "{:.0f}"),
            ("  ticks per s (long run)", "ticks_per_s", "{:.1f}"),
        )
        print(bus)
        for label, key, fmt in lines:
            cells = "".join(f"{fmt.format(statistics.median(getattr(c, key) for c in by_name[n])):>14}" for n in names)
            print(f"  {label:<38}" + cells)
        per_repeat = "; ".join(f"{n}: {[round(c.cpu_us_per_tick) for c in by_name[n]]}" for n in names)
        print(f"  run CPU us per tick, per repeat: {per_repeat}")
        ended = {o for n in names for c in by_name[n] for o in c.outcomes}
        if ended != {"completed"}:
            print(f"  note: runs ended {sorted(ended)}")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--hardware-bus",
        choices=(*BUSES, "both", "none"),
        default="both",
        help="which shipped bus file the hardware path is measured on (none: skip it)",
    )
    parser.add_argument("--hardware-long", type=float, default=25.0, help="seconds of the long hardware run")
    parser.add_argument("--hardware-short", type=float, default=5.0, help="seconds of the short hardware run")
    parser.add_argument("--hardware-repeats", type=int, default=2)


def report(args: argparse.Namespace, compare: Path | None, quick: bool) -> dict[str, Any]:
    """Measure and print the hardware-path table (the JSON rows are returned)."""
    if args.hardware_bus == "none":
        return {}
    long_s, short_s, repeats = (
        (6.0, 2.0, 1) if quick else (args.hardware_long, args.hardware_short, args.hardware_repeats)
    )
    buses = list(BUSES) if args.hardware_bus == "both" else [args.hardware_bus]
    variants = {"this": REPO} if compare is None else {"compare": compare.resolve(), "this": REPO}
    rows = measure(args.robot, buses, variants, long_s, short_s, repeats)
    if not args.json:
        print_table(rows, long_s, short_s)
    return {bus: {name: [asdict(c) for c in costs] for name, costs in by.items()} for bus, by in rows.items()}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--robot", default="default")
    parser.add_argument("--compare", type=Path, default=None, help="another checkout's run, measured interleaved")
    parser.add_argument("--quick", action="store_true", help="6 s - 2 s, one repeat")
    parser.add_argument("--json", action="store_true")
    add_arguments(parser)
    args = parser.parse_args()
    rows = report(args, args.compare, args.quick)
    if args.json:
        print(json.dumps(rows, indent=2))


if __name__ == "__main__":
    main()
