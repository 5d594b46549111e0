"""Where the pieces are composed: settings, the alive behaviour, a simulated run, a run on real servos."""
