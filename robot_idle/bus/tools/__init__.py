"""Bring-up tools that talk to servos outside the loop: scan, id assignment, calibration, EEPROM setup."""
