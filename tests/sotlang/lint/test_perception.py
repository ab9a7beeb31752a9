from __future__ import annotations

import sotlang


def lint_codes(text: str) -> list[str]:
    return [d.code for d in sotlang.lint_text(text)]


BALL = "object ball = sphere(radius: 4 cm, color: {color}, at: (1, 0, 1) m)\n"


def test_visible_needs_a_rendered_camera_and_a_colour(minimal: str) -> None:
    text = minimal.replace("robot talos\n", "robot talos\n" + BALL.format(color="grey"))
    rule = 'when not visible(ball, camera: left): log "lost"\n'
    assert sorted(lint_codes(text + rule)) == ["E601", "W601"]
    rendered = text.replace("robot talos\n", "robot talos\ncamera left at 30 Hz\n")
    assert lint_codes(rendered + rule) == ["W601"]
    red = rendered.replace("color: grey", "color: red")
    assert lint_codes(red + rule) == []


def test_an_unwatched_object_may_be_any_colour(minimal: str) -> None:
    text = minimal.replace("robot talos\n", "robot talos\n" + BALL.format(color="black"))
    assert lint_codes(text) == []
