"""Real servo buses: the bus backend, vendor links, the hardware file, bring-up moves and tools."""
