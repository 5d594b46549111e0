"""A robot: its description (YAML beside an MJCF), bound to the compiled model, and its body kinematics."""
