"""The stack value: push / pop semantics of DESIGN §3.2, no-ops that say so, immutability."""

import pytest

from runtime.stack import Stack, StackError

PAPER = Stack(("e_walk", "e_chest", "e_G", "e_theta", "e_vert"))


def test_push_at_the_lowest_priority():
    edit = PAPER.push("e_3D")
    assert edit.changed
    assert edit.stack.tasks[-1] == "e_3D"
    assert PAPER.tasks[-1] == "e_vert"  # the original value is untouched
    assert "lowest priority" in edit.message


def test_push_after_and_before():
    after = PAPER.push("e_3D", after="e_theta").stack
    assert after.tasks == ("e_walk", "e_chest", "e_G", "e_theta", "e_3D", "e_vert")
    before = PAPER.pop("e_chest").stack.push("e_chest", before="e_G").stack
    assert before.tasks == PAPER.tasks
    assert PAPER.push("x", after="e_vert").stack.tasks[-1] == "x"
    assert PAPER.push("x", before="e_walk").stack.tasks[0] == "x"


def test_push_of_a_present_task_and_pop_of_an_absent_one_are_no_ops():
    edit = PAPER.push("e_G")
    assert not edit.changed and edit.stack is PAPER
    assert "already in the stack" in edit.message
    edit = PAPER.pop("e_3D")
    assert not edit.changed and edit.stack is PAPER
    assert "not in the stack" in edit.message


def test_pop_keeps_the_order_of_the_others():
    edit = PAPER.pop("e_G")
    assert edit.changed
    assert edit.stack.tasks == ("e_walk", "e_chest", "e_theta", "e_vert")
    assert "e_walk > e_chest > e_theta > e_vert" in edit.message


def test_missing_anchor_pushes_at_the_lowest_priority_and_says_why():
    edit = PAPER.push("e_3D", after="e_missing")
    assert edit.stack.tasks[-1] == "e_3D"
    assert "e_missing is not in the stack" in edit.message


def test_malformed_edits():
    with pytest.raises(StackError, match="not both"):
        PAPER.push("x", after="e_G", before="e_G")
    with pytest.raises(StackError, match="twice"):
        Stack(("a", "b", "a"))
    with pytest.raises(StackError, match="not in the stack"):
        PAPER.level("nope")
    assert PAPER.level("e_walk") == 0 and len(PAPER) == 5 and "e_G" in PAPER
    assert str(Stack()) == "(empty)"
