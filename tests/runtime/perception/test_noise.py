"""Noise parameters and the delay line."""

import pytest

from runtime.perception.errors import PerceptionError
from runtime.perception.noise import DelayLine, PerceptionNoise


def test_parameters_are_checked_all_at_once():
    with pytest.raises(PerceptionError, match=r"pixel_sigma=-1.*latency=-0\.1"):
        PerceptionNoise(pixel_sigma=-1.0, latency=-0.1)
    assert PerceptionNoise(drop_rate=0.99).drop_rate == 0.99


def test_delay_line_releases_in_time_order_fifo_on_ties():
    line: DelayLine[str] = DelayLine()
    for t, item in ((0.2, "b"), (0.1, "a"), (0.2, "c"), (0.5, "d")):
        line.push(t, item)
    assert line.pop_ready(0.05) == []
    assert line.pop_ready(0.2) == ["a", "b", "c"]
    assert len(line) == 1
    assert line.pop_ready(1.0) == ["d"]
    line.push(0.935 + 0.1, "e")  # 1.0350000000000001: due at the 1.035 s tick all the same
    assert line.pop_ready(1.035) == ["e"]
