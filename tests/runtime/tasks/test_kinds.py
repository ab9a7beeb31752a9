"""What each task kind means: its error at known configurations, its rank, its errors."""

import numpy as np
import pytest

from runtime.robots.state import KinematicState
from runtime.tasks import TASK_KINDS, StaticWorld, TaskError, make_task
from runtime.tasks.base import Task
from runtime.tasks.vertical import Vertical
from runtime.walking import LegReference

LANGUAGE_KINDS = {
    "walk",
    "posture",
    "position",
    "orientation",
    "com",
    "center",
    "gripper_axis",
    "vertical",
}


@pytest.fixture(scope="module")
def state(robot):
    return KinematicState(robot, robot.q_reference, "right")


def test_registry_has_exactly_the_language_kinds():
    assert set(TASK_KINDS) == LANGUAGE_KINDS
    for name, cls in TASK_KINDS.items():
        assert cls.kind == name


def test_center_error_is_the_pinhole_projection(robot, state):
    cam = state.placement("left")
    spec = robot.profile.cameras["left"]
    ball = cam.translation + cam.rotation @ np.array([0.2, -0.1, 1.6])
    e = make_task("center", robot, object="ball", camera="left").error(
        state, StaticWorld({"ball": ball})
    )
    np.testing.assert_allclose(e, [0.2 / 1.6, -0.1 / 1.6], atol=1e-12)
    u = spec.width / 2 + spec.focal_px * e[0]  # pixel column, right of centre
    assert u > spec.width / 2
    on_axis = cam.translation + cam.rotation @ np.array([0.0, 0.0, 2.0])
    task = make_task("center", robot, object="ball", camera="left")
    np.testing.assert_allclose(task.error(state, StaticWorld({"ball": on_axis})), 0.0, atol=1e-12)


def test_center_turns_towards_an_object_out_of_view(robot, state):
    """Behind or beside the camera the depth is clamped: the error stays finite, points towards
    the object, and its Jacobian is still the derivative of the error."""
    from runtime.robots.support import integrate_support_fixed

    cam = state.placement("left")
    task = make_task("center", robot, object="ball", camera="left")
    right_behind = cam.translation - 0.5 * cam.rotation[:, 2] + 0.4 * cam.rotation[:, 0]
    world = StaticWorld({"ball": right_behind})
    e, J = task.evaluate(state, world)
    assert np.all(np.isfinite(e)) and e[0] > 1.0  # to the right (image x), large
    assert abs(e[0]) <= 1.0 / 0.1 + 1e-9  # bounded by 1/ζ
    q, h = state.q, 1e-6
    fd = np.zeros_like(J)
    for i in range(J.shape[1]):
        dq = np.zeros(J.shape[1])
        dq[i] = 1.0
        plus = KinematicState(robot, integrate_support_fixed(robot, q, dq, h, "right"), "right")
        minus = KinematicState(robot, integrate_support_fixed(robot, q, dq, -h, "right"), "right")
        fd[:, i] = (task.error(plus, world) - task.error(minus, world)) / (2 * h)
    np.testing.assert_allclose(J, fd, atol=2e-5 * max(1.0, np.abs(fd).max()))


def test_gripper_axis_and_e3d_in_the_grip_frame(robot, state):
    grip = state.placement("right_gripper")
    ball = grip.translation + grip.rotation @ np.array([0.0, 0.0, 0.3])  # on the opening axis
    world = StaticWorld({"ball": ball})
    axis = make_task("gripper_axis", robot, gripper="right_gripper", object="ball")
    np.testing.assert_allclose(axis.error(state, world), 0.0, atol=1e-12)
    e3d = make_task("position", robot, frame="right_gripper", target="ball")
    assert e3d.in_gripper_frame
    np.testing.assert_allclose(e3d.error(state, world), [0.0, 0.0, -0.3], atol=1e-12)
    # at the goal the Jacobian is the paper's L_3D = [I 0] times the grip-frame Jacobian
    at_goal = StaticWorld({"ball": grip.translation})
    np.testing.assert_allclose(
        e3d.jacobian(state, at_goal), state.jacobian("right_gripper", "local")[:3], atol=1e-12
    )


def test_position_of_a_plain_frame_is_in_world_axes(robot, state):
    task = make_task("position", robot, frame="head", target=(1.0, 0.0, 1.0))
    assert not task.in_gripper_frame
    np.testing.assert_allclose(task.error(state, StaticWorld()), state.position("head") - [1, 0, 1])


