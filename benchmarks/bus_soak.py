"""Soak on the real-robot path: ``robot-idle run`` for minutes against a coupled emulator that
drops and corrupts status packets at random.

``robot-idle emulate`` (servos coupled to MuJoCo in real time, the file's IMU emulated) runs with
``--drop-rate`` and ``--corrupt-rate`` (1 % each by default, every status packet of every servo,
seeded) in its own process; ``robot-idle run --behaviour alive`` at the loop's 100 Hz against it,
in another, as on a robot: SDK, bus, retries, monitoring, watchdog, safety, the whole stack.
Measured: how the run ended (it must not stop), its ticks and rate, and every fault: what the
emulator spoilt (dropped, corrupted, and the status frames that made: one per Fast Sync Read
frame however many pieces) against what the host counted failed as it happened (before
retries: ``bus.failed_status`` in the run's report), what retries saved, and what was left
missing. A reply the starved emulator sent after the host's timeout is one failure more on the
host's side than the emulator injected; its bytes are counted (``late_rx_bytes``), so the
check is: host failures == frames spoilt when no reply came late, >= otherwise.

The hardware file is the shipped one for the robot (``benchmarks/hardware_for.py``): status
timeout, retries, read mode, watchdog and miss limit as shipped (a dropped reply costs the
status timeout, as on a real bus), only the IMU's allowed age is that of
``benchmarks/hardware_tick.py`` (the emulated IMU is Python on the same cores as everything else).

    nice python benchmarks/bus_soak.py [--minutes 10] [--bus dynamixel|feetech] [--drop 0.01 --corrupt 0.01]
    python benchmarks/bus_soak.py --quick      # 20 s
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
from dataclasses import asdict, dataclass
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from hardware_for import hardware_for_robot, robot_reference
from hardware_tick import BUSES, IMU_MAX_AGE_S, REPO, env_for, start_emulator

START_ATTEMPTS = 3


@dataclass(frozen=True)
class SoakResult:
    bus: str
    seconds: float
    behaviour: str
    drop_rate: float
    corrupt_rate: float
    outcome: str
    exit_status: int
    message: str
    ticks: int
    ticks_per_s: float
    overruns: int
    skipped_slots: int
    read_mode: str
    status_frames: int  # status frames the emulator sent or would have sent
    dropped: int
    corrupted: int
    frames_spoilt: int
    host_missing_seen: int
    host_corrupt_seen: int
    late_rx_bytes: int
    retries: int
    fast_read_fallbacks: int
    left_missing: int  # per joint and tick, after retries (the last position stood in)
    corrupt_counted: int  # the report's per-joint corrupt counts
    watchdog_feeds: int
    watchdog_rearms: int
    max_rss_mib: float

    @property
    def host_seen(self) -> int:
        return self.host_missing_seen + self.host_corrupt_seen

    @property
    def every_fault_counted(self) -> bool:
        if self.late_rx_bytes == 0:
            return self.host_seen == self.frames_spoilt
        return self.host_seen >= self.frames_spoilt


def soak(args: argparse.Namespace, seconds: float, workdir: Path) -> SoakResult:
    hardware = hardware_for_robot(
        REPO / "hardware" / BUSES[args.bus],
        robot_reference(args.robot),
        workdir / f"{args.bus}.yaml",
        changes={"imu": {"max_age_s": IMU_MAX_AGE_S}},
    )
    rehearsal, counters, report = workdir / "rehearsal.yaml", workdir / "counters.json", workdir / "report.json"
    faults = ("--drop-rate", str(args.drop), "--corrupt-rate", str(args.corrupt), "--fault-seed", str(args.seed))
    emulator = start_emulator(hardware, rehearsal, ("--counters", str(counters), *faults))
    try:
        with open(workdir / "run.log", "w", encoding="utf-8") as log:
            run = subprocess.Popen(
                [sys.executable, "-m", "robot_idle.cli", "run", "--hardware", str(rehearsal)]
                + ["--behaviour", args.behaviour, "--seconds", str(seconds), "--report", str(report)]
                + ["--seed", str(args.seed)],
                stdout=log,
                stderr=subprocess.STDOUT,
                env=env_for(REPO),
                cwd="/",
            )
            _, status, usage = os.wait4(run.pid, 0)
            run.returncode = os.waitstatus_to_exitcode(status)
    finally:
        emulator.terminate()
        emulator.communicate(timeout=60)
    if not report.exists():
        raise RuntimeError(f"run exited {run.returncode} without a report: {(workdir / 'run.log').read_text()[-2000:]}")
    data = json.loads(report.read_text())
    wire = json.loads(counters.read_text())
    bus = data["bus"]
    return SoakResult(
        bus=args.bus,
        seconds=seconds,
        behaviour=args.behaviour,
        drop_rate=args.drop,
        corrupt_rate=args.corrupt,
        outcome=data["outcome"],
        exit_status=run.returncode,
        message=data["message"],
        ticks=data["ticks"],
        ticks_per_s=round(data["ticks"] / max(data["seconds"], 1e-9), 1),
        overruns=data["overruns"] or 0,
        skipped_slots=data["skipped_slots"] or 0,
        read_mode=bus["read_mode"],
        status_frames=wire["status_frames"] + wire["dropped_status"],
        dropped=wire["dropped_status"],
        corrupted=wire["corrupted_status"],
        frames_spoilt=wire["faulted_frames"],
        host_missing_seen=bus["failed_status"]["missing"],
        host_corrupt_seen=bus["failed_status"]["corrupt"],
        late_rx_bytes=bus["late_rx_bytes"],
        retries=bus["retries"],
        fast_read_fallbacks=bus["fast_read_fallbacks"],
        left_missing=sum(bus["missing_status"].values()),
        corrupt_counted=sum(bus["corrupt_status"].values()),
        watchdog_feeds=bus["watchdog_feeds"],
        watchdog_rearms=bus["watchdog_rearms"],
        max_rss_mib=round(usage.ru_maxrss / 1024.0, 1),
    )


def print_result(r: SoakResult) -> None:
    print(
        f"{r.bus} bus, {r.behaviour}, {r.seconds:g} s, drop {r.drop_rate:.1%} + corrupt {r.corrupt_rate:.1%} "
        f"of status packets; read mode {r.read_mode}"
    )
    print(f"  ended: {r.outcome} (exit {r.exit_status}){': ' + r.message if r.message else ''}")
    print(
        f"  ticks {r.ticks} ({r.ticks_per_s} per s), overruns {r.overruns}, skipped slots {r.skipped_slots}, "
        f"max RSS {r.max_rss_mib} MiB"
    )
    print(
        f"  emulator: {r.status_frames} status packets asked for, {r.dropped} dropped, {r.corrupted} corrupted, "
        f"{r.frames_spoilt} status frames spoilt"
    )
    print(
        f"  host: {r.host_seen} failed frames seen ({r.host_missing_seen} missing, {r.host_corrupt_seen} corrupt), "
        f"late reply bytes {r.late_rx_bytes}; {r.retries} retries, {r.fast_read_fallbacks} Fast Sync Read "
        f"fallbacks, {r.left_missing} joint-ticks left missing after retries, corrupt counted per joint "
        f"{r.corrupt_counted}; watchdog feeds {r.watchdog_feeds}, re-arms {r.watchdog_rearms}"
    )
    print(f"  every fault counted: {'yes' if r.every_fault_counted else 'NO'}")


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--minutes", type=float, default=10.0)
    parser.add_argument("--robot", default="default")
    parser.add_argument("--bus", choices=tuple(BUSES), default="dynamixel")
    parser.add_argument("--behaviour", choices=("alive", "hold"), default="alive")
    parser.add_argument("--drop", type=float, default=0.01, help="probability a status packet is dropped")
    parser.add_argument("--corrupt", type=float, default=0.01, help="probability a status packet is corrupted")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--quick", action="store_true", help="20 s")
    parser.add_argument("--json", type=Path, default=None, help="also write the result here")
    args = parser.parse_args()
    seconds = 20.0 if args.quick else 60.0 * args.minutes
    # A start refused (the start-up ping is strict: a servo whose replies fail twice stops it) is
    # the starved emulator answering late, not the soak; tried again, and said.
    refused = 0
    while True:
        with tempfile.TemporaryDirectory() as tmp:
            result = soak(args, seconds, Path(tmp))
        if result.outcome != "start_refused" or refused == START_ATTEMPTS - 1:
            break
        refused += 1
        print(f"start refused ({result.message}); trying again with a fresh emulator")
    print_result(result)
    if args.json is not None:
        args.json.write_text(
            json.dumps({**asdict(result), "every_fault_counted": result.every_fault_counted}, indent=2)
        )
    return 0 if result.outcome == "completed" and result.every_fault_counted else 1


if __name__ == "__main__":
    sys.exit(main())
