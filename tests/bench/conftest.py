"""A tiny copy of the smoke suite (2 PPO iterations on 4 copies, one rollout per evaluation) in a temp folder."""

from __future__ import annotations

import pytest
import yaml

from robomimic_xfer.bench.suite import LEADERBOARDS_DIR, load_suite


def write_suite(folder, name="tiny", **changes):
    content = yaml.safe_load((LEADERBOARDS_DIR / "smoke.yaml").read_text())
    content |= {"budget": {"iterations": 2, "envs": 4}, "protocol": {"seeds": [0], "gain_scales": [1.0]}} | changes
    path = folder / f"{name}.yaml"
    path.write_text(yaml.safe_dump(content, sort_keys=False))
    return load_suite(path)


@pytest.fixture
def tiny_suite(tmp_path):
    return write_suite(tmp_path)