def test_vertical_error_rank_and_sign(robot, state):
    task = make_task("vertical", robot, gripper="right_gripper")
    world = StaticWorld()
    J = task.jacobian(state, world)
    assert np.linalg.matrix_rank(J, tol=1e-9) == 2
    R = state.rotation("right_gripper")
    e = task.error(state, world)
    frozen = task.frozen(state, world)
    assert isinstance(frozen, Vertical)
    y_ref, w = np.asarray(frozen.normal), frozen.weight
    # the hand hangs down at half-sitting: the opening axis is within 30 deg of the vertical
    s = np.linalg.norm(np.cross(R[:, 2], [0.0, 0.0, 1.0]))
    assert w == pytest.approx((s / 0.5) ** 2) and 0 < w < 1
    np.testing.assert_allclose(e, w * (R[:, 1] - y_ref), atol=1e-12)
    assert np.linalg.norm(y_ref) == pytest.approx(1.0)
    assert abs(y_ref @ R[:, 2]) < 1e-12  # the reference plane contains the opening axis
    assert abs(y_ref @ [0.0, 0.0, 1.0]) < 1e-12  # ... and the vertical
    assert y_ref @ R[:, 1] > 0  # the normal closest to the gripper's own


def test_vertical_fades_out_as_the_opening_axis_nears_the_vertical(robot, state):
    """The plane (vertical, z_rh) is ill-defined when z_rh is vertical: the error goes to zero
    there instead of swinging round, and is full once z_rh is 30 deg or more away."""
    R = state.rotation("right_gripper")
    for axis, expected in ((R[:, 2], 0.0), (-R[:, 2], 0.0)):
        task = make_task("vertical", robot, gripper="right_gripper", axis=tuple(axis))
        assert np.linalg.norm(task.error(state, StaticWorld())) == pytest.approx(expected)
    tilted = R[:, 2] * np.cos(np.radians(40)) + R[:, 0] * np.sin(np.radians(40))
    task = make_task("vertical", robot, gripper="right_gripper", axis=tuple(tilted))
    assert task.frozen(state, StaticWorld()).weight == pytest.approx(1.0)


@pytest.mark.parametrize("seed", range(6))
def test_vertical_float_arithmetic_is_the_vector_formula(robot, seed):
    """evaluate's e and J (floats, R·C·ω) are eq. (24)-(25) written with vectors: e = w(y_rh −
    y_ref), J = −w[y_rh]× J_ω^world, for any axis, either sign of y_ref and a fixed normal."""
    import pinocchio as pin

    from runtime.robots.sampling import random_configuration
    from runtime.tasks.vertical import vertical_reference

    rng = np.random.default_rng(seed)
    state = KinematicState(robot, random_configuration(robot, seed), "left")
    R = state.rotation("right_gripper")
    axis = rng.normal(size=3)
    normal = (None, tuple(rng.normal(size=3)))[seed % 2]
    task = make_task("vertical", robot, gripper="right_gripper", axis=tuple(axis), normal=normal)
    a = axis / np.linalg.norm(axis)
    s = np.linalg.norm(np.cross(R[:, 2], a))
    w = min(1.0, s / 0.5) ** 2
    y_ref = vertical_reference(R[:, 1], R[:, 2], a) if normal is None else np.asarray(normal)
    e, J = task.evaluate(state, StaticWorld())
    np.testing.assert_allclose(e, w * (R[:, 1] - y_ref), rtol=0, atol=1e-15)
    np.testing.assert_array_equal(task.error(state, StaticWorld()), e)
    J_world = -w * pin.skew(R[:, 1]) @ state.jacobian("right_gripper", "world")[3:]
    np.testing.assert_allclose(J, J_world, rtol=0, atol=1e-14)


def test_walk_reference_has_the_pattern_feed_forward(robot, state):
    q_ref = state.group_positions("legs") + 0.01
    qdot_ref = np.linspace(-1, 1, 12)
    world = StaticWorld(legs={"p": LegReference(q_ref, qdot_ref, "right", "right")})
    task = make_task("walk", robot, plan="p")
    e = task.error(state, world)
    np.testing.assert_allclose(e, -0.01)
    np.testing.assert_allclose(task.reference(state, world, 10.0, e), qdot_ref + 0.1)
    J = task.jacobian(state, world)
    np.testing.assert_array_equal(J[:, :12], np.eye(12))  # eq. (6)
    np.testing.assert_array_equal(J[:, 12:], 0.0)


def test_default_reference_is_minus_gain_times_error(robot, state):
    task = make_task("posture", robot, group="torso", target=0.0)
    e = task.error(state, StaticWorld())
    np.testing.assert_allclose(task.reference(state, StaticWorld(), 5.0, e), -5.0 * e)


@pytest.mark.parametrize(
    ("kind", "args", "message"),
    [
        ("postur", {"group": "torso"}, "did you mean 'posture'"),
        ("posture", {"group": "torsoo"}, "did you mean 'torso'"),
        ("posture", {"group": "torso", "target": (0.0, 1.0, 2.0)}, "expected a finite number or 2"),
        ("position", {"frame": "right_griper", "target": "ball"}, "did you mean 'right_gripper'"),
        ("gripper_axis", {"gripper": "head", "object": "ball"}, "unknown gripper 'head'"),
        ("center", {"object": "ball", "camera": "middle"}, "cameras: left, right"),
        ("com", {"target": (1.0,)}, "2 or 3 finite numbers"),
        ("vertical", {"gripper": "right_gripper", "axis": (0, 0, 0)}, "non-zero"),
        ("walk", {"path": "p"}, "task kind 'walk'"),
    ],
)
def test_bad_arguments_name_the_choices(robot, kind, args, message):
    with pytest.raises(TaskError, match=message):
        make_task(kind, robot, **args)


