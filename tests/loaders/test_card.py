"""Dataset cards: every shipped card is valid, and a broken card's error names the file and the key."""

from __future__ import annotations

import pytest
import yaml

from robomimic_xfer.loaders.card import card_path, list_cards, load_card
from robomimic_xfer.yaml_config import ConfigError


@pytest.mark.parametrize("name", list_cards())
def test_shipped_cards_load(name):
    card = load_card(name)
    assert card.name == name and len(card.joints) == 12
    assert sorted(card.canonical_joints) == sorted(set(card.canonical_joints))


def test_cards_are_found_by_path_too():
    assert load_card(str(card_path("utokyo_saytap"))).robot == "go1"


def _broken(tmp_path, edit):
    content = yaml.safe_load(card_path("utokyo_saytap").read_text())
    edit(content)
    path = tmp_path / "broken.yaml"
    path.write_text(yaml.safe_dump(content))
    return str(path)


@pytest.mark.parametrize(
    ("edit", "message"),
    [
        (lambda c: c.update(colour="red"), r"broken.yaml: colour: unknown key"),
        (lambda c: c["joints"][0].update(canonical="FL_ELBOW"), r"broken.yaml: joints.0.canonical: .*expected a canonical joint"),
        (lambda c: c["frame"].update(joint_vel=[18, 31]), r"broken.yaml: .*frame.joint_vel: \[18, 31\) is not inside a frame of 30"),
        (lambda c: c["frame"].update(base_lin_vel=[0, 2]), r"frame.base_lin_vel: spans 2 values, expected 3"),
        (lambda c: c.pop("licence"), r"broken.yaml: licence: Field required"),
        (lambda c: c.update(robot="x/../../elsewhere"), r"broken.yaml: robot: Value error, 'x/\.\./\.\./elsewhere' is not a robot name: expected lower-case letters, digits and _ only"),
        (lambda c: c.update(fps=float("nan")), r"broken.yaml: fps: Input should be a finite number"),
        (lambda c: c.pop("lerobot"), r"broken.yaml: .*lerobot: required when formats lists lerobot"),
        (lambda c: c["lerobot"].update(features=[]), r"broken.yaml: lerobot.features: List should have at least 1 item"),
        (lambda c: c["frame"].update(contact=[0, 3]), r"frame.contact: spans 3 values, expected 4"),
        (lambda c: c.update(formats=["hdf5"]), r"broken.yaml: formats.0: Input should be 'rlds', 'saytap-csv', 'deepmimic' or 'lerobot'"),
        (lambda c: c.update(fps=True), r"broken.yaml: fps: Input should be a valid number"),  # not 1 fps
        (lambda c: c.update(fps="50"), r"broken.yaml: fps: Input should be a valid number"),
        (lambda c: c.update(frame_width=30.0), r"broken.yaml: frame_width: Input should be a valid integer"),
        (lambda c: c["joints"][0].update(direction=True), r"broken.yaml: joints.0.direction: Input should be a valid integer"),
        (lambda c: c["joints"][0].update(direction=2), r"broken.yaml: joints.0.direction: Value error, expected 1 or -1, got 2"),
        (lambda c: c["joints"][0].update(offset="0.8"), r"broken.yaml: joints.0.offset: Input should be a valid number"),
    ],
)
def test_broken_card_errors_name_file_and_key(tmp_path, edit, message):
    with pytest.raises(ConfigError, match=message):
        load_card(_broken(tmp_path, edit))


def test_unknown_card_lists_the_known_ones():
    with pytest.raises(Exception, match="shipped dataset cards: amp_for_hardware, amp_for_hardware_a1, motion_imitation_laikago, utokyo_saytap"):
        load_card("nope")
