"""The paper's pipeline, one tick: estimate, base controller, gestures, whole-body IK, feedback."""
