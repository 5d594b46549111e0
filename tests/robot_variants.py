"""Robots made for a test from a shipped one: the same MJCF and description with one thing changed."""

from __future__ import annotations

import shutil
import xml.etree.ElementTree as ET
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent


def widened_hip_roll(tmp_path: Path, inward_rad: float) -> Path:
    """sim/default with its hip roll joints (and their servos' goal range) reaching ``inward_rad`` inward."""
    target = tmp_path / "wide_hips"
    shutil.copytree(REPO / "sim" / "default", target)
    mjcf = target / "humanoid.xml"
    tree = ET.parse(mjcf)
    ranges = {"l_hip_roll": f"{-inward_rad} 0.7", "r_hip_roll": f"-0.7 {inward_rad}"}
    for element in tree.iter():
        name = element.get("name") or element.get("joint")
        if name in ranges and element.tag == "joint":
            element.set("range", ranges[name])
        if name in ranges and element.tag == "position":
            element.set("ctrlrange", ranges[name])
    tree.write(mjcf)
    return target / "robot.yaml"
