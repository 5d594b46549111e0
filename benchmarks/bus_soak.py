"""Soak on the real-robot path: ``robot-idle run`` for minutes against a coupled emulator that
drops and corrupts status packets at random.

``robot-idle emulate`` (servos coupled to MuJoCo in real time, the file's IMU emulated) runs with
``--drop-rate`` and ``--corrupt-rate`` (1 % each by default, every status packet of every servo,
seeded) in its own process; ``robot-idle run --behaviour alive`` at the loop's 100 Hz against it,
in another, as on a robot: SDK, bus, retries, monitoring, watchdog, safety, the whole stack.
The emulator holds the robot up until its servos stand it (docs/emulator.md), as a real robot is
held at start-up, so the run meets a standing robot; a fall the balance controller detects stops
the run (exit 7) and fails the soak. Measured: how the run ended (it must not stop), whether the
controller saw a fall, its ticks and rate, and every fault: what the
emulator spoilt (dropped, corrupted, and the status frames that made: one per Fast Sync Read
frame however many pieces) against what the host counted failed as it happened (before
retries: ``bus.failed_status`` in the run's report), what retries saved, and what was left
missing. A reply the starved emulator sent after the host's timeout is one failure more on the
host's side than the emulator injected; its bytes are counted (``late_rx_bytes``: found at the
clear before the next transaction, or in that transaction's stream), so the check is: host
failures == frames spoilt when no reply came late, >= otherwise.

The hardware file is the shipped one for the robot (``benchmarks/hardware_for.py``): status
margin, retries, read mode, watchdog and miss limit as shipped (a dropped reply costs the
status margin, as on a real bus), only the IMU's allowed age is that of
``benchmarks/hardware_tick.py`` (the emulated IMU is Python on the same cores as everything
else); ``--status-timeout-ms`` sets another margin.

The loop's own figures: ticks per second, missed slots (skipped, never queued), the tick
period's p50 / p99 (wall, start to start), the share of the time the loop slept waiting for
its next slot, the read's p50 / p99, and the run process's CPU per tick while the loop ran
(all its threads): what 100 Hz needs of a core, whatever the host gives. The emulator
process's CPU over the run is measured apart (``/proc``), per tick, and the load average of
the host beside it. ``--without-faults-too`` first runs as long without faults, for the
side-by-side comparison.

    nice python benchmarks/bus_soak.py [--minutes 10] [--bus dynamixel|feetech] [--drop 0.01 --corrupt 0.01] [--log FILE]
    python benchmarks/bus_soak.py --quick      # 20 s
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
from dataclasses import asdict, dataclass
from pathlib import Path

import yaml

sys.path.insert(0, str(Path(__file__).resolve().parent))

from checkout_child import child_env, python_command
from hardware_for import hardware_for_robot, robot_reference
from hardware_tick import BUSES, IMU_MAX_AGE_S, REPO, StartRefusedError, proc_cpu_s, start_emulator

from robot_idle.bus.hardware_file import BusConfig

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
    status_timeout_ms: float
    status_timeout_max_ms: float
    status_margin_highest_ms: float  # the highest margin a read waited with
    reply_silences: dict[str, int]  # measured silences before / between replies (and late ones), by ms range
    period_p50_ms: float
    period_p99_ms: float
    waited_fraction: float
    read_p50_ms: float
    read_p99_ms: float
    run_cpu_us_per_tick: float  # the run process while its loop ran, all threads
    emulator_cpu_us_per_tick: float  # the emulator process over the run, per loop tick
    emulator_cpu_share: float  # of one core, over the run
    load_average: tuple[float, float]  # 1-minute load at the start and at the end
    # The balance controller's view (None: no controller, --behaviour hold): a fall it detected, and its steps.
    fall_detected_s: float | None
    fall_reason: str
    balance_steps: int | None

    @property
    def host_seen(self) -> int:
        return self.host_missing_seen + self.host_corrupt_seen

    @property
    def every_fault_counted(self) -> bool:
        """Every frame the emulator spoilt was seen failing at the host (none passed as good), and
        every failure beyond those is a reply that came late (its bytes counted): exactly as many
        failures as spoilt frames when no byte came late."""
        return self.host_seen >= self.frames_spoilt and self.unexplained_failures == 0

    @property
    def unexplained_failures(self) -> int:
        """Failed frames at the host beyond those the emulator spoilt, with no late reply bytes to explain them.

        The cause (found at eaabc1b): a reply that came after its transaction gave up and landed past the
        clear before the next one, in that one's stream, was skipped there by the SDK's parser (or, before
        a Fast Sync Read frame, taken for the frame and failed it) without a byte counted late: 1-4 in
        12,000 status frames of some 20 s runs. Such bytes are now counted late wherever they land
        (sdk_link.next_status, tests/test_bus_faults.py), so this is 0 unless something else fails."""
        return max(0, self.host_seen - self.frames_spoilt) if self.late_rx_bytes == 0 else 0


def soak(args: argparse.Namespace, seconds: float, workdir: Path, drop: float, corrupt: float) -> SoakResult:
    changes: dict[str, dict[str, float]] = {"imu": {"max_age_s": IMU_MAX_AGE_S}}
    if args.status_timeout_ms is not None:
        changes["bus"] = {"status_timeout_ms": args.status_timeout_ms}
    if args.status_timeout_max_ms is not None:
        changes["bus"] = {**changes.get("bus", {}), "status_timeout_max_ms": args.status_timeout_max_ms}
    hardware = hardware_for_robot(
        REPO / "hardware" / BUSES[args.bus], robot_reference(args.robot), workdir / f"{args.bus}.yaml", changes=changes
    )
    rehearsal, counters, report = workdir / "rehearsal.yaml", workdir / "counters.json", workdir / "report.json"
    faults = ("--drop-rate", str(drop), "--corrupt-rate", str(corrupt), "--fault-seed", str(args.seed))
    load_start = os.getloadavg()[0]
    emulator = start_emulator(hardware, rehearsal, ("--counters", str(counters), *faults))
    try:
        emulator_cpu0, wall0 = proc_cpu_s(emulator.pid), time.monotonic()
        with open(workdir / "run.log", "w", encoding="utf-8") as log:
            run = subprocess.Popen(
                python_command(REPO, "-m", "robot_idle.cli", "run", "--hardware", str(rehearsal))
                + ["--behaviour", args.behaviour, "--seconds", str(seconds), "--report", str(report)]
                + ["--seed", str(args.seed)],
                stdout=log,
                stderr=subprocess.STDOUT,
                env=child_env(REPO),
                cwd="/",
            )
            _, status, usage = os.wait4(run.pid, 0)
            run.returncode = os.waitstatus_to_exitcode(status)
        emulator_cpu, wall = proc_cpu_s(emulator.pid) - emulator_cpu0, time.monotonic() - wall0
    finally:
        emulator.terminate()
        emulator.communicate(timeout=60)
    if not report.exists():
        raise RuntimeError(f"run exited {run.returncode} without a report: {(workdir / 'run.log').read_text()[-2000:]}")
    data = json.loads(report.read_text())
    if data["outcome"] == "start_refused":
        raise StartRefusedError(data["message"])
    if data["period_us"] is None:  # the loop never ran
        raise RuntimeError(f"run ended {data['outcome']} before its loop: {data['message']}")
    wire = json.loads(counters.read_text())
    bus = data["bus"]
    ticks = max(int(data["ticks"]), 1)
    margin = _bus_settings(rehearsal)
    read = data["stage_us"].get("read", {"p50": 0.0, "p99": 0.0}) if data.get("stage_us") else {"p50": 0.0, "p99": 0.0}
    balance = data.get("balance")
    return SoakResult(
        bus=args.bus,
        seconds=seconds,
        behaviour=args.behaviour,
        drop_rate=drop,
        corrupt_rate=corrupt,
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
        status_timeout_ms=margin.status_timeout_ms,
        status_timeout_max_ms=margin.status_timeout_max_ms,
        status_margin_highest_ms=round(bus["status_margin_highest_ms"], 1),
        reply_silences=dict(bus.get("reply_silences", {})),
        period_p50_ms=round(data["period_us"]["p50"] / 1000.0, 2),
        period_p99_ms=round(data["period_us"]["p99"] / 1000.0, 2),
        waited_fraction=round(data["waited_fraction"], 3),
        read_p50_ms=round(read["p50"] / 1000.0, 2),
        read_p99_ms=round(read["p99"] / 1000.0, 2),
        run_cpu_us_per_tick=round(data["cpu_us_per_tick"] or 0.0),
        emulator_cpu_us_per_tick=round(emulator_cpu / ticks * 1e6),
        emulator_cpu_share=round(emulator_cpu / wall, 3),
        load_average=(round(load_start, 1), round(os.getloadavg()[0], 1)),
        fall_detected_s=None if balance is None else balance["fall_detected_s"],
        fall_reason="" if balance is None else balance["fall_reason"],
        balance_steps=None if balance is None else balance["steps"],
    )


def _bus_settings(rehearsal: Path) -> BusConfig:
    """The rehearsal file's bus section as ``run`` reads it (its defaults for the keys the file leaves out)."""
    return BusConfig.model_validate(yaml.safe_load(rehearsal.read_text())["bus"])


