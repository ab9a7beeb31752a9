"""``sotlang robots``, ``sotlang robot check`` and profiles in a user's folders (--robots DIR,
SOTLANG_ROBOTS): what a user writing a profile for a new robot sees."""

import copy
import re
from pathlib import Path

import numpy as np
import pytest
import yaml

from runtime.errors import ProfileError
from runtime.robots import profile as profiles
from runtime.robots.profile import ROBOTS_ENV, available_robots, load_profile, load_profile_file
from sotlang.cli import main

TALOS = yaml.safe_load(load_profile("talos").path.read_text(encoding="utf-8"))
MISSION = """mission reach_with_my_robot
robot {robot}
task e_arm = posture(right_arm, (0, 0, 0, -1.2, 0, 0, 0) rad) gain 2 /s
stack e_arm
when time > 1 s: succeed
"""


@pytest.fixture(autouse=True)
def no_user_folders(monkeypatch):
    """Each test starts with no user folder; what ``--robots`` adds is undone after it."""
    monkeypatch.setenv(ROBOTS_ENV, "")


def write_profile(folder: Path, name: str, change=None) -> Path:
    """A copy of Talos's profile named ``name`` (its model files from the installed wheel)."""
    raw = copy.deepcopy(TALOS)
    raw["name"] = name
    raw["description"] = f"{name}: Talos under another name. For tests."
    if change is not None:
        change(raw)
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / f"{name}.yaml"
    path.write_text(yaml.safe_dump(raw, sort_keys=False), encoding="utf-8")
    return path


