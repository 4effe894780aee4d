"""The log throttle of floods (:mod:`impulse_ros.nodes.throttle`), on a fake clock."""

from impulse_ros.nodes.throttle import LogThrottle
import pytest


class Clock:
    def __init__(self):
        self.t = 100.0

    def __call__(self):
        return self.t


def test_a_burst_passes_then_lines_are_held_and_counted_into_the_next_window():
    clock = Clock()
    throttle = LogThrottle(period=1.0, burst=3, clock=clock)
    assert [throttle.admit('frame') for _ in range(3)] == [0, 0, 0]
    assert [throttle.admit('frame') for _ in range(5)] == [None] * 5
    clock.t += 0.999
    assert throttle.admit('frame') is None           # the window is still open
    clock.t += 0.001
    assert throttle.admit('frame') == 6              # the new window's first line tells
    assert throttle.admit('frame') == 0              # ... once
    clock.t += 5.0
    assert throttle.admit('frame') == 0              # nothing was held in between


def test_keys_are_throttled_apart():
    clock = Clock()
    throttle = LogThrottle(period=1.0, burst=1, clock=clock)
    assert throttle.admit('frame') == 0 and throttle.admit('frame') is None
    assert throttle.admit('stale') == 0 and throttle.admit('stale') is None
    clock.t += 1.0
    assert throttle.admit('stale') == 1 and throttle.admit('frame') == 1


def test_the_suffix_says_what_was_held_and_nothing_when_nothing_was():
    assert LogThrottle.said(0) == ''
    assert LogThrottle.said(7, ', each on diagnostics') == (
        ' (7 more like it since the last such line, each on diagnostics)')


def test_the_line_to_log_carries_what_was_held_or_is_none_while_held():
    clock = Clock()
    throttle = LogThrottle(period=1.0, burst=1, clock=clock)
    assert throttle.line('frame', 'refused') == 'refused'
    assert throttle.line('frame', 'refused') is None
    assert throttle.line('frame', 'refused') is None
    clock.t += 1.0
    assert throttle.line('frame', 'refused', ', on diagnostics') == (
        'refused (2 more like it since the last such line, on diagnostics)')


@pytest.mark.parametrize('period, burst', [(0.0, 1), (-1.0, 1), (float('nan'), 1), (1.0, 0)])
def test_a_throttle_that_would_pass_nothing_or_everything_is_refused(period, burst):
    with pytest.raises(ValueError, match='period > 0 and burst'):
        LogThrottle(period, burst)