def print_result(r: SoakResult) -> None:
    print(
        f"{r.bus} bus, {r.behaviour}, {r.seconds:g} s, drop {r.drop_rate:.1%} + corrupt {r.corrupt_rate:.1%} "
        f"of status packets; read mode {r.read_mode}, status margin {r.status_timeout_ms:g} ms rising to at most "
        f"{r.status_timeout_max_ms:g} ms (reached {r.status_margin_highest_ms:g} ms)"
    )
    print(f"  ended: {r.outcome} (exit {r.exit_status}){': ' + r.message if r.message else ''}")
    print(f"  balance: {balance_cell(r)}")
    print(
        f"  ticks {r.ticks} ({r.ticks_per_s} per s), overruns {r.overruns}, skipped slots {r.skipped_slots}, "
        f"max RSS {r.max_rss_mib} MiB"
    )
    print(
        f"  tick period p50 {r.period_p50_ms} ms, p99 {r.period_p99_ms} ms; read p50 {r.read_p50_ms} ms, "
        f"p99 {r.read_p99_ms} ms; the loop slept {r.waited_fraction:.1%} of the time"
    )
    print(
        f"  CPU per tick: run {r.run_cpu_us_per_tick} us (all its threads, while the loop ran), emulator "
        f"{r.emulator_cpu_us_per_tick} us apart ({r.emulator_cpu_share:.0%} of a core); load average "
        f"{r.load_average[0]} at the start, {r.load_average[1]} at the end"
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
    if r.reply_silences:
        print("  reply silences (ms: count): " + ", ".join(f"{k}: {v}" for k, v in r.reply_silences.items()))
    print(f"  every fault counted: {'yes' if r.every_fault_counted else 'NO'}")
    if r.unexplained_failures:
        print(
            f"  failed at the host beyond the emulator's faults, no late bytes to explain them: {r.unexplained_failures}"
        )


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--minutes", type=float, default=10.0)
    parser.add_argument("--robot", default="default")
    parser.add_argument("--bus", choices=tuple(BUSES), default="dynamixel")
    parser.add_argument("--behaviour", choices=("alive", "hold"), default="alive")
    parser.add_argument("--drop", type=float, default=0.01, help="probability a status packet is dropped")
    parser.add_argument("--corrupt", type=float, default=0.01, help="probability a status packet is corrupted")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument(
        "--status-timeout-ms", type=float, default=None, help="the bus's status margin (default: as shipped)"
    )
    parser.add_argument(
        "--status-timeout-max-ms",
        type=float,
        default=None,
        help="the ceiling the margin may rise to (default: as shipped; at or under the margin: fixed)",
    )
    parser.add_argument(
        "--without-faults-too", action="store_true", help="first as long a run without faults, side by side"
    )
    parser.add_argument(
        "--log", type=Path, default=None, help="keep the run's log here (default: kept only if the run fails)"
    )
    parser.add_argument("--quick", action="store_true", help="20 s")
    parser.add_argument("--json", type=Path, default=None, help="also write the result(s) here")
    args = parser.parse_args()
    seconds = 20.0 if args.quick else 60.0 * args.minutes
    rates = [(0.0, 0.0)] if args.without_faults_too else []
    results = [soak_once(args, seconds, drop, corrupt) for drop, corrupt in [*rates, (args.drop, args.corrupt)]]
    for result in results:
        print_result(result)
    if len(results) > 1:
        print_side_by_side(results)
    if args.json is not None:
        args.json.write_text(
            json.dumps([{**asdict(r), "every_fault_counted": r.every_fault_counted} for r in results], indent=2)
        )
    last = results[-1]
    return 0 if all(r.outcome == "completed" for r in results) and last.every_fault_counted else 1


def soak_once(args: argparse.Namespace, seconds: float, drop: float, corrupt: float) -> SoakResult:
    # A start refused (the start-up ping is strict: a servo whose replies fail twice stops it) is
    # the starved emulator answering late, not the soak; tried again, and said.
    for attempt in range(START_ATTEMPTS):
        try:
            with tempfile.TemporaryDirectory() as tmp:
                try:
                    result = soak(args, seconds, Path(tmp), drop, corrupt)
                except BaseException:
                    keep_log(args, Path(tmp), failed=True)
                    raise
                keep_log(args, Path(tmp), failed=result.outcome != "completed" or not result.every_fault_counted)
                return result
        except StartRefusedError as refused:
            if attempt == START_ATTEMPTS - 1:
                raise
            print(f"start refused ({refused}); trying again with a fresh emulator")
    raise AssertionError("unreachable")


def keep_log(args: argparse.Namespace, workdir: Path, failed: bool) -> None:
    """The run's log (its warnings and how it ended, line by line) outlives the soak's temporary
    directory: always with ``--log``, and on a run that did not complete (or missed a fault), next to
    the system's temporary files, named by bus and time."""
    log = workdir / "run.log"
    if not log.exists() or not (failed or args.log is not None):
        return
    if args.log is not None:
        destination = args.log
    else:
        destination = Path(tempfile.gettempdir()) / f"bus_soak_{args.bus}_{time.strftime('%Y%m%d-%H%M%S')}.log"
    shutil.copyfile(log, destination)
    print(f"run log kept: {destination}")


def balance_cell(r: SoakResult) -> str:
    """What the balance controller saw over the run: a fall (when, why) or none, and its steps."""
    if r.balance_steps is None:
        return "no balance controller (behaviour hold)"
    if r.fall_detected_s is None:
        return f"no fall detected, {r.balance_steps} corrective steps"
    return f"fall detected at {r.fall_detected_s:.2f} s ({r.fall_reason}), {r.balance_steps} corrective steps"


def print_side_by_side(results: list[SoakResult]) -> None:
    rows = (
        ("faults (drop + corrupt)", lambda r: f"{r.drop_rate:.0%} + {r.corrupt_rate:.0%}"),
        ("ended", lambda r: r.outcome),
        ("fall detected at s", lambda r: "-" if r.fall_detected_s is None else f"{r.fall_detected_s:.2f}"),
        ("ticks per s", lambda r: f"{r.ticks_per_s}"),
        ("missed slots (skipped)", lambda r: f"{r.skipped_slots}"),
        ("tick period p50 / p99 ms", lambda r: f"{r.period_p50_ms} / {r.period_p99_ms}"),
        ("read p50 / p99 ms", lambda r: f"{r.read_p50_ms} / {r.read_p99_ms}"),
        ("margin reached ms", lambda r: f"{r.status_margin_highest_ms}"),
        ("loop asleep", lambda r: f"{r.waited_fraction:.1%}"),
        ("run CPU us per tick", lambda r: f"{r.run_cpu_us_per_tick}"),
        ("emulator CPU us per tick", lambda r: f"{r.emulator_cpu_us_per_tick}"),
        ("spoilt / failed at host", lambda r: f"{r.frames_spoilt} / {r.host_seen}"),
        ("late reply bytes", lambda r: f"{r.late_rx_bytes}"),
        ("joint-ticks skipped", lambda r: f"{r.left_missing}"),
        ("load average start / end", lambda r: f"{r.load_average[0]} / {r.load_average[1]}"),
    )
    print()
    for label, cell in rows:
        print(f"  {label:<28}" + "".join(f"{cell(r):>24}" for r in results))


if __name__ == "__main__":
    sys.exit(main())
