"""``sotlang replay`` (issue 16, item 6): the controller on a recorded run's sensor stream.

With the run's own mission it commands the same references, bit for bit, and writes the same
log; with another it shows what that mission would have commanded on the very same stream,
beside the recorded robot's truth; a mission the stream cannot serve is refused at its line."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

import sotlang
from runtime.engine import RunOptions, run_mission
from sotlang.cli import main
from sotlang.compiler import compile_mission
from sotlang.execution import mission_source
from sotlang.summary_text import describe

SHOWCASE = Path(__file__).resolve().parents[2] / "missions" / "grasp_while_walking.sot"
TIMING = ("solve_ms", "tick_ms")


def record(out: Path, mode: str, perception: str, text: str | None = None) -> Path:
    """A recorded run of the showcase's first steps (or of ``text``)."""
    source = SHOWCASE.read_text() if text is None else text
    checked = sotlang.loads(source, str(SHOWCASE))
    options = RunOptions(
        out=out,
        mode=mode,
        perception=perception,
        video=False,
        frames=False,
        plots=False,
        report=False,
        max_time=2.6,  # the first steps of the walk, the ball drifting
        record=True,
        mission_source=mission_source(checked, {}),
    )
    run_mission(compile_mission(checked), options)
    return out


@pytest.fixture(scope="module")
def kinematic_run(tmp_path_factory) -> Path:
    return record(tmp_path_factory.mktemp("kinematic") / "run", "kinematic", "oracle")


def replay(run_dir: Path, out: Path, **options: object) -> dict:
    summary = sotlang.replay(run_dir, out=out, report=False, progress=False, **options)
    return dict(summary)


def summary_joints(run_dir: Path) -> list[str]:
    return [str(j) for j in np.load(run_dir / "log.npz")["controlled_joints"]]


def assert_same_log(a: Path, b: Path) -> None:
    la, lb = np.load(a / "log.npz"), np.load(b / "log.npz")
    assert la.files == lb.files
    for name in la.files:
        if name not in TIMING:
            assert np.array_equal(la[name], lb[name], equal_nan=la[name].dtype.kind == "f"), name


def events(run_dir: Path) -> list[dict]:
    return [json.loads(line) for line in (run_dir / "events.jsonl").read_text().splitlines()]


@pytest.mark.slow
@pytest.mark.parametrize(("mode", "perception"), [("kinematic", "oracle"), ("dynamic", "camera")])
def test_a_replay_with_the_runs_mission_commands_the_same_bit_for_bit(tmp_path, mode, perception):
    run_dir = record(tmp_path / "run", mode, perception)
    summary = replay(run_dir, tmp_path / "replay")
    r = summary["replay"]
    assert summary["backend"] == "replay" and "replay" in summary["mode_label"]
    assert r["commands_identical"] and r["first_difference"] is None
    assert r["commands_compared"] == r["ticks"] == r["recorded_ticks"] == 520  # 2.6 s at 200 Hz
    assert_same_log(run_dir, tmp_path / "replay")  # the estimates, the pixels, the truth
    recorded, replayed = events(run_dir), events(tmp_path / "replay")
    assert recorded[:-1] == replayed[:-1]  # the last: the outcome, which names the recording
    assert "the recording's length" in replayed[-1]["why"][0]
    if perception == "camera":
        images = list((run_dir / "recording" / "images").iterdir())
        assert len(images) == 2 * 78  # two cameras, 2.6 s at 30 Hz
        stats = summary["perception_stats"]["objects"]["ball"]
        assert stats["stereo"]["both"] > 0  # the ball was seen in the replayed images


@pytest.mark.slow
def test_another_mission_shows_what_it_would_have_commanded(kinematic_run, tmp_path):
    """A stronger centring gain on the same stream: the commands part from the first tick the
    centring task acts, the recorded robot's truth stays the run's."""
    other = tmp_path / "other.sot"
    text = SHOWCASE.read_text().replace(
        "center(ball, camera: left)           gain 4 /s",
        "center(ball, camera: left)           gain 8 /s",
    )
    assert text != SHOWCASE.read_text()
    other.write_text(text)
    summary = replay(kinematic_run, tmp_path / "replay", mission=other)
    r = summary["replay"]
    diff, largest = r["first_difference"], r["largest_difference"]
    assert not r["commands_identical"] and diff["field"] in ("joints", "rates")
    assert diff["tick"] < 10 and diff["replayed"] != diff["recorded"]
    assert diff["joint"] in summary_joints(tmp_path / "replay")  # named by its joint
    assert r["commands_compared"] == 520 and 0 < r["ticks_differing"] <= 520  # all compared
    assert largest["difference"] > 1e-3 and largest["joint"].startswith(("head", "torso"))
    text = describe(summary)
    assert "first differ" in text and "followed the recorded run's commands" in text
    a, b = np.load(kinematic_run / "log.npz"), np.load(tmp_path / "replay" / "log.npz")
    assert np.array_equal(a["q"], b["q"]) and np.array_equal(
        a["object/ball/world"], b["object/ball/world"]
    )
    assert not np.array_equal(a["q_ref"], b["q_ref"])  # what it would have commanded


