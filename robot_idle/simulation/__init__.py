"""The simulated robot: the MuJoCo backend, scenes, rendering, and the run monitor of a simulated run."""
