"""The kernels' disk cache follows the package's sources: a kernel whose callee changed in another file
compiles again (numba alone checks only the kernel's own file, and ran the old callee's machine code)."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

from robot_idle.compiled import CACHE_PREFIX, KEEP_OLD_CACHES, PACKAGE, choose_cache_dir, sources_digest

CALLER = """
from robot_idle.compiled import kernel
from robot_idle._probe_callee import callee


@kernel()
def caller() -> int:
    return callee() + 0
"""
CALLEE = """
from robot_idle.compiled import kernel


@kernel()
def callee() -> int:
    return {value}
"""
RUN = "import numba.core.config as c; from robot_idle._probe_caller import caller; print(caller(), c.CACHE_DIR)"


def _package_copy(root: Path) -> Path:
    package = root / "robot_idle"
    shutil.copytree(PACKAGE, package, ignore=shutil.ignore_patterns("__pycache__"))
    (package / "_probe_caller.py").write_text(CALLER)
    (package / "_probe_callee.py").write_text(CALLEE.format(value=1))
    return package


def _run(root: Path) -> tuple[int, str]:
    env = {k: v for k, v in os.environ.items() if k != "NUMBA_CACHE_DIR"}
    env["PYTHONPATH"] = str(root)
    # From the copy's folder: `python -c` puts the working directory first on the path.
    run = subprocess.run([sys.executable, "-c", RUN], env=env, cwd=root, capture_output=True, text=True, check=True)
    out = run.stdout
    value, cache_dir = out.split()
    return int(value), cache_dir


def test_a_callee_changed_in_another_file_is_compiled_again(tmp_path: Path) -> None:
    package = _package_copy(tmp_path)
    first, first_dir = _run(tmp_path)
    assert first == 1 and Path(first_dir).parent == package / "__pycache__"
    assert any(Path(first_dir).rglob("*.nbi"))  # cached: the next run of the same sources loads it
    assert _run(tmp_path) == (1, first_dir)
    (package / "_probe_callee.py").write_text(CALLEE.format(value=2))  # the caller's file is untouched
    second, second_dir = _run(tmp_path)
    assert second == 2
    assert second_dir != first_dir


def test_the_digest_is_of_every_source_file(tmp_path: Path) -> None:
    package = _package_copy(tmp_path)
    before = sources_digest(package)
    assert sources_digest(package) == before
    (package / "_probe_callee.py").write_text(CALLEE.format(value=3))
    assert sources_digest(package) != before


def test_the_cache_goes_where_numba_cache_dir_says_and_old_ones_are_pruned(tmp_path: Path) -> None:
    parent = tmp_path / "cache"
    for k in range(KEEP_OLD_CACHES + 2):
        old = parent / f"{CACHE_PREFIX}old{k}"
        old.mkdir(parents=True)
        os.utime(old, (1000.0 + k, 1000.0 + k))
    chosen = choose_cache_dir("abc", {"NUMBA_CACHE_DIR": str(parent)})
    assert chosen == parent / f"{CACHE_PREFIX}abc" and chosen.is_dir()
    kept = sorted(d.name for d in parent.iterdir())
    newest = [f"{CACHE_PREFIX}old{k}" for k in range(2, KEEP_OLD_CACHES + 2)]
    assert kept == sorted([chosen.name, *newest])