def test_a_mission_the_stream_cannot_serve_is_refused_at_its_lines(kinematic_run, tmp_path):
    text = SHOWCASE.read_text()
    text = text.replace("control 200 Hz", "control 100 Hz").replace("at 30 Hz", "at 15 Hz")
    other = tmp_path / "other.sot"
    other.write_text(text)
    with pytest.raises(sotlang.MissionError) as caught:
        replay(kinematic_run, tmp_path / "replay", mission=other)
    found = {(d.code, d.span.line) for d in caught.value.diagnostics}
    lines = text.splitlines()
    assert found == {
        ("E706", lines.index("control 100 Hz") + 1),
        ("E706", lines.index("camera left, right at 15 Hz") + 1),
    }
    assert not (tmp_path / "replay").exists()  # nothing was run


def test_the_oracle_knows_only_the_recorded_objects(kinematic_run, tmp_path):
    text = SHOWCASE.read_text().replace(
        "object ball",
        "object cube = sphere(radius: 3 cm, color: blue, at: (1, 0, 1) m)\nobject ball",
    )
    other = tmp_path / "other.sot"
    other.write_text(text)
    with pytest.raises(sotlang.MissionError, match="no object 'cube'"):
        replay(kinematic_run, tmp_path / "replay", mission=other)


def test_the_command_line_replays_and_refuses(kinematic_run, tmp_path, capsys):
    assert main(["replay", str(kinematic_run), "--out", str(tmp_path / "r"), "--no-report"]) == 1
    out = capsys.readouterr().out
    assert "to the bit at every one of the 520 ticks" in out  # a failure: the 2.6 s ended it
    (tmp_path / "bare").mkdir()
    (tmp_path / "bare" / "summary.json").write_text("{}")
    assert main(["replay", str(tmp_path / "bare")]) == 2
    assert "without --no-record" in capsys.readouterr().err
    assert main(["replay", str(tmp_path / "none")]) == 2


def test_a_replay_never_replaces_a_recording_and_says_what_is_wrong(
    kinematic_run, tmp_path, capsys
):
    """--out on the run being replayed (or another recorded run) is refused, the recording
    kept; a damaged recording and a replay's own directory are refused with what to do."""
    before = sorted(p.name for p in (kinematic_run / "recording").iterdir())
    assert main(["replay", str(kinematic_run), "--out", str(kinematic_run)]) == 2
    assert "the run being replayed" in capsys.readouterr().err
    assert sorted(p.name for p in (kinematic_run / "recording").iterdir()) == before
    damaged = tmp_path / "damaged"
    damaged.mkdir()
    (damaged / "summary.json").write_text("{}")
    (damaged / "recording").mkdir()
    (damaged / "recording" / "recording.json").write_text("{not json")
    assert main(["replay", str(damaged)]) == 2
    assert "the run directory is damaged" in capsys.readouterr().err
    assert main(["replay", str(kinematic_run), "--out", str(tmp_path / "r"), "--no-report"]) == 1
    capsys.readouterr()
    assert main(["replay", str(tmp_path / "r")]) == 2
    assert "a replay's directory" in capsys.readouterr().err
    assert main(["replay", str(kinematic_run), "--set", "nope=1 m"]) == 2  # an unknown const


def test_set_replaces_constants_on_top_of_those_the_run_had():
    """The recorded mission is compiled again with the run's --set, and replay's on top."""
    from sotlang.replaying import recorded_mission

    meta = {
        "mission": {
            "path": str(SHOWCASE),
            "text": SHOWCASE.read_text(),
            "overrides": {"d_max": "0.7 m", "ready": "(0, -50, 30, -90, 0, 0, 0) deg"},
        }
    }
    checked, merged = recorded_mission(meta, SHOWCASE.parent, {"d_max": "0.6 m"})
    assert merged == {"d_max": "0.6 m", "ready": "(0, -50, 30, -90, 0, 0, 0) deg"}
    assert (
        checked.consts["d_max"].value == pytest.approx(0.6) and checked.consts["d_max"].overridden
    )
    assert checked.consts["ready"].overridden
