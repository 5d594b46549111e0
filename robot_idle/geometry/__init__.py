"""Shared vocabulary: poses, sides and rotations, with no dependency beyond numpy and MuJoCo."""