def test_robots_lists_the_shipped_and_the_users_profiles(tmp_path, capsys):
    write_profile(tmp_path, "mytalos")
    assert main(["robots", "--robots", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert re.search(r"^talos +PAL Robotics Talos", out, re.M) and "shipped" in out
    assert "mytalos" in out and str(tmp_path / "mytalos.yaml") in out
    assert "30 controlled joints, 2 cameras (left, right)" in out


def test_the_environment_variable_names_folders_too(tmp_path, monkeypatch):
    write_profile(tmp_path / "a", "first")
    write_profile(tmp_path / "b", "second")
    monkeypatch.setenv(ROBOTS_ENV, f"{tmp_path / 'a'}:{tmp_path / 'b'}")
    assert {"first", "second", "talos"} <= set(available_robots())
    assert load_profile("second").path == (tmp_path / "b" / "second.yaml").resolve()


def test_a_users_profile_stands_in_for_a_shipped_one_of_the_same_name(tmp_path, monkeypatch):
    write_profile(tmp_path, "talos", lambda raw: raw.update(description="my own Talos. Yes."))
    monkeypatch.setenv(ROBOTS_ENV, str(tmp_path))
    assert load_profile("talos").description == "my own Talos. Yes."


def test_a_mission_names_a_users_robot_only_when_its_folder_is_given(tmp_path, capsys):
    write_profile(tmp_path / "robots", "mytalos")
    mission = tmp_path / "m.sot"
    mission.write_text(MISSION.format(robot="mytalos"), encoding="utf-8")
    assert main(["lint", str(mission)]) == 1
    out = capsys.readouterr().out
    assert "error[E204]: unknown robot 'mytalos'" in out
    assert main(["lint", "--robots", str(tmp_path / "robots"), str(mission)]) == 0
    mission.write_text(MISSION.format(robot="unitree_g1"), encoding="utf-8")
    assert main(["lint", "--robots", str(tmp_path / "robots"), str(mission)]) == 1
    out = capsys.readouterr().out
    assert f"no unitree_g1.yaml in {tmp_path / 'robots'}" in out


def test_a_folder_that_is_not_one_is_misuse(tmp_path, capsys):
    assert main(["robots", "--robots", str(tmp_path / "nowhere")]) == 2
    assert "--robots" in capsys.readouterr().err
    profile = tmp_path / "g1.yaml"
    profile.write_text("name: g1\n", encoding="utf-8")
    assert main(["robots", "--robots", str(profile)]) == 2
    assert f"a file; --robots names the folder that holds profiles (--robots {tmp_path})" in (
        capsys.readouterr().err
    )


def test_a_profile_that_is_not_yaml_says_where(tmp_path):
    path = tmp_path / "broken.yaml"
    path.write_text("name: broken\nmodel: {urdf: a.urdf\n", encoding="utf-8")
    with pytest.raises(
        ProfileError, match=r"broken\.yaml:3:1: not valid YAML: expected ',' or '}'"
    ):
        load_profile_file(path)


def test_an_unknown_robot_names_the_folders_searched(tmp_path, monkeypatch):
    monkeypatch.setenv(ROBOTS_ENV, str(tmp_path))
    with pytest.raises(ProfileError, match=rf"unknown robot 'hrp9'.*searched {tmp_path}"):
        load_profile("hrp9")


def test_a_profile_is_named_after_its_file(tmp_path, monkeypatch):
    path = write_profile(tmp_path, "renamed")
    path.rename(tmp_path / "other.yaml")
    monkeypatch.setenv(ROBOTS_ENV, str(tmp_path))
    with pytest.raises(ProfileError, match=r"its name is 'renamed'.*file's stem \('other'\)"):
        load_profile("other")


def test_a_profile_without_a_package_reads_its_files_beside_it(tmp_path):
    source = profiles.ModelSource(None, "urdf/r.urdf", "r.srdf", "home", "base", tmp_path)
    (tmp_path / "urdf").mkdir()
    (tmp_path / "urdf" / "r.urdf").write_text(
        '<robot name="r"><link name="base"><visual><geometry>'
        '<mesh filename="meshes/base.stl"/></geometry></visual></link>'
        '<link name="b"><visual><geometry><mesh filename="package://other/b.stl"/>'
        "</geometry></visual></link></robot>",
        encoding="utf-8",
    )
    assert source.srdf_path() == tmp_path / "r.srdf"
    text = source.urdf_text()
    assert f'filename="{tmp_path / "urdf" / "meshes" / "base.stl"}"' in text
    assert 'filename="package://other/b.stl"' in text  # a URI is left as it is


def test_robot_check_passes_talos(tmp_path, capsys):
    assert main(["robot", "check", "talos", "--out", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "MuJoCo model: the same 32 joints and limits" in out
    assert "camera left: 320x240 px" in out and "no problem found" in out
    assert (tmp_path / "talos_left.png").stat().st_size > 1000


def test_robot_check_lists_every_name_the_urdf_lacks_at_once(tmp_path, capsys):
    def break_it(raw):
        raw["joint_groups"]["right_arm"][6] = "arm_right_8_joint"
        raw["frames"]["head"]["parent"] = "head_3_link"

    path = write_profile(tmp_path, "broken", break_it)
    assert main(["robot", "check", str(path)]) == 1
    out = capsys.readouterr().out
    assert (
        "joint group right_arm (and joint group upper_body, joint group controlled): "
        "'arm_right_8_joint' is not in the URDF" in out
    )
    assert "did you mean 'arm_right_7_joint'" in out
    assert "frame head's parent: 'head_3_link' is not in the URDF" in out
    assert "2 problems found" in out


def test_robot_check_sees_a_camera_that_looks_at_the_robot(tmp_path, capsys):
    def turn_back(raw):  # 0.6 m in front of the chest, its optical axis (Z) along -x: at it
        for camera in raw["cameras"].values():
            camera.update(parent="torso_2_link", xyz=[0.6, 0.0, 0.0], rpy=[0.0, -1.5708, 0.0])

    path = write_profile(tmp_path, "backwards", turn_back)
    assert main(["robot", "check", str(path)]) == 1
    out = capsys.readouterr().out
    assert "camera left: 320x240 px" in out and "(mounted backwards?)" in out


def test_robot_check_of_no_such_robot_is_misuse(capsys):
    assert main(["robot", "check", "hrp9"]) == 2
    assert "unknown robot 'hrp9'" in capsys.readouterr().err


def test_a_robot_without_an_srdf_gives_its_posture_joint_by_joint(tmp_path):
    from runtime.robots.model import build_robot

    def inline(raw):
        del raw["model"]["srdf"]
        raw["model"]["posture"] = {"leg_left_4_joint": 0.5, "arm_right_4_joint": -1.0}

    robot = build_robot(load_profile_file(write_profile(tmp_path, "nosrdf", inline)))
    q = robot.q_reference
    assert q[robot.joint("leg_left_4_joint").idx_q] == 0.5
    assert q[robot.joint("arm_right_4_joint").idx_q] == -1.0
    lo, hi = robot.model.lowerPositionLimit, robot.model.upperPositionLimit
    assert np.all((lo[7:] <= q[7:]) & (q[7:] <= hi[7:]))  # a joint whose range excludes 0 too


@pytest.mark.parametrize(
    ("posture", "srdf", "message"),
    [
        ({"knee": 0.5}, False, "model.posture names 'knee', not a 1-DoF joint of the URDF"),
        ({"leg_left_4_joint": 9.0}, False, "puts leg_left_4_joint at 9 rad, outside its limits"),
        ("half_sitting", False, "names a posture of the SRDF, but model.srdf is not given"),
    ],
)
def test_a_posture_that_cannot_be_is_a_profile_error(tmp_path, posture, srdf, message):
    from runtime.robots.model import build_robot

    def inline(raw):
        if not srdf:
            del raw["model"]["srdf"]
        raw["model"]["posture"] = posture

    with pytest.raises(ProfileError, match=re.escape(message)):
        build_robot(load_profile_file(write_profile(tmp_path, "bad", inline)))


def test_the_figures_groups_are_groups_of_controlled_joints(tmp_path):
    def figure(raw):
        raw["figures"] = {"joint_velocities": ["torso", "right_hand"]}

    with pytest.raises(ProfileError, match=r"figures\.joint_velocities names 'right_hand'"):
        load_profile_file(write_profile(tmp_path, "fig", figure))
    assert load_profile("talos").figure_groups == ("torso", "neck", "right_arm")


def test_a_malformed_profile_is_listed_broken_and_checked_with_the_reason(tmp_path, capsys):
    (tmp_path / "odd.yaml").write_text(
        'name: odd\ndescription: "evil \\x1b[2J. x"\nmodel: [1, 2]\n', encoding="utf-8"
    )
    assert main(["robots", "--robots", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "odd" in out and "(broken: " in out and "wrong shape" in out
    (tmp_path / "gap.yaml").write_text("name: gap\nmodel: {urdf: x}\n", encoding="utf-8")
    assert main(["robot", "check", str(tmp_path / "gap.yaml")]) == 1
    out = capsys.readouterr().out
    assert "no 'srdf' where one is needed" in out or "no 'posture' where one is needed" in out
    write_profile(tmp_path, "evil", lambda raw: raw.update(description="\x1b[2J. Clear."))
    assert main(["robots", "--robots", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "\x1b" not in out and "\\x1b[2J" in out  # shown escaped, never sent


def test_a_frame_where_a_group_is_expected_on_a_profile_with_its_own_posture(tmp_path, capsys):
    """The hint that finds the joint group moving a frame reads the URDF by its path (a
    profile whose posture is a mapping cannot be a cache's key: lint failed with E000)."""

    def inline(raw):
        del raw["model"]["srdf"]
        raw["model"]["posture"] = {"leg_left_4_joint": 0.5}

    write_profile(tmp_path / "robots", "own", inline)
    mission = tmp_path / "m.sot"
    mission.write_text(
        MISSION.format(robot="own").replace(
            "posture(right_arm, (0, 0, 0, -1.2, 0, 0, 0) rad)", "posture(head, 0 deg)"
        ),
        encoding="utf-8",
    )
    assert main(["lint", "--robots", str(tmp_path / "robots"), str(mission)]) == 1
    out = capsys.readouterr().out
    assert "error[E303]" in out and "E000" not in out and "neck" in out
