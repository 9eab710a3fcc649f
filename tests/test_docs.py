"""The docs say what the code does: every CLI option, catalog column and card key is documented."""

from __future__ import annotations

import re
from pathlib import Path

import pytest
import typer.main

from robomimic_xfer.cli import app
from robomimic_xfer.loaders.card import DatasetCard, JointMapping, LeRobotKeys, RldsKeys
from robomimic_xfer.store.catalog import CATALOG_SCHEMA

DOCS = Path(__file__).resolve().parents[1] / "docs"


def _verbs(group, prefix: str = "xfer") -> dict:
    """Every leaf command as ``{"xfer robots check": command}``."""
    verbs = {}
    for name, command in group.commands.items():
        if hasattr(command, "commands"):
            verbs |= _verbs(command, f"{prefix} {name}")
        else:
            verbs[f"{prefix} {name}"] = command
    return verbs


VERBS = _verbs(typer.main.get_command(app))


@pytest.mark.parametrize("verb", sorted(VERBS))
def test_every_verb_and_its_options_are_in_the_cli_reference(verb):
    text = (DOCS / "cli.md").read_text()
    heading = re.search(rf"^## `{verb}( [A-Z_]+)*`$", text, re.MULTILINE)
    assert heading, f"no heading for {verb}"
    section = text[heading.end() :].split("\n## ", 1)[0] + heading.group(0)
    options = [opt for param in VERBS[verb].params for opt in param.opts if opt.startswith("--")]
    arguments = [param.name.upper() for param in VERBS[verb].params if not param.opts[0].startswith("-")]
    assert all(f"`{option}" in section for option in options), options
    assert all(argument in section for argument in arguments), arguments


def test_every_catalog_column_is_in_the_store_doc():
    text = (DOCS / "store.md").read_text()
    missing = [name for name in CATALOG_SCHEMA.names if f"| `{name}` |" not in text]
    assert not missing


def test_every_dataset_card_key_is_in_the_datasets_doc():
    text = (DOCS / "datasets.md").read_text()
    keys = [*DatasetCard.model_fields, *JointMapping.model_fields, *RldsKeys.model_fields, *LeRobotKeys.model_fields]
    assert not [key for key in keys if f"`{key}`" not in text]


def test_every_robot_yaml_key_is_in_the_robots_doc():
    from robomimic_xfer.robots.config import JointLimits, LockedJoints, Overrides, PDGains, RobotConfig, Standing, TorqueLimits

    text = (DOCS / "robots.md").read_text()
    keys = list(RobotConfig.model_fields)
    for parent, model in (("standing", Standing), ("pd", PDGains), ("torque_limits", TorqueLimits),
                          ("joint_limits", JointLimits), ("locked_joints", LockedJoints), ("overrides", Overrides)):
        keys += [f"{parent}.{key}" for key in model.model_fields]
    assert not [key for key in keys if f"| `{key}` |" not in text]


def test_every_task_key_is_in_the_train_doc():
    from robomimic_xfer.sim.task import TaskConfig

    text = (DOCS / "train.md").read_text()

    def leaves(model, prefix: str = "") -> list[str]:
        found = []
        for name, field in model.model_fields.items():
            sub = field.annotation if hasattr(field.annotation, "model_fields") else None
            found += leaves(sub, f"{prefix}{name}.") if sub else [f"{prefix}{name}"]
        return found

    assert not [key for key in leaves(TaskConfig) if f"| `{key}` |" not in text]


def test_every_descriptor_feature_is_in_the_train_doc():
    from robomimic_xfer.robots.descriptor import FEATURES

    text = (DOCS / "train.md").read_text()
    assert not [name for name, size, _ in FEATURES if f"| `{name}` | {size} |" not in text]


def test_every_protocol_key_and_metric_is_in_the_metrics_doc():
    from robomimic_xfer.evaluate.metrics import METRICS
    from robomimic_xfer.evaluate.protocol import EvalProtocol

    text = (DOCS / "metrics.md").read_text()
    keys = [*EvalProtocol.model_fields, *(metric.key for metric in METRICS)]
    assert not [key for key in keys if f"| `{key}` |" not in text]


def test_every_suite_key_is_in_the_leaderboards_doc():
    from robomimic_xfer.bench.suite import Budget, Method, Suite, list_suites

    text = (DOCS / "leaderboards.md").read_text()
    keys = [*Suite.model_fields, *(f"methods[].{key}" for key in Method.model_fields), *(f"budget.{key}" for key in Budget.model_fields)]
    assert not [key for key in keys if f"| `{key}` |" not in text]
    assert not [suite for suite in list_suites() if f"| `{suite}` |" not in text]


def test_every_test_named_in_the_reliability_doc_exists():
    root = DOCS.parent
    named = []
    for line in (DOCS / "reliability.md").read_text().splitlines():
        current = None
        for path, name in re.findall(r"`(tests/[^`:]+?)(?:::([a-z_0-9]+))?`", line):
            current = path
            named.append((path, name))
        named += [(current, name) for name in re.findall(r"`::([a-z_0-9]+)`", line) if current]
    assert len(named) > 20
    missing = [(path, name) for path, name in named
               if not (root / path).exists() or (name and f"def {name}(" not in (root / path).read_text())]
    assert missing == []
