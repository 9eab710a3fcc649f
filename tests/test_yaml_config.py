"""Reading YAML configuration: a key given twice is refused naming file, key and lines; values are strict (no
boolean or text read as a number); every shipped YAML loads, tuples included."""

from __future__ import annotations

import json
import re

import pytest
import yaml

from robomimic_xfer.bench.suite import LEADERBOARDS_DIR, list_suites, load_suite
from robomimic_xfer.evaluate.protocol import PROTOCOLS_DIR, load_protocol, shipped_protocols
from robomimic_xfer.loaders.card import card_path, list_cards, load_card
from robomimic_xfer.robots.config import ROBOTS_DIR, list_robots, load_robot_spec
from robomimic_xfer.sim.task import TaskConfig, load_task, shipped_tasks, task_path
from robomimic_xfer.yaml_config import ConfigError, read_yaml_mapping

KINDS = {  # each schema: a shipped YAML, how it is loaded, and one of its top-level keys
    "robot": (ROBOTS_DIR / "solo8.yaml", load_robot_spec, "pd"),
    "task": (task_path("faithful"), load_task, "ppo"),
    "suite": (LEADERBOARDS_DIR / "smoke.yaml", load_suite, "seeds"),
    "protocol": (PROTOCOLS_DIR / "default.yaml", load_protocol, "seeds"),
    "card": (card_path("utokyo_saytap"), load_card, "licence"),
}


@pytest.mark.parametrize("kind", KINDS)
def test_a_key_given_twice_is_refused_naming_the_file_the_key_and_both_lines(tmp_path, kind):
    shipped, load, key = KINDS[kind]
    lines = shipped.read_text().splitlines()
    first = next(number for number, line in enumerate(lines, start=1) if line.startswith(f"{key}:"))
    path = tmp_path / shipped.name
    path.write_text("\n".join(lines + [f"{key}: {json.dumps(yaml.safe_load(shipped.read_text())[key])}"]) + "\n")
    message = f"{path}: key '{key}' given twice, on lines {first} and {len(lines) + 1}; expected each key once"
    with pytest.raises(ConfigError, match=re.escape(message)):
        load(str(path))


def test_a_nested_key_given_twice_is_refused_but_merge_keys_may_override(tmp_path):
    path = tmp_path / "robot.yaml"
    path.write_text("name: x\npd:\n  kp: 3.0\n  kd: 0.2\n  kp: 300.0\n")
    with pytest.raises(ConfigError, match=re.escape(f"{path}: key 'kp' given twice, on lines 3 and 5")):
        read_yaml_mapping(path)
    path.write_text("base: &base {kp: 3.0, kd: 0.2}\npd:\n  <<: *base\n  kp: 4.0\n")
    assert read_yaml_mapping(path) == {"base": {"kp": 3.0, "kd": 0.2}, "pd": {"kp": 4.0, "kd": 0.2}}


def test_a_task_that_extends_another_changes_its_keys_but_gives_each_once(tmp_path):
    child = tmp_path / "child.yaml"
    child.write_text("extends: faithful\nppo:\n  envs: 8\n")
    task = load_task(child)
    assert task.ppo.envs == 8 and task.ppo.iterations == load_task("faithful").ppo.iterations
    child.write_text("extends: faithful\nppo:\n  envs: 8\nppo:\n  iterations: 3\n")  # the second block dropped the first
    with pytest.raises(ConfigError, match=re.escape(f"{child}: key 'ppo' given twice, on lines 2 and 4")):
        load_task(child)


STRICT = [
    ("suite", lambda c: c.update(seeds=[True]), r"seeds.0: Input should be a valid integer"),
    ("protocol", lambda c: c.update(threads="2"), r"threads: Input should be a valid integer"),
    ("protocol", lambda c: c.update(joint_noise_rad="0.02"), r"joint_noise_rad: Input should be a valid number"),
    ("robot", lambda c: c["pd"].update(kp=True), r"pd.kp: Input should be a valid number"),
    ("card", lambda c: c.update(fps=True), r"fps: Input should be a valid number"),
    ("card", lambda c: c["joints"][0].update(direction=True), r"joints.0.direction: Input should be a valid integer"),
]


@pytest.mark.parametrize(("kind", "edit", "message"), STRICT, ids=[f"{kind}-{message.split(':')[0]}" for kind, _, message in STRICT])
def test_no_boolean_or_text_is_read_as_a_number(tmp_path, kind, edit, message):
    shipped, load, _ = KINDS[kind]
    content = yaml.safe_load(shipped.read_text())
    edit(content)
    path = tmp_path / shipped.name
    path.write_text(yaml.safe_dump(content, sort_keys=False))
    with pytest.raises(ConfigError, match=rf"{re.escape(str(path))}: {message}"):
        load(str(path))


def test_every_shipped_yaml_loads_its_lists_into_tuples_too():
    for load, names in ((load_task, shipped_tasks()), (load_robot_spec, list_robots()), (load_card, list_cards()),
                        (load_suite, list_suites()), (load_protocol, shipped_protocols())):
        assert all(load(name) for name in names)
    robust = load_task("robust")
    assert robust.randomization.friction == (0.5, 1.25)
    assert TaskConfig.model_validate(json.loads(robust.model_dump_json())) == robust  # a run's config.json, read back
    assert load_card("utokyo_saytap").frame["joint_pos"] == (6, 18)
