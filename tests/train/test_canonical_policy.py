"""A policy of the canonical observation layout: trained on one robot, played zero-shot on another (a shipped one
and one added by YAML in a temporary folder), and fine-tuned from one robot to a robot of another joint count."""

from __future__ import annotations

import shutil

import pytest
import yaml
from typer.testing import CliRunner

from robomimic_xfer.cli import app
from robomimic_xfer.errors import XferError
from robomimic_xfer.evaluate import evaluate_run, load_protocol
from robomimic_xfer.evaluate.harness import evaluation_with_rollouts, run_subject
from robomimic_xfer.retarget.pipeline import retarget_many
from robomimic_xfer.robots.config import ROBOTS_DIR
from robomimic_xfer.run_dir import RunDir
from robomimic_xfer.sim.task import with_overrides
from robomimic_xfer.train.runner import TrainRequest, train
from tests.conftest import tiny_task

CANONICAL = with_overrides(tiny_task(), {"observation.layout": "canonical"}, "test")
ONE = load_protocol(seeds=[0], gain_scales=[1.0])


@pytest.fixture(scope="module")
def canonical_run(solo8_motion, tmp_path_factory):
    """A canonical-layout run on Solo8, shared by this module's tests (they read it, never write into it)."""
    store, motion_id = solo8_motion
    run = tmp_path_factory.mktemp("canonical") / "solo8"
    train(TrainRequest("solo8", [motion_id], CANONICAL, run, record=False), store)
    return run


def test_a_canonical_policy_plays_zero_shot_on_another_robot_and_on_one_added_by_yaml(canonical_run, solo8_motion, tmp_path):
    store, motion_id = solo8_motion
    raw = store.row(motion_id)["parent_id"]
    (go1,) = retarget_many(store, "go1", "mask", [raw])
    result = evaluate_run(canonical_run, store, ONE, motion_id=go1.motion_id, robot="go1")
    assert result.robot == "go1" and result.motion_id == go1.motion_id and result.metrics["joint_rmse_rad"] > 0
    content = yaml.safe_load((ROBOTS_DIR / "go1.yaml").read_text()) | {"name": "mydog"}  # a robot the toolkit does not ship
    (tmp_path / "mydog.yaml").write_text(yaml.safe_dump(content))
    out = tmp_path / "mydog.json"
    cli = CliRunner().invoke(app, ["eval", str(canonical_run), "--robot", str(tmp_path / "mydog.yaml"), "--motion", raw,
                                   "--out", str(out), "--store", str(store.root)])
    assert cli.exit_code == 0, cli.output
    assert '"robot": "mydog"' in out.read_text()
    with pytest.raises(XferError, match=r"on robot go1: name the motion to play \(--motion ID"):
        run_subject(canonical_run, robot="go1")


def test_a_robot_layout_policy_plays_only_robots_with_its_joints_and_pybullet_only_that_layout(tiny_run, canonical_run, solo8_motion,
                                                                                                 tmp_path):
    store, motion_id = solo8_motion
    (go1,) = retarget_many(store, "go1", "mask", [store.row(motion_id)["parent_id"]])
    with pytest.raises(XferError, match=r"trained for robot solo8 in observation.layout 'robot', so its policy drives robots with its "
                                         r"joints \(FL_HFE, .*\) only, not go1 \(12 joints\); .* observation.layout canonical"):
        evaluate_run(tiny_run, store, ONE, motion_id=go1.motion_id, robot="go1")
    assert evaluate_run(tiny_run, store, ONE, robot="solo8").robot == "solo8"  # its own robot, named, is fine
    twin = yaml.safe_load((ROBOTS_DIR / "solo8.yaml").read_text()) | {"name": "solo8_twin"}  # the same joints: it fits
    (tmp_path / "twin.yaml").write_text(yaml.safe_dump(twin))
    (motion,) = retarget_many(store, str(tmp_path / "twin.yaml"), "mask", [store.row(motion_id)["parent_id"]])
    assert evaluate_run(tiny_run, store, ONE, motion_id=motion.motion_id, robot=str(tmp_path / "twin.yaml")).robot == "solo8_twin"
    subject = run_subject(canonical_run)
    with pytest.raises(XferError, match="the pybullet engine plays policies of observation.layout 'robot' only"):
        evaluation_with_rollouts(store, subject.robot, motion_id, ONE, subject.task, subject.policy, engine="pybullet")


def test_a_canonical_run_fine_tunes_a_robot_of_another_joint_count(canonical_run, solo8_motion, tmp_path):
    store, motion_id = solo8_motion
    (go1,) = retarget_many(store, "go1", "mask", [store.row(motion_id)["parent_id"]])
    tuned = tmp_path / "go1"
    train(TrainRequest("go1", [go1.motion_id], CANONICAL, tuned, init_from=canonical_run, record=False), store)
    solo8, go1_config = RunDir(canonical_run).read_config(), RunDir(tuned).read_config()
    assert go1_config["observation_size"] == solo8["observation_size"] and go1_config["action_size"] == solo8["action_size"] == 12
    shutil.rmtree(tuned)
    with pytest.raises(XferError, match=r"its networks do not fit this task \(trained for robot solo8: observation size 154, action size 12; "
                                         r"this task's robot go1: observation size 62, action size 12\)"):
        train(TrainRequest("go1", [go1.motion_id], tiny_task(), tuned, init_from=canonical_run, record=False), store)
    assert not tuned.exists()


def test_the_descriptor_passes_the_observation_normaliser_as_it_is(canonical_run):
    """One robot's descriptor is constant: a running std of 0 would blow another robot's up 100-fold (train/normalization.py)."""
    import torch

    from robomimic_xfer.robots.descriptor import DESCRIPTOR_SIZE

    run = RunDir(canonical_run)
    size = run.read_config()["observation_size"]
    saved = torch.load(run.checkpoints()[-1][1], weights_only=True)
    for part in ("actor_state_dict", "critic_state_dict"):
        mean, std = (saved[part][f"obs_normalizer.{key}"][0] for key in ("_mean", "_std"))
        descriptor = slice(size - DESCRIPTOR_SIZE, size)
        assert torch.all(mean[descriptor] == 0) and torch.allclose(std[descriptor], torch.full((DESCRIPTOR_SIZE,), 0.99))
        assert not torch.allclose(std[: size - DESCRIPTOR_SIZE], torch.full((size - DESCRIPTOR_SIZE,), 0.99))  # the rest is learned
