"""Servo-bus benchmark: bytes per tick and ticks per second over the emulator, beside the wire minimum.

For each bus configuration, ``robot-idle emulate --no-sim`` runs in its own process (so it
does not share this one's interpreter lock) with the hardware file's 20 servos; this process
runs the real backend's tick (one position read, one goal write) as fast as it can. Measured:
bytes on the wire per tick (both directions, counted at the port), ticks per second, and this
process's own CPU time per tick. The minimum is what the same transactions need by the
protocol's packet formats (10 bits per byte on the wire):

  Dynamixel 2.0  Sync Write 14 + N(L+1); Sync Read 14 + N, then N replies of 11 + L;
                 Fast Sync Read 14 + N, then one reply of 8 + N(L+4)
  Dynamixel 1.0  Sync Write 8 + N(L+1); no Sync Read: N reads of 8, replies of 6 + L
  Feetech STS    Sync Write 8 + N(L+1); Sync Read 8 + N, then N replies of 6 + L

Run: python benchmarks/bus.py [--robot default] [--ticks 500] [--json] [--quick]
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from dataclasses import asdict, dataclass
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from hardware_for import hardware_for_robot, robot_reference  # noqa: E402

from robot_idle.app.hardware_factory import load_robot_for, make_backend  # noqa: E402
from robot_idle.bus.hardware_file import load_hardware  # noqa: E402
from robot_idle.bus.servo_bus import ServoBusBackend  # noqa: E402
from robot_idle.imu.sources import NoImu  # noqa: E402

BITS_PER_BYTE = 10


@dataclass(frozen=True)
class Config:
    name: str
    base: str
    changes: dict


CONFIGS = (
    Config("dynamixel 2.0 X, Fast Sync Read", "default_dynamixel.yaml", {}),
    Config("dynamixel 2.0 X, Sync Read", "default_dynamixel.yaml", {"bus": {"fast_sync_read": "off"}}),
    Config("dynamixel 2.0 X, Fast, positions only", "default_dynamixel.yaml", {"bus": {"read_velocity": False}}),
    Config(
        "dynamixel 1.0 MX-28, one read each",
        "default_dynamixel.yaml",
        {"bus": {"protocol": 1.0, "watchdog_ms": 0}, "model": "MX-28"},
    ),
    Config("feetech STS3215, Sync Read", "default_feetech.yaml", {}),
)


@dataclass(frozen=True)
class Row:
    config: str
    servos: int
    baud_bps: int
    read_mode: str
    read_bytes_per_servo: int
    bytes_per_tick: float
    minimum_bytes_per_tick: int
    wire_ms_at_baud: float
    ticks_per_s: float
    host_cpu_us_per_tick: float
    wall_us_per_tick: float
    monitoring_bytes_per_s: float


def minimum_bytes(
    vendor: str, protocol: float | None, read_mode: str, n: int, read_length: int, goal_length: int
) -> int:
    """Bytes of one goal Sync Write plus one position read of ``n`` servos, by the packet formats."""
    if vendor == "dynamixel" and protocol == 2.0:
        write = 14 + n * (goal_length + 1)
        if read_mode == "fast":
            return write + 14 + n + 8 + n * (read_length + 4)
        return write + 14 + n + n * (11 + read_length)
    write = 8 + n * (goal_length + 1)  # Dynamixel 1.0 and Feetech share the framing
    if read_mode == "sync":
        return write + 8 + n + n * (6 + read_length)
    return write + n * (8 + 6 + read_length)


def _hardware_file(config: Config, robot_ref: str, directory: Path) -> Path:
    changes = {k: v for k, v in config.changes.items() if k != "model"}
    path = directory / f"{config.name.split(',')[0].replace(' ', '_')}.yaml"
    return hardware_for_robot(
        REPO / "hardware" / config.base, robot_ref, path, config.changes.get("model"), changes, no_imu=True
    )


def _start_emulator(path: Path) -> tuple[subprocess.Popen, str]:
    process = subprocess.Popen(
        [sys.executable, "-m", "robot_idle.cli", "emulate", "--no-sim", "--hardware", str(path)],
        stdout=subprocess.PIPE,
        stderr=subprocess.DEVNULL,
        text=True,
        cwd=str(REPO),
    )
    port = process.stdout.readline().strip()
    if not port.startswith("/dev/"):
        process.kill()
        raise RuntimeError(f"emulator did not start (printed {port!r})")
    return process, port


def _tick_bytes(backend: ServoBusBackend) -> int:
    return backend.link.tx_bytes + backend.link.rx_bytes


def measure(config: Config, robot_ref: str, ticks: int, directory: Path) -> Row:
    path = _hardware_file(config, robot_ref, directory)
    hw = load_hardware(path)
    robot = load_robot_for(hw, path)
    process, port = _start_emulator(path)
    try:
        backend = make_backend(hw, path, robot, port=port, imu=NoImu(), say=lambda _m: None)
        backend.connect()
        try:
            targets = robot.stance_rad
            for _ in range(20):  # warm up; the first tick also schedules monitoring
                backend.read()
                backend.write(targets)
            # Per-tick transactions only: no scheduled monitoring from here on.
            backend.monitor.pause()
            start_bytes = _tick_bytes(backend)
            wall0, cpu0 = time.perf_counter(), time.process_time()
            for _ in range(ticks):
                backend.read()
                backend.write(targets)
            wall = time.perf_counter() - wall0
            cpu = time.process_time() - cpu0
            per_tick = (_tick_bytes(backend) - start_bytes) / ticks
            before = _tick_bytes(backend)
            for ch in backend.channels:
                backend.monitor.sample(ch)
            monitor_bytes_per_pass = _tick_bytes(backend) - before
            stats = backend.stats()
        finally:
            backend.close()
    finally:
        process.terminate()
        process.wait(timeout=10)
    n = len(backend.channels)
    read_length = backend.registers.state_length
    goal_length = backend.channels[0].model.register("goal_position").size_bytes
    minimum = minimum_bytes(hw.bus.vendor, hw.bus.protocol, stats.read_mode, n, read_length, goal_length)
    return Row(
        config=config.name,
        servos=n,
        baud_bps=hw.bus.baud_bps,
        read_mode=stats.read_mode,
        read_bytes_per_servo=read_length,
        bytes_per_tick=round(per_tick, 1),
        minimum_bytes_per_tick=minimum,
        wire_ms_at_baud=round(minimum * BITS_PER_BYTE / hw.bus.baud_bps * 1000.0, 3),
        ticks_per_s=round(ticks / wall, 1),
        host_cpu_us_per_tick=round(cpu / ticks * 1e6, 1),
        wall_us_per_tick=round(wall / ticks * 1e6, 1),
        monitoring_bytes_per_s=round(monitor_bytes_per_pass * hw.monitoring.rate_hz, 1),
    )


def print_table(rows: list[Row]) -> None:
    headers = (
        "configuration",
        "N",
        "read",
        "L",
        "bytes/tick",
        "minimum",
        "wire ms",
        "ticks/s",
        "host CPU us",
        "wall us",
        "monitor B/s",
    )
    table = [
        (
            r.config,
            r.servos,
            r.read_mode,
            r.read_bytes_per_servo,
            f"{r.bytes_per_tick:.0f}",
            r.minimum_bytes_per_tick,
            f"{r.wire_ms_at_baud:.2f}",
            f"{r.ticks_per_s:.0f}",
            f"{r.host_cpu_us_per_tick:.0f}",
            f"{r.wall_us_per_tick:.0f}",
            f"{r.monitoring_bytes_per_s:.0f}",
        )
        for r in rows
    ]
    widths = [max(len(str(x)) for x in col) for col in zip(headers, *table)]
    line = "  ".join(f"{{:<{w}}}" if i == 0 else f"{{:>{w}}}" for i, w in enumerate(widths))
    print(line.format(*headers))
    print(line.format(*("-" * w for w in widths)))
    for row in table:
        print(line.format(*row))
    print(
        f"\nN servos, L bytes read per servo (position + velocity unless noted); bytes/tick counted at the "
        f"port for one read + one goal write; minimum from the packet formats; wire ms = minimum at the "
        f"baud rate, {BITS_PER_BYTE} bits per byte, return delay 0. ticks/s, host CPU and wall per tick: "
        f"this machine against the emulator in its own process (a pty has no baud rate, so these are "
        f"host + emulator costs, not wire time). monitor B/s: temperature, voltage and error status of "
        f"every servo at the file's monitoring rate."
    )


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--robot", default="default", help="shipped robot name or path to a robot YAML")
    parser.add_argument("--ticks", type=int, default=500)
    parser.add_argument("--quick", action="store_true", help="a smoke run for CI: 60 ticks per configuration")
    parser.add_argument("--json", action="store_true", help="machine-readable output")
    args = parser.parse_args()
    if args.quick:
        args.ticks = 60
    robot_ref = robot_reference(args.robot)
    with tempfile.TemporaryDirectory() as directory:
        rows = [measure(config, robot_ref, args.ticks, Path(directory)) for config in CONFIGS]
    if args.json:
        print(json.dumps([asdict(r) for r in rows], indent=2))
    else:
        print_table(rows)
    return 0


if __name__ == "__main__":
    os.environ.setdefault("PYTHONUNBUFFERED", "1")
    sys.exit(main())
