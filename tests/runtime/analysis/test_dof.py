"""The DoF report: what each task gets, and which tasks above absorb what it lacks."""

import numpy as np
import pytest

from runtime.analysis import dof_report, stack_dof


def test_independent_tasks_get_all_their_rank():
    rng = np.random.default_rng(0)
    rep = dof_report([("a", rng.normal(size=(3, 10))), ("b", rng.normal(size=(2, 10)))])
    assert [(e.rank, e.available, e.dof_left, e.absorbed_by) for e in rep] == [
        (3, 10, 3, ()),
        (2, 7, 2, ()),
    ]


def test_a_task_inside_the_row_space_of_one_above_is_absorbed_by_it():
    rng = np.random.default_rng(1)
    A = rng.normal(size=(4, 8))
    B = rng.normal(size=(2, 8))
    C = A[:2] + 0.5 * A[2:]  # only A's directions
    rep = dof_report([("A", A), ("B", B), ("C", C)])
    assert rep[2].dof_left == 0 and rep[2].deficit == 2
    assert rep[2].absorbed_by == ("A",)


def test_redundant_coverage_names_every_overlapping_task():
    eye = np.eye(6)
    rep = dof_report([("x", eye[:3]), ("y", eye[:3].copy()), ("z", eye[:2])])
    assert rep[1].dof_left == 0 and rep[1].absorbed_by == ("x",)
    assert rep[2].dof_left == 0 and rep[2].absorbed_by == ("x", "y")  # no single removal frees it


def test_over_determined_stack_runs_out_of_dof():
    rng = np.random.default_rng(2)
    rep = dof_report([(f"t{i}", rng.normal(size=(3, 7))) for i in range(4)])
    assert [e.dof_left for e in rep] == [3, 3, 1, 0]
    assert [e.available for e in rep] == [7, 4, 1, 0]
    assert set(rep[3].absorbed_by) == {"t0", "t1", "t2"}


def plain_mission(stack, extra_tasks=None):
    """The plain-data form of a checked mission (sotlang.plain.to_plain), by hand."""
    tasks = {
        "e_walk": {"kind": "walk", "args": {"plan": "path"}, "gain": 10.0},
        "e_chest": {"kind": "posture", "args": {"group": "torso", "target": 0.0}, "gain": 5.0},
        "e_G": {"kind": "center", "args": {"object": "ball", "camera": "left"}, "gain": 4.0},
        "e_theta": {
            "kind": "gripper_axis",
            "args": {"gripper": "right_gripper", "object": "ball"},
            "gain": 3.0,
        },
        "e_vert": {
            "kind": "vertical",
            "args": {"gripper": "right_gripper", "axis": [0.0, 0.0, 1.0], "normal": None},
            "gain": 2.0,
        },
        "e_3D": {
            "kind": "position",
            "args": {"frame": "right_gripper", "target": "ball"},
            "gain": 3.0,
        },
        **(extra_tasks or {}),
    }
    return {
        "robot": "talos",
        "objects": {"ball": {"shape": "sphere", "args": {"radius": 0.04, "at": [1.4, -0.35, 1.0]}}},
        "plans": {"path": {"kind": "straight", "args": {}}},
        "tasks": tasks,
        "stack": stack,
    }


def test_the_paper_stack_at_half_sitting():
    rep = stack_dof(plain_mission(["e_walk", "e_chest", "e_G", "e_theta", "e_vert", "e_3D"]))
    facts = {e.task: e for e in rep}
    assert [e.task for e in rep] == ["e_walk", "e_chest", "e_G", "e_theta", "e_vert", "e_3D"]
    assert facts["e_walk"].dof_left == 12 and facts["e_chest"].available == 18
    assert facts["e_vert"].rows == 3 and facts["e_vert"].rank == 2  # eq. (25): rank 2
    assert facts["e_3D"].dof_left == 1  # e_θ already regulates X_o and Y_o (paper §III-C.2)
    assert facts["e_3D"].absorbed_by == ("e_theta",)


def test_a_leg_posture_under_the_walk_has_no_dof():
    legs = {"e_legs": {"kind": "posture", "args": {"group": "legs", "target": 0.0}, "gain": 1.0}}
    rep = stack_dof(plain_mission(["e_walk", "e_legs"], legs))
    assert rep[1].dof_left == 0 and rep[1].absorbed_by == ("e_walk",)
    assert rep[1].available == 18


def test_bad_task_arguments_raise():
    from runtime.tasks import TaskError

    bad = {"e_bad": {"kind": "posture", "args": {"group": "tail"}, "gain": 1.0}}
    with pytest.raises(TaskError, match="unknown joint group 'tail'"):
        stack_dof(plain_mission(["e_bad"], bad))
