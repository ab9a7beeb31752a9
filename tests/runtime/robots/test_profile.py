"""Robot profiles: discovery, group expansion, clear errors."""

import pytest
import yaml

from runtime.errors import ProfileError
from runtime.robots import profile
from runtime.robots.profile import available_robots, load_profile


def test_talos_is_discoverable():
    assert "talos" in available_robots()


def test_unknown_robot_lists_known_ones():
    with pytest.raises(ProfileError, match=r"unknown robot 'hrp9'.*talos"):
        load_profile("hrp9")


def test_groups_expand_references_in_order():
    p = load_profile("talos")
    assert p.joint_groups["legs"] == p.joint_groups["left_leg"] + p.joint_groups["right_leg"]
    assert len(p.joint_groups["legs"]) == 12
    assert len(p.joint_groups["upper_body"]) == 2 + 2 + 7 + 7


def test_stereo_baseline_is_hrp2s():
    p = load_profile("talos")
    left, right = p.cameras["left"], p.cameras["right"]
    assert left.xyz[1] - right.xyz[1] == pytest.approx(0.144)
    assert left.focal_px == pytest.approx(0.5 * left.height / 0.4663, rel=1e-3)  # tan(25 deg)


def test_grippers_name_profile_frames():
    p = load_profile("talos")
    for g in p.grippers.values():
        assert g.frame in p.frames


def test_every_actuated_joint_has_one_servo_group():
    p = load_profile("talos")
    listed = [j for spec in p.servos.values() for j in spec.joints]
    actuated = [
        *p.joint_groups["controlled"],
        *(j for g in p.grippers.values() for j in g.joint_names),
    ]
    assert sorted(listed) == sorted(actuated)
    assert not p.servos["legs"].gains.gravity_compensation  # a stance leg carries the robot
    assert p.servos["arms"].gains.gravity_compensation


def test_a_joint_without_a_servo_group_is_a_profile_error(tmp_path, monkeypatch):
    raw = yaml.safe_load(load_profile("talos").path.read_text(encoding="utf-8"))
    raw["servos"]["arms"]["joints"] = ["right_arm"]  # the left arm has no servo now
    raw["name"] = "one_armed"
    (tmp_path / "one_armed.yaml").write_text(yaml.safe_dump(raw), encoding="utf-8")
    monkeypatch.setenv(profile.ROBOTS_ENV, str(tmp_path))
    with pytest.raises(ProfileError, match="without one: arm_left_1_joint"):
        load_profile("one_armed")


def test_a_wrist_sensor_of_no_gripper_names_the_grippers(tmp_path, monkeypatch):
    raw = yaml.safe_load(load_profile("talos").path.read_text(encoding="utf-8"))
    raw["sensors"]["wrists"]["right_hand"] = raw["sensors"]["wrists"].pop("right_gripper")
    raw["name"] = "handed"
    (tmp_path / "handed.yaml").write_text(yaml.safe_dump(raw), encoding="utf-8")
    monkeypatch.setenv(profile.ROBOTS_ENV, str(tmp_path))
    with pytest.raises(ProfileError, match=r"wrists names right_hand.*right_gripper"):
        load_profile("handed")
    talos = load_profile("talos")
    assert talos.sensors.wrists["right_gripper"].name == "sensor:right_gripper_wrist"
    assert talos.grippers["right_gripper"].grasp.max_load == 5.0
