"""Argument types the subcommands share: each refuses what no run can mean, before anything starts or moves."""

from __future__ import annotations

import argparse
import math


def positive_seconds(text: str) -> float:
    """A run's length in seconds: a finite number above zero (a NaN or a negative length has no end to run to)."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected seconds, got {text!r}") from None
    if not math.isfinite(value) or value <= 0.0:
        raise argparse.ArgumentTypeError(f"expected a finite number of seconds above 0, got {text!r}")
    return value


def seed_number(text: str) -> int:
    """A random seed: a whole number from 0 (numpy's generators take no negative seed)."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None
    if value < 0:
        raise argparse.ArgumentTypeError(f"expected a whole number from 0, got {text!r}")
    return value
