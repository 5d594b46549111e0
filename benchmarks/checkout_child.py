"""Run a Python child on another checkout's package, its data packages included.

A checkout put first on ``PYTHONPATH`` gives the child that checkout's ``robot_idle`` code, but
not its data: ``robot_idle.data.robots``, ``.hardware`` and ``.configs`` are mapped by
``[tool.setuptools] package-dir`` to the checkout's ``sim/``, ``hardware/`` and ``configs/``, which
are not under ``robot_idle/data/``. Python's path search does not find them there, and the
editable install of the venv's own checkout does (its import hook maps those names to *its*
folders): a compare of two commits would run the other commit's code on this commit's robots,
hardware files and behaviour settings.

``python_command(DIR, "-c", CODE, ...)`` or ``python_command(DIR, "-m", MODULE, ...)`` starts this
file as the child instead of the interpreter's ``-c``/``-m``: it puts DIR first on ``sys.path``,
maps every ``package-dir`` entry of DIR's pyproject.toml below ``robot_idle`` to DIR's folder ahead
of any other import hook, and then runs the code or module as ``python -c``/``-m`` would.
``child_env(DIR)`` is the environment to start it with (DIR on ``PYTHONPATH`` too, for anything
the child starts in turn).
"""

from __future__ import annotations

import importlib.abc
import importlib.machinery
import importlib.util
import os
import runpy
import sys
from collections.abc import Sequence
from pathlib import Path
from types import ModuleType

PACKAGE = "robot_idle"


def python_command(code_dir: Path, mode: str, target: str, *args: str) -> list[str]:
    """argv of a child running ``target`` (``mode`` ``-c``: code, ``-m``: a module) on ``code_dir``."""
    if mode not in ("-c", "-m"):
        raise ValueError(f"mode must be -c or -m, got {mode!r}")
    return [sys.executable, str(Path(__file__).resolve()), str(code_dir), mode, target, *args]


def child_env(code_dir: Path) -> dict[str, str]:
    env = dict(os.environ)
    env["PYTHONPATH"] = str(code_dir) + (os.pathsep + env["PYTHONPATH"] if env.get("PYTHONPATH") else "")
    env["PYTHONUNBUFFERED"] = "1"
    return env


def data_packages(code_dir: Path) -> dict[str, Path]:
    """``code_dir``'s packages below ``robot_idle`` that live outside ``robot_idle/`` (pyproject's package-dir)."""
    try:
        import tomllib
    except ModuleNotFoundError:  # Python 3.10: pip carries the same parser
        from pip._vendor import tomli as tomllib
    pyproject = code_dir / "pyproject.toml"
    with open(pyproject, "rb") as f:
        package_dir = tomllib.load(f).get("tool", {}).get("setuptools", {}).get("package-dir", {})
    return {
        name: (code_dir / folder).resolve()
        for name, folder in package_dir.items()
        if name.startswith(PACKAGE + ".") and (code_dir / folder).is_dir()
    }


class DataPackageFinder(importlib.abc.MetaPathFinder):
    """Finds the mapped packages in the checkout's own folders (first on ``sys.meta_path``)."""

    def __init__(self, packages: dict[str, Path]) -> None:
        self.packages = packages

    def find_spec(
        self, fullname: str, path: Sequence[str] | None, target: ModuleType | None = None
    ) -> importlib.machinery.ModuleSpec | None:
        folder = self.packages.get(fullname)
        if folder is None:
            return None
        init = folder / "__init__.py"
        if init.exists():
            return importlib.util.spec_from_file_location(fullname, init, submodule_search_locations=[str(folder)])
        spec = importlib.machinery.ModuleSpec(fullname, None, is_package=True)  # a folder without __init__.py
        spec.submodule_search_locations = [str(folder)]
        return spec


def boot(argv: list[str]) -> None:
    """``argv``: DIR, then ``-c CODE ...`` or ``-m MODULE ...`` (as after ``python``)."""
    code_dir, mode, target, args = Path(argv[0]).resolve(), argv[1], argv[2], argv[3:]
    sys.path[0] = str(code_dir)  # not this file's folder: the child sees DIR, as with ``python -c`` from DIR
    sys.meta_path.insert(0, DataPackageFinder(data_packages(code_dir)))
    if mode == "-c":
        sys.argv = ["-c", *args]
        exec(compile(target, "<string>", "exec"), {"__name__": "__main__", "__builtins__": __builtins__})
    elif mode == "-m":
        sys.argv = [target, *args]
        runpy.run_module(target, run_name="__main__", alter_sys=True)
    else:
        raise SystemExit(f"checkout_child.py: mode must be -c or -m, got {mode!r}")


if __name__ == "__main__":
    boot(sys.argv[1:])
