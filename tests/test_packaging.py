"""The package as users get it: a wheel built from the checkout, installed, finds its default robot.

The wheel is really built (pip, build isolation as for a user) from a copy of the checkout,
then installed without dependencies into a fresh virtualenv that borrows this environment's
third-party libraries; the CLI of that install must find and load the default robot from the
data inside the wheel, not from the checkout.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import sysconfig
import zipfile
from email.parser import Parser
from pathlib import Path

import pytest
from conftest import REPO

_NOT_SOURCES = shutil.ignore_patterns(".git", ".venv", "build", "dist", "*.egg-info", "__pycache__", ".*_cache", "out")


@pytest.fixture(scope="module")
def wheel(tmp_path_factory: pytest.TempPathFactory) -> Path:
    root = tmp_path_factory.mktemp("wheel")
    source = root / "source"
    shutil.copytree(REPO, source, ignore=_NOT_SOURCES)  # the build writes build/ beside the sources
    out = root / "dist"
    done = subprocess.run(
        [sys.executable, "-m", "pip", "wheel", "--no-deps", "--quiet", str(source), "--wheel-dir", str(out)],
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert done.returncode == 0, done.stderr[-3000:]
    (built,) = out.glob("robot_idle-*.whl")
    return built


def _names(wheel: Path) -> set[str]:
    with zipfile.ZipFile(wheel) as archive:
        return set(archive.namelist())


def test_the_wheel_holds_every_module_and_no_tests(wheel: Path) -> None:
    names = _names(wheel)
    modules = {p.relative_to(REPO).as_posix() for p in (REPO / "robot_idle").rglob("*.py")}
    assert modules - names == set(), "modules missing from the wheel (add the package to pyproject.toml)"
    top_level = {name.split("/")[0] for name in names}
    assert top_level == {"robot_idle", f"{wheel.name.split('-')[0]}-{wheel.name.split('-')[1]}.dist-info"}
    assert not [n for n in names if "/tests/" in n or n.startswith(("tests/", "benchmarks/")) or "conftest" in n]
    assert not [n for n in names if "mink" in n]  # the baseline stays beside its benchmark


def test_the_wheel_ships_the_robots_configs_hardware_and_servo_table(wheel: Path) -> None:
    names = _names(wheel)
    # The data folders of the checkout, under the package names they ship as (pyproject.toml package-dir).
    shipped = {
        "sim": "robot_idle/data/robots",
        "configs": "robot_idle/data/configs",
        "hardware": "robot_idle/data/hardware",
    }
    for folder, package in shipped.items():
        data = [p for p in (REPO / folder).rglob("*") if p.is_file() and p.suffix in (".xml", ".yaml", ".rules")]
        assert data, folder
        for path in data:
            assert f"{package}/{path.relative_to(REPO / folder).as_posix()}" in names
    assert {
        "robot_idle/data/robots/default/humanoid.xml",
        "robot_idle/data/robots/default/robot.yaml",
        "robot_idle/data/configs/behaviour.yaml",
        "robot_idle/data/configs/gestures.yaml",
        "robot_idle/data/configs/moods/calm.yaml",
        "robot_idle/data/hardware/default_dynamixel.yaml",
        "robot_idle/data/hardware/default_feetech.yaml",
        "robot_idle/servos/models.yaml",
    } <= names


def test_the_wheel_metadata_keeps_mink_optional(wheel: Path) -> None:
    with zipfile.ZipFile(wheel) as archive:
        (metadata,) = [n for n in archive.namelist() if n.endswith(".dist-info/METADATA")]
        message = Parser().parsestr(archive.read(metadata).decode())
    requires = message.get_all("Requires-Dist") or []
    assert any(r.startswith("mujoco") for r in requires)
    mink = [r for r in requires if r.startswith("mink")]
    assert mink and all('extra == "bench"' in r for r in mink), mink
    extras = {"bench", "dev", "dynamixel", "feetech", "plot", "rerun", "tune", "identify"}  # pyproject.toml's
    assert extras == set(message.get_all("Provides-Extra") or [])


def test_the_installed_cli_finds_the_default_robot(wheel: Path, tmp_path: Path) -> None:
    venv = tmp_path / "venv"
    subprocess.run([sys.executable, "-m", "venv", "--without-pip", str(venv)], check=True, timeout=120)
    bin_dir = venv / ("Scripts" if os.name == "nt" else "bin")
    python = bin_dir / "python"
    site = Path(
        subprocess.run(
            [str(python), "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"],
            capture_output=True,
            text=True,
            check=True,
        ).stdout.strip()
    )
    # Third-party libraries from this environment, appended after the new site-packages; this
    # environment's own (editable) robot_idle is not seen: its .pth hooks are not processed.
    (site / "borrowed.pth").write_text(sysconfig.get_paths()["purelib"] + "\n")
    install = [sys.executable, "-m", "pip", "--python", str(python), "install", "--no-deps", "--quiet", str(wheel)]
    done = subprocess.run(install, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr[-3000:]
    elsewhere = tmp_path / "elsewhere"  # not the checkout: nothing to find by relative path
    elsewhere.mkdir()
    where = subprocess.run(
        [str(python), "-c", "import robot_idle; print(robot_idle.__file__)"],
        cwd=elsewhere,
        capture_output=True,
        text=True,
        check=True,
    ).stdout.strip()
    assert Path(where).resolve().is_relative_to(site.resolve()), where
    check = subprocess.run(
        [str(bin_dir / "robot-idle"), "check", "default"], cwd=elsewhere, capture_output=True, text=True, timeout=300
    )
    assert check.returncode == 0, check.stderr[-3000:]
    assert "robot 'default' OK" in check.stdout
    robot_file = check.stdout.split(":")[0]
    assert Path(robot_file).resolve() == (site / "robot_idle/data/robots/default/robot.yaml").resolve()
