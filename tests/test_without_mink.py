"""The package imports and runs without mink: only the IK benchmark's baseline needs it (the bench extra)."""

from __future__ import annotations

import json
import subprocess
import sys
import textwrap
from pathlib import Path

from conftest import REPO

# A child interpreter in which `import mink` fails as if it were not installed, then every
# module of the package is imported and a short headless simulation runs through the CLI.
_WITHOUT_MINK = textwrap.dedent(
    """
    import importlib, json, pkgutil, sys
    from importlib.abc import MetaPathFinder

    class NoMink(MetaPathFinder):
        def find_spec(self, name, path=None, target=None):
            if name == "mink" or name.startswith("mink."):
                raise ModuleNotFoundError(f"No module named {name!r}", name=name)
            return None

    sys.meta_path.insert(0, NoMink())
    import robot_idle
    from robot_idle.cli import main

    imported = []
    for info in pkgutil.walk_packages(robot_idle.__path__, "robot_idle."):
        importlib.import_module(info.name)
        imported.append(info.name)
    code = main(["sim", "--headless", "--seconds", "1", "--report", sys.argv[1]])
    print(json.dumps({"code": code, "imported": imported, "mink_loaded": "mink" in sys.modules}))
    """
)


def test_the_package_imports_and_simulates_without_mink(tmp_path: Path) -> None:
    report = tmp_path / "report.json"
    done = subprocess.run(
        [sys.executable, "-c", _WITHOUT_MINK, str(report)],
        cwd=tmp_path,  # not the checkout: benchmarks/mink_baseline.py is not on this path
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert done.returncode == 0, done.stderr[-2000:]
    outcome = json.loads(done.stdout.strip().splitlines()[-1])
    assert outcome["code"] == 0 and not outcome["mink_loaded"]
    # The walk really covered the package, the IK and the simulation included.
    assert {"robot_idle.pipeline.ik.solver", "robot_idle.app.simulate", "robot_idle.cli"} <= set(outcome["imported"])
    assert json.loads(report.read_text())  # the run wrote its report
    assert not (REPO / "robot_idle" / "pipeline" / "ik" / "mink_solver.py").exists()
