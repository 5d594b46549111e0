"""The limbs of a humanoid, found from its kinematic tree alone (no names are read).

From the trunk (the body with the free joint) every leaf body is the end of a chain of
joints. The two chains reaching lowest, one on each side, are the legs; of the others, the
one ending highest near the middle is the neck, the longest on each side are the arms; the
joints the neck and the arms share before they part are the waist. Sides and heights are
read in the trunk's frame at the MJCF's reference pose, with +x forward and +y left (the
MuJoCo convention).
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from robot_idle.errors import ModelError
from robot_idle.geometry.side import Side
from robot_idle.robot.transmission import linked_joint, tendon_drive


@dataclass(frozen=True)
class Limb:
    """A chain of driven joints from the trunk (or the waist) to ``end_body``."""

    kind: str  # "leg" | "arm" | "neck" | "waist"
    side: Side | None
    joints: tuple[int, ...]  # MuJoCo joint ids, trunk first
    end_body: int


@dataclass(frozen=True)
class Limbs:
    trunk_body: int
    legs: dict[Side, Limb]
    arms: dict[Side, Limb]
    neck: Limb | None
    waist: Limb | None
    other_joints: tuple[int, ...]  # driven joints on no limb (grippers, tails, toes of a third leg...)

    def limb_of(self, joint: int) -> Limb | None:
        for limb in (*self.legs.values(), *self.arms.values(), self.neck, self.waist):
            if limb is not None and joint in limb.joints:
                return limb
        return None


def free_trunk(model: mujoco.MjModel) -> int:
    """The body carrying a free joint (the floating base); the largest such subtree if several."""
    bodies = [int(model.jnt_bodyid[j]) for j in range(model.njnt) if model.jnt_type[j] == mujoco.mjtJoint.mjJNT_FREE]
    if not bodies:
        raise ModelError("the MJCF has no free joint: a standing robot needs a floating trunk (add <freejoint/>)")
    return max(bodies, key=lambda b: int(np.sum(model.body_rootid == model.body_rootid[b])))


def _on_joint(model: mujoco.MjModel) -> set[int]:
    return {
        int(model.actuator_trnid[a, 0])
        for a in range(model.nu)
        if int(model.actuator_trntype[a]) == int(mujoco.mjtTrn.mjTRN_JOINT)
    }


def servo_side_joints(model: mujoco.MjModel) -> set[int]:
    """Joints a servo turns that a joint equality ties to another, undriven joint: the servo's
    side of a linkage, not a joint of the robot's kinematics."""
    actuated = _on_joint(model)
    return {j for j in actuated if linked_joint(model, j, actuated) is not None}


def driven_joints(model: mujoco.MjModel) -> list[tuple[int, int]]:
    """(joint id, actuator id) of each hinge or slide joint driven by an actuator, in actuator
    order. A servo on a fixed tendon over several joints (a differential) takes the first of
    them not yet taken, so the two servos of a pair name its two joints; a servo whose own
    joint a joint equality ties to an undriven joint (a linkage) drives that joint."""
    out: list[tuple[int, int]] = []
    taken: set[int] = set()
    actuated = _on_joint(model)
    for a in range(model.nu):
        drive = tendon_drive(model, a)
        if drive is None and int(model.actuator_trntype[a]) != int(mujoco.mjtTrn.mjTRN_JOINT):
            continue
        if drive is None:
            own = int(model.actuator_trnid[a, 0])
            through = linked_joint(model, own, actuated)
            joints = [own if through is None else through]
        else:
            joints = list(drive.joints)
        for j in joints:
            if j not in taken and int(model.jnt_type[j]) in (
                int(mujoco.mjtJoint.mjJNT_HINGE),
                int(mujoco.mjtJoint.mjJNT_SLIDE),
            ):
                out.append((j, a))
                taken.add(j)
                break
    return out


def geom_corners(model: mujoco.MjModel, data: mujoco.MjData, geom: int) -> np.ndarray:
    """(8, 3) world corners of a geom's bounding box (its own frame's axes)."""
    centre, half = model.geom_aabb[geom, :3], model.geom_aabb[geom, 3:]
    signs = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)], dtype=float)
    local = centre + signs * half
    rot = data.geom_xmat[geom].reshape(3, 3)
    return data.geom_xpos[geom] + local @ rot.T


def subtree(model: mujoco.MjModel, root: int) -> list[int]:
    """``root`` and every body below it."""
    out = [root]
    for b in range(root + 1, model.nbody):
        parent = int(model.body_parentid[b])
        if parent in out:
            out.append(b)
    return out


def _path(model: mujoco.MjModel, body: int, trunk: int) -> list[int]:
    chain = []
    while body != trunk and body > 0:
        chain.append(body)
        body = int(model.body_parentid[body])
    return chain


