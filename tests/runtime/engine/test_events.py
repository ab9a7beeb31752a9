"""The event record (runtime/engine/events.py): one typed value, one line of events.jsonl."""

import json

from runtime.engine.events import Event


def test_a_rules_event_is_the_line_events_jsonl_has_always_had():
    event = Event(
        2.5,
        500,
        "push",
        ("walk", "reach"),
        ("distance(right_shoulder, ball) = 0.61 < 0.64",),
        rule=7,
        rule_text="when ...: push reach",
        task="reach",
        changed=True,
        message="",
    )
    line = event.as_json()
    assert list(line) == [
        "t", "tick", "rule", "rule_text", "action", "task", "changed", "message", "stack", "why",
    ]  # fmt: skip
    assert line["stack"] == ["walk", "reach"] and line["why"] == [event.why[0]]
    assert Event.from_json(json.loads(json.dumps(line))) == event


def test_an_engine_event_has_its_details_and_no_rule_fields():
    event = Event(6.4, 1280, "holding", ("walk",), details={"gripper": "g", "object": "ball"})
    line = event.as_json()
    assert line == {
        "t": 6.4,
        "tick": 1280,
        "rule": None,
        "action": "holding",
        "task": None,
        "gripper": "g",
        "object": "ball",
        "stack": ["walk"],
        "why": [],
    }
    assert Event.from_json(line) == event
