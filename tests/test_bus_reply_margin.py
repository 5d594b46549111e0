"""The status margin follows the replies' measured silences, between the file's floor and ceiling."""

from __future__ import annotations

import pytest

from robot_idle.bus.reply_margin import HEADROOM, WINDOW_S, ReplyMargin, silence_histogram


def test_a_quiet_bus_stays_at_the_floor() -> None:
    margin = ReplyMargin(4.0, 25.0)
    for k in range(1000):
        margin.observe(0.3 + 0.001 * k, now_ms=k * 10.0)
    assert margin.margin_ms(10_000.0) == 4.0 and margin.highest_ms == 4.0


def test_a_long_silence_raises_it_with_headroom_for_the_window_then_it_falls_back() -> None:
    margin = ReplyMargin(4.0, 25.0)
    margin.observe(8.0, now_ms=1000.0)
    assert margin.margin_ms(1000.0) == pytest.approx(HEADROOM * 8.0)
    # Still up well inside the window, shorter silences since or not.
    margin.observe(1.0, now_ms=1000.0 + 500.0 * WINDOW_S)
    assert margin.margin_ms(1000.0 + 800.0 * WINDOW_S) == pytest.approx(HEADROOM * 8.0)
    # Past the window (and its last slice) the long silence is forgotten.
    assert margin.margin_ms(1000.0 + 1000.0 * WINDOW_S + 1000.0 * WINDOW_S / 10) == 4.0
    assert margin.highest_ms == pytest.approx(HEADROOM * 8.0)


def test_never_above_the_ceiling() -> None:
    margin = ReplyMargin(4.0, 25.0)
    margin.observe(40.0, now_ms=0.0)
    assert margin.margin_ms(0.0) == 25.0


def test_a_silence_past_twice_the_ceiling_is_counted_but_moves_nothing() -> None:
    margin = ReplyMargin(4.0, 25.0)
    margin.observe(300.0, now_ms=0.0)  # a host frozen for 300 ms: no reply the margin could wait for
    assert margin.margin_ms(0.0) == 4.0
    assert silence_histogram(margin.silence_counts)[">50"] == 1


def test_floor_and_ceiling_are_checked() -> None:
    with pytest.raises(ValueError):
        ReplyMargin(10.0, 5.0)
    with pytest.raises(ValueError):
        ReplyMargin(0.0, 5.0)


def test_the_silences_are_counted_by_range_for_the_report() -> None:
    margin = ReplyMargin(4.0, 25.0)
    for silence in (0.5, 0.5, 3.0, 30.0, 80.0):
        margin.observe(silence, now_ms=0.0)
    counts = silence_histogram(margin.silence_counts)
    assert counts["<1"] == 2 and counts["2-4"] == 1 and counts["25-50"] == 1 and counts[">50"] == 1
    assert sum(counts.values()) == 5
