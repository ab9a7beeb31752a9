"""report.html in a real browser: headless Chromium (Debian's ``chromium``) driven over the
DevTools protocol (``tests/chromium.py``). The page loads with no console error and asks for
nothing but itself; a screenshot shows every plot drawn; a click on an event puts the cursor
at its time, a hover on a plot shows the stack there, a drag zooms. How long the page takes
to open is measured and reported (``page_ready_ms``), never asserted."""

from __future__ import annotations

import json
import os
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest
from chromium import Browser, chromium_path, drawn_fraction, element_box, load_page, open_browser

from runtime.reports.page import write_report

# CI installs chromium (.ci/run) and must run this; elsewhere a missing browser skips it
pytestmark = pytest.mark.skipif(
    chromium_path() is None and not os.environ.get("CI"), reason="no chromium installed"
)


@pytest.fixture(scope="module")
def browser() -> Iterator[Browser]:
    with open_browser() as b:
        b.open_page(width=1400, height=900)
        yield b


def _in_view(browser: Browser, selector: str) -> dict[str, float]:
    """The viewport box of ``selector`` once scrolled into the middle of the viewport."""
    box = browser.evaluate(
        f"(() => {{ const e = document.querySelector({json.dumps(selector)}); "
        "e.scrollIntoView({block: 'center'}); const r = e.getBoundingClientRect(); "
        "return {x: r.left, y: r.top, width: r.width, height: r.height}; })()"
    )
    return {k: float(v) for k, v in box.items()}


def _t_at(browser: Browser, panel: str, t: float) -> float:
    """The viewport x of time ``t`` on ``panel``'s plot (the page's own axis)."""
    return float(
        browser.evaluate(
            f"(() => {{ const p = sotReport.panels.find(p => p.spec.id === {json.dumps(panel)});"
            f" return p.overlay.getBoundingClientRect().left + p.tx({t}); }})()"
        )
    )


def test_the_page_loads_with_no_error_and_no_request(
    browser: Browser, run_dir: Path, record_property: Any
) -> None:
    page = write_report(run_dir)
    loaded = load_page(browser, page)
    record_property("page_ready_ms", loaded.ready_ms)
    record_property("page_load_s", loaded.load_s)
    print(f"report.html of {page.stat().st_size / 1e6:.2f} MB: drawn {loaded.ready_ms:.0f} ms "
          f"after the navigation, load event at {loaded.load_s:.2f} s")  # fmt: skip
    assert loaded.problems == []
    assert loaded.ready_ms is not None  # the script ran to its end
    assert [u for u in loaded.requests if not u.startswith("data:")] == [page.as_uri()]


def test_a_screenshot_shows_every_plot_drawn(browser: Browser, run_dir: Path) -> None:
    page = write_report(run_dir)
    load_page(browser, page)
    ids = browser.evaluate("sotReport.panels.map(p => p.spec.id)")
    assert ids == [
        "stack", "image", "image_rate", "gripper", "gripper_rate", "joints", "zmp_x", "zmp_y",
        "zmp_top",
    ]  # fmt: skip
    for pid in ids:
        box = element_box(browser, f"#panel-{pid} .plot")
        assert box["width"] > 500 and box["height"] > 60
        not_white, coloured = drawn_fraction(browser.screenshot(box))
        assert not_white > 0.02, pid  # axes, ticks, the data
        assert coloured > 0.002, pid  # the data's coloured lines or bars
    frame = element_box(browser, "#video-frame")
    assert drawn_fraction(browser.screenshot(frame))[0] > 0.5  # the video's frame at t = 0


def test_clicking_an_event_shows_its_time_in_the_plots(browser: Browser, run_dir: Path) -> None:
    load_page(browser, write_report(run_dir))
    marker = _in_view(browser, '#timeline-track [data-event="2"]')  # push e_3D at t = 1 s
    browser.click(marker["x"] + marker["width"] / 2, marker["y"] + marker["height"] / 2)
    assert browser.evaluate("sotReport.state.cursor") == pytest.approx(1.0)
    assert browser.evaluate("document.getElementById('readout-time').textContent") == (
        "t = 1.000 s"
    )
    stack = browser.evaluate("[...document.querySelectorAll('#readout-stack li')].map(e => "
                             "e.textContent)")  # fmt: skip
    assert stack == ["e_walk", "e_G", "e_3D"]
    assert (
        browser.evaluate("document.querySelector('#events-body tr.current').dataset.event") == "2"
    )
    media = json.loads(browser.evaluate("document.getElementById('report-media').textContent"))
    src = browser.evaluate("document.getElementById('video-frame').src")
    assert src.endswith(media["video"]["frames"][15])  # frame k at k / 15 s
    row = _in_view(browser, '#events-body tr[data-event="4"]')  # pop e_3D at t = 2 s
    browser.click(row["x"] + 20, row["y"] + row["height"] / 2)
    assert browser.evaluate("sotReport.state.cursor") == pytest.approx(2.0)


def test_hovering_a_plot_shows_the_stack_and_a_drag_zooms(browser: Browser, run_dir: Path) -> None:
    load_page(browser, write_report(run_dir))
    box = _in_view(browser, "#panel-stack .plot")
    y = box["y"] + box["height"] / 2
    browser.mouse("mouseMoved", _t_at(browser, "stack", 1.6), y)
    assert browser.evaluate("sotReport.state.cursor") == pytest.approx(1.6, abs=0.01)
    stack = browser.evaluate("[...document.querySelectorAll('#readout-stack li')].map(e => "
                             "e.textContent)")  # fmt: skip
    assert stack == ["e_walk", "e_G", "e_3D"]
    assert browser.evaluate("document.getElementById('readout-phase').textContent") == (
        "phase grasp"
    )
    values = browser.evaluate("document.getElementById('readout-values').textContent")
    assert "u (filtered)" in values and "px" in values
    x0, x1 = _t_at(browser, "stack", 0.5), _t_at(browser, "stack", 1.5)
    browser.mouse("mousePressed", x0, y, buttons=1)
    browser.mouse("mouseMoved", (x0 + x1) / 2, y, buttons=1)
    browser.mouse("mouseMoved", x1, y, buttons=1)
    browser.mouse("mouseReleased", x1, y)
    view = browser.evaluate("[sotReport.state.x0, sotReport.state.x1]")
    assert view == pytest.approx([0.5, 1.5], abs=0.01)
    browser.click(x1, y, count=2)
    browser.evaluate("document.getElementById('reset-zoom').click()")
    assert browser.evaluate("[sotReport.state.x0, sotReport.state.x1]") == pytest.approx([0, 2.995])
    assert browser.console_problems() == []