def test_unknown_world_names_are_reported(robot, state):
    from runtime.tasks import UnknownWorldName

    task = make_task("gripper_axis", robot, gripper="right_gripper", object="ball")
    with pytest.raises(UnknownWorldName, match="objects: cube"):
        task.error(state, StaticWorld({"cube": np.zeros(3)}))


def test_com_without_target_holds_the_starting_balance_point(robot, state):
    task = make_task("com", robot)
    assert task.dim == 2
    np.testing.assert_allclose(task.error(state, StaticWorld()), 0.0, atol=1e-12)
    high = make_task("com", robot, target=(0.0, 0.0, 0.8))
    assert high.dim == 3
    assert high.error(state, StaticWorld())[2] == pytest.approx(state.com[2] - 0.8)


def test_a_kind_whose_parameter_shadows_a_task_method_is_refused():
    from dataclasses import dataclass

    from runtime.tasks.base import Task

    with pytest.raises(TaskError, match=r"\['reference'\] shadow Task methods"):

        @dataclass(frozen=True)
        class Bad(Task):
            kind = "bad"
            reference: float = 0.0


@pytest.mark.parametrize("kind", sorted(TASK_KINDS))
def test_jacobian_at_a_known_error_is_evaluates_jacobian_or_none(robot, state, kind, world_around):
    """J from e = error(): evaluate's J bit for bit, or None for a kind whose evaluate makes its
    own e (the controller then calls evaluate)."""
    task = _SAMPLE_TASKS[kind](robot)
    world = world_around(state)
    e = task.error(state, world)
    J = task.jacobian_at(state, world, e)
    e_eval, J_eval = task.evaluate(state, world)
    if J is None:
        assert type(task).evaluate is not Task.evaluate
        return
    assert J.tobytes() == J_eval.tobytes() and e.tobytes() == e_eval.tobytes()


_SAMPLE_TASKS = {
    "center": lambda robot: make_task("center", robot, object="ball", camera="left"),
    "com": lambda robot: make_task("com", robot),
    "gripper_axis": lambda robot: make_task(
        "gripper_axis", robot, gripper="right_gripper", object="cube"
    ),
    "orientation": lambda robot: make_task(
        "orientation", robot, frame="right_gripper", target=(0.0, 0.0, 0.0)
    ),
    "position": lambda robot: make_task("position", robot, frame="right_gripper", target="cube"),
    "posture": lambda robot: make_task("posture", robot, group="torso", target=0.0),
    "vertical": lambda robot: make_task("vertical", robot, gripper="right_gripper"),
    "walk": lambda robot: make_task("walk", robot, plan="path"),
}


def test_ndarray_dot_rounds_as_matmul_for_the_tasks_products():
    """The tasks and the state use ndarray.dot for their small products (less dispatch than @):
    on these shapes and layouts it must give @'s bits, or the rewrite would change results."""
    import pinocchio as pin

    rng = np.random.default_rng(7)
    for _ in range(300):
        J6 = rng.normal(size=(6, 30))
        L = rng.normal(size=(2, 6))
        assert (L @ J6).tobytes() == L.dot(J6).tobytes()  # center, gripper_axis
        D, V = rng.normal(size=(2, 3)), rng.normal(size=(3, 6))
        assert (D @ V @ J6).tobytes() == D.dot(V).dot(J6).tobytes()  # center, clamped
        S = pin.skew(rng.normal(size=3))
        assert (S @ J6[3:]).tobytes() == S.dot(J6[3:]).tobytes()  # position, grip frame
        R = pin.SE3.Random().rotation  # column-major, as placements give it
        p, a = rng.normal(size=3), rng.normal(size=3)
        assert (p @ R).tobytes() == p.dot(R).tobytes()  # object_in_frame, position
        Sz = pin.skew(R[:, 2])
        assert (Sz @ a).tobytes() == Sz.dot(a).tobytes()  # vertical_reference: z_rh × a
        C = np.array([[0.0, 0.0, -1.0], [0.0, 0.0, 0.0], [1.0, 0.0, 0.0]])
        assert (R @ C @ J6[3:]).tobytes() == R.dot(C).dot(J6[3:]).tobytes()  # vertical's J
        assert float(a @ R[:, 1]) == float(a.dot(R[:, 1]))
        Jf, T = rng.normal(size=(6, 38)), rng.normal(size=(38, 30))
        assert (Jf @ T).tobytes() == Jf.dot(T).tobytes()  # support_fixed
        A, B = np.asfortranarray(rng.normal(size=(6, 6))), rng.normal(size=(6, 30))
        assert (A @ -B).tobytes() == A.dot(-B).tobytes()  # base_map
