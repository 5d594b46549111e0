"""The loop's runtime: the fixed-rate loop, clocks, timing, what a robot senses, the safety filter, behaviours, the backend interface."""
