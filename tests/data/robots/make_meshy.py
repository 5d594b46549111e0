"""Write a mesh-heavy 20-servo humanoid: ``kid_unlimited`` dressed in dense STL meshes.

A CAD export's MJCF shows every part as a mesh of tens of thousands of triangles; rendering
those offscreen without a GPU is what made a 12 s video of such a model take 6 minutes. The
project ships no such model (the meshes would be tens of megabytes), so this script builds
one: the ``kid_unlimited`` robot with, on each of its geoms, a visual mesh of about
``--triangles`` triangles in the geom's shape (a rounded box, a sphere, a capsule, a
cylinder). The primitives stay as the collision geoms, moved to group 3 (not drawn), as a
converted URDF with separate collision shapes has them.

    python tests/data/robots/make_meshy.py OUT_DIR [--triangles 30000]

writes ``OUT_DIR/robot.xml`` and ``OUT_DIR/meshes/*.stl``; then ``robot-idle init
OUT_DIR/robot.xml`` drafts its description like any other.
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

import mujoco
import numpy as np

SOURCE = Path(__file__).resolve().parent / "kid_unlimited" / "robot.xml"
COLLISION_GROUP = 3  # not drawn by default: MuJoCo shows geom groups 0-2
VISUAL_GROUP = 1


def grid_sphere(triangles: int) -> tuple[np.ndarray, np.ndarray]:
    """Unit-sphere points on a latitude-longitude grid and their triangles (about ``triangles``)."""
    rows = max(8, int(math.sqrt(triangles / 4)))  # 2 * rows * (2 * rows) triangles
    cols = 2 * rows
    v = np.linspace(-math.pi / 2, math.pi / 2, rows + 1)
    u = np.linspace(0.0, 2 * math.pi, cols, endpoint=False)
    vv, uu = np.meshgrid(v, u, indexing="ij")
    points = np.stack([np.cos(vv) * np.cos(uu), np.cos(vv) * np.sin(uu), np.sin(vv)], axis=-1).reshape(-1, 3)
    faces = []
    for i in range(rows):
        for j in range(cols):
            a, b = i * cols + j, i * cols + (j + 1) % cols
            c, d = (i + 1) * cols + j, (i + 1) * cols + (j + 1) % cols
            faces += [(a, c, b), (b, c, d)]
    return points, np.array(faces)


def shape_points(sphere: np.ndarray, geom_type: int, size: np.ndarray) -> np.ndarray:
    """The unit sphere's points moved onto the surface of a geom of ``geom_type`` and ``size``."""
    if geom_type == int(mujoco.mjtGeom.mjGEOM_SPHERE):
        return sphere * size[0]
    if geom_type == int(mujoco.mjtGeom.mjGEOM_CAPSULE):
        out = sphere * size[0]
        out[:, 2] += np.sign(sphere[:, 2]) * size[1]
        return out
    if geom_type == int(mujoco.mjtGeom.mjGEOM_CYLINDER):
        # A flat-ended cylinder, edges slightly rounded: |z|^8 + r^8 = 1 along the axis.
        radial = np.linalg.norm(sphere[:, :2], axis=1, keepdims=True)
        norm = (radial[:, 0] ** 8 + np.abs(sphere[:, 2]) ** 8) ** (1 / 8)
        out = sphere / norm[:, None]
        return out * np.array([size[0], size[0], size[1]])
    # A box (or anything else, by its half sizes): a rounded box, the L8 unit sphere scaled.
    norm = np.sum(np.abs(sphere) ** 8, axis=1) ** (1 / 8)
    return sphere / norm[:, None] * np.asarray(size[:3])


def write_stl(path: Path, points: np.ndarray, faces: np.ndarray) -> None:
    """A binary STL (what CAD tools export)."""
    tri = points[faces].astype(np.float32)
    normals = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    lengths = np.linalg.norm(normals, axis=1, keepdims=True)
    normals = np.where(lengths > 0, normals / np.maximum(lengths, 1e-30), 0.0).astype(np.float32)
    record = np.zeros(len(faces), dtype=[("n", "<f4", 3), ("v", "<f4", (3, 3)), ("attr", "<u2")])
    record["n"], record["v"] = normals, tri
    with path.open("wb") as f:
        f.write(b"robot_idle make_meshy".ljust(80, b" "))
        f.write(np.uint32(len(faces)).tobytes())
        f.write(record.tobytes())


def build(out_dir: Path, triangles: int) -> Path:
    """Write the mesh-heavy robot into ``out_dir``; returns its MJCF's path."""
    out_dir.mkdir(parents=True, exist_ok=True)
    meshes = out_dir / "meshes"
    meshes.mkdir(exist_ok=True)
    spec = mujoco.MjSpec.from_file(str(SOURCE))
    model = spec.compile()
    spec.meshdir = str(meshes)  # absolute while compiling here; written relative below
    sphere, faces = grid_sphere(triangles)
    for g in range(model.ngeom):
        body = spec.body(mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_BODY, int(model.geom_bodyid[g])))
        name = f"part_{g:02d}"
        points = shape_points(sphere, int(model.geom_type[g]), model.geom_size[g])
        write_stl(meshes / f"{name}.stl", points, faces)
        spec.add_mesh(name=name, file=f"{name}.stl")
        body.add_geom(
            name=f"{name}_visual",
            type=mujoco.mjtGeom.mjGEOM_MESH,
            meshname=name,
            pos=model.geom_pos[g],
            quat=model.geom_quat[g],
            contype=0,
            conaffinity=0,
            group=VISUAL_GROUP,
            mass=0.0,
            rgba=model.geom_rgba[g],
        )
    for geom in spec.geoms:
        if geom.type != mujoco.mjtGeom.mjGEOM_MESH:
            geom.group = COLLISION_GROUP
    spec.modelname = "meshy"
    path = out_dir / "robot.xml"
    comment = (
        f"<!-- Written by tests/data/robots/make_meshy.py: kid_unlimited with {model.ngeom} visual meshes of "
        f"{len(faces)} triangles each; its primitives are the collision geoms (group {COLLISION_GROUP}). -->\n"
    )
    xml = spec.to_xml().replace(f'meshdir="{meshes}', 'meshdir="meshes', 1)
    path.write_text(comment + xml)
    return path


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("out_dir", type=Path, help="where to write robot.xml and meshes/")
    parser.add_argument("--triangles", type=int, default=30_000, help="triangles per part (default 30000)")
    args = parser.parse_args(argv)
    path = build(args.out_dir, args.triangles)
    print(path)
    return 0


if __name__ == "__main__":
    sys.exit(main())