def find_limbs(model: mujoco.MjModel, data: mujoco.MjData) -> Limbs:
    """Legs, arms, neck and waist of the robot posed in ``data`` (its reference pose)."""
    trunk = free_trunk(model)
    driven = {j for j, _ in driven_joints(model)}
    rot = data.xmat[trunk].reshape(3, 3)
    origin = data.xpos[trunk]
    bodies = subtree(model, trunk)
    children = {b: [c for c in bodies if int(model.body_parentid[c]) == b and c != b] for b in bodies}
    # A linkage's servo horn is a body of its own, not the end of a limb.
    horns = {int(model.jnt_bodyid[j]) for j in servo_side_joints(model)}
    leaves = [b for b in bodies if not children[b] and b != trunk and not set(_path(model, b, trunk)) & horns]

    def path_joints(body: int) -> tuple[int, ...]:
        chain = []
        while body != trunk:
            chain.append(body)
            body = int(model.body_parentid[body])
        joints: list[int] = []
        for b in reversed(chain):
            start, count = int(model.body_jntadr[b]), int(model.body_jntnum[b])
            joints.extend(j for j in range(start, start + count) if j in driven)
        return tuple(joints)

    def lowest_z(body: int, own_only: bool = False) -> float:
        members = [body] if own_only else subtree(model, body)
        geoms = [g for b in members for g in range(model.ngeom) if model.geom_bodyid[g] == b]
        if not geoms:
            return float((rot.T @ (data.xpos[body] - origin))[2])
        return min(float((rot.T @ (geom_corners(model, data, g) - origin).T)[2].min()) for g in geoms)

    def local(body: int) -> np.ndarray:
        return rot.T @ (data.xpos[body] - origin)

    chains = {leaf: path_joints(leaf) for leaf in leaves}
    chains = {leaf: c for leaf, c in chains.items() if c}
    trunk_bottom = lowest_z(trunk, own_only=True)
    legs: dict[Side, Limb] = {}
    for side, sign in ((Side.LEFT, 1.0), (Side.RIGHT, -1.0)):
        candidates = [
            leaf for leaf, c in chains.items() if sign * local(leaf)[1] > 0 and lowest_z(leaf) < trunk_bottom - 0.02
        ]
        if candidates:
            leaf = min(candidates, key=lowest_z)
            legs[side] = Limb("leg", side, chains[leaf], leaf)
    if len(legs) < 2:
        raise ModelError(
            "found no pair of legs (a chain of joints reaching below the trunk on each side, +y being left)"
        )
    leg_joints = {j for leg in legs.values() for j in leg.joints}
    upper = {leaf: c for leaf, c in chains.items() if not set(c) & leg_joints}
    neck_leaf = None
    if upper:
        # The neck ends highest above the trunk and nearest the middle.
        best = max(upper, key=lambda leaf: local(leaf)[2] - 2.0 * abs(local(leaf)[1]))
        if local(best)[2] > 0 and abs(local(best)[1]) < 0.5 * max(local(best)[2], 1e-6):
            neck_leaf = best
    arms: dict[Side, Limb] = {}
    arm_leaves: dict[Side, int] = {}
    for side, sign in ((Side.LEFT, 1.0), (Side.RIGHT, -1.0)):
        candidates = [leaf for leaf in upper if leaf != neck_leaf and sign * local(leaf)[1] > 0]
        if candidates:
            arm_leaves[side] = max(candidates, key=lambda leaf: (len(upper[leaf]), -local(leaf)[2]))
    # The waist: the joints every upper chain shares from the trunk on.
    upper_chains = [upper[leaf] for leaf in (*arm_leaves.values(), *([neck_leaf] if neck_leaf else []))]
    shared: list[int] = []
    if len(upper_chains) >= 2:
        for joints in zip(*upper_chains):
            if len(set(joints)) != 1:
                break
            shared.append(joints[0])
    waist = Limb("waist", None, tuple(shared), int(model.jnt_bodyid[shared[-1]])) if shared else None
    for side, leaf in arm_leaves.items():
        own = tuple(j for j in upper[leaf] if j not in shared)
        if own:
            arms[side] = Limb("arm", side, own, leaf)
    neck = None
    if neck_leaf is not None:
        own = tuple(j for j in upper[neck_leaf] if j not in shared)
        if own:
            neck = Limb("neck", None, own, neck_leaf)
    on_limbs = leg_joints | set(shared)
    for limb in (*arms.values(), *([neck] if neck else [])):
        on_limbs |= set(limb.joints)
    other = tuple(j for j, _ in driven_joints(model) if j not in on_limbs)
    return Limbs(trunk, legs, arms, neck, waist, other)
