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


def test_g1_is_a_second_robot_with_hands_of_seven_joints_and_its_own_balance():
    p = load_profile("g1")
    assert "g1" in available_robots()
    assert len(p.joint_groups["controlled"]) == 29 and "neck" not in p.joint_groups
    hand = p.grippers["right_hand"]
    assert len(hand.joints) == 7 and hand.closing_time == pytest.approx(0.35)
    assert [j.moves for j in hand.joints].count(False) == 1  # the thumb's rotation is held
    assert p.walking.step_width == pytest.approx(0.237)
    assert p.balance.fall_height == pytest.approx(0.45)
    assert p.balance.com_i != load_profile("talos").balance.com_i
    assert p.model.render_cell == pytest.approx(0.006) and p.model.srdf is None


def test_talos_states_the_defaults_it_was_tuned_with():
    p = load_profile("talos")
    assert (p.walking.step_width, p.balance.fall_height) == (0.17, 0.6)
    assert p.grippers["right_gripper"].joint_names == ("gripper_right_joint",)
    assert (p.grippers["right_gripper"].damping, p.grippers["right_gripper"].friction) == (
        0.05,
        0.02,
    )


def _variant(tmp_path, monkeypatch, edit):
    raw = yaml.safe_load(profile.find_profile("talos").read_text(encoding="utf-8"))
    raw["name"] = "variant"
    raw["model"]["package"] = "example-robot-data"
    edit(raw)
    (tmp_path / "variant.yaml").write_text(yaml.safe_dump(raw), encoding="utf-8")
    monkeypatch.setenv(profile.ROBOTS_ENV, str(tmp_path))
    profile.load_profile_file.cache_clear()
    return lambda: load_profile("variant")


def test_an_unknown_balance_key_names_the_known_ones(tmp_path, monkeypatch):
    load = _variant(tmp_path, monkeypatch, lambda r: r.setdefault("balance", {}).update(kp=1))
    with pytest.raises(ProfileError, match=r"balance: unknown kp; known: com_i, com_p"):
        load()


def test_a_gripper_gives_one_joint_or_several_not_both(tmp_path, monkeypatch):
    def both(raw):
        raw["grippers"]["right_gripper"]["joints"] = {
            "gripper_right_joint": {"open": 0, "closed": -1}
        }

    with pytest.raises(ProfileError, match="both joint and joints"):
        _variant(tmp_path, monkeypatch, both)()


def test_a_gripper_whose_joints_never_move_is_refused(tmp_path, monkeypatch):
    def still(raw):
        g = raw["grippers"]["right_gripper"]
        g["closed"] = g["open"]

    with pytest.raises(ProfileError, match="no joint moves between open and closed"):
        _variant(tmp_path, monkeypatch, still)()
