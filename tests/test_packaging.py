"""The package ships every subpackage and its data (the list in pyproject.toml is explicit)."""

from __future__ import annotations

import pytest
from conftest import REPO

tomllib = pytest.importorskip("tomllib")  # Python 3.11+


def test_every_subpackage_is_listed() -> None:
    config = tomllib.loads((REPO / "pyproject.toml").read_text())["tool"]["setuptools"]
    listed = set(config["packages"])
    found = {".".join(p.relative_to(REPO).parent.parts) for p in (REPO / "robot_idle").rglob("__init__.py")}
    missing = found - listed
    assert not missing, f"add to [tool.setuptools] packages in pyproject.toml: {sorted(missing)}"
    for mapped, folder in config["package-dir"].items():
        assert (REPO / folder / "__init__.py").is_file(), mapped


def test_default_robot_data_is_packaged() -> None:
    config = tomllib.loads((REPO / "pyproject.toml").read_text())["tool"]["setuptools"]
    assert "robot_idle.data.robots" in config["package-data"] and "robot_idle.data.configs" in config["package-data"]
