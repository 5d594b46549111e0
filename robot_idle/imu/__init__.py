"""IMU sources for real robots."""
