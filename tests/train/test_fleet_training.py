"""One policy for several robots (``xfer train --robots``): a tiny run over Solo8 and Go1, what its run directory
records, evaluation on each of its robots, and the refusals, each before a folder is touched."""

from __future__ import annotations

import json
import re

import numpy as np
import pytest
import torch
from typer.testing import CliRunner

from robomimic_xfer.cli import app
from robomimic_xfer.errors import XferError
from robomimic_xfer.evaluate import evaluate_run, load_protocol
from robomimic_xfer.evaluate.harness import run_subject
from robomimic_xfer.retarget.pipeline import retarget_many
from robomimic_xfer.run_dir import RunDir, trained_robots
from robomimic_xfer.sim.fleet import FleetEnv
from robomimic_xfer.sim.task import with_overrides
from robomimic_xfer.train.runner import TrainRequest, train
from tests.conftest import tiny_task

CANONICAL = with_overrides(tiny_task(), {"observation.layout": "canonical"}, "test")
ONE = load_protocol(seeds=[0], gain_scales=[1.0])


@pytest.fixture(scope="module")
def fleet_motions(solo8_motion):
    """The sample's trot retargeted to Solo8 and to Go1, and its raw id."""
    store, solo8 = solo8_motion
    raw = store.row(solo8)["parent_id"]
    (go1,) = retarget_many(store, "go1", "mask", [raw])
    return store, raw, solo8, go1.motion_id


@pytest.fixture(scope="module")
def fleet_run(fleet_motions, tmp_path_factory):
    store, _, solo8, go1 = fleet_motions
    run = tmp_path_factory.mktemp("fleet") / "run"
    train(TrainRequest("solo8", [solo8], CANONICAL, run, record=False, more_robots={"go1": [go1]}), store)
    return run


def test_a_run_over_two_robots_records_both_and_plays_on_each(fleet_run, fleet_motions):
    store, _, solo8, go1 = fleet_motions
    config = RunDir(fleet_run).read_config()
    robots = trained_robots(config)
    assert list(robots) == ["solo8", "go1"] and config["motion_ids"] == [solo8, go1]
    assert [robots[name]["envs"] for name in robots] == [2, 2] and [robots[name]["motion_ids"] for name in robots] == [[solo8], [go1]]
    line = RunDir(fleet_run).metrics()[-1]
    assert line["env_steps"] == 2 * 4 * 8 and {"robot_rmse_rad/solo8", "robot_rmse_rad/go1", "robot_contact_match/go1"} <= set(line)
    infos = torch.load(RunDir(fleet_run).checkpoints()[-1][1], weights_only=True)["infos"]
    assert infos["robots"] == ["solo8", "go1"]
    assert evaluate_run(fleet_run, store, ONE, robot="go1").motion_id == go1
    assert run_subject(fleet_run, motion_id=go1).robot.endswith("go1.yaml")  # the motion names its robot
    with pytest.raises(XferError, match=r"trained one policy on robots solo8, go1: name the robot to play it on \(--robot"):
        run_subject(fleet_run)


def test_a_fleet_run_splits_its_copies_anew_by_the_robots_tracking_errors(fleet_motions, tmp_path, monkeypatch):
    store, _, solo8, go1 = fleet_motions
    monkeypatch.setattr(FleetEnv, "robot_errors", property(lambda fleet: np.array([0.05, 0.35])))  # Go1 tracked 7x worse
    task = with_overrides(CANONICAL, {"motion_sampling.robots": "tracking_error", "motion_sampling.uniform_share": 0.0,
                                      "motion_sampling.resplit_iterations": 1, "ppo.iterations": 3}, "test")
    run = tmp_path / "run"
    train(TrainRequest("solo8", [solo8], task, run, record=False, more_robots={"go1": [go1]}), store)
    copies = [(line["copies/solo8"], line["copies/go1"]) for line in RunDir(run).metrics()]
    assert copies == [(2, 2), (1, 3), (1, 3)]  # split evenly first, then by the errors, once
    assert RunDir(run).metrics()[-1]["env_steps"] == 3 * 4 * 8


def test_a_fleet_run_resumes_only_over_its_robots(fleet_run, fleet_motions, tmp_path):
    store, _, solo8, go1 = fleet_motions
    with pytest.raises(XferError, match=r"--resume .*: trained for robot solo8, go1, not solo8$"):
        train(TrainRequest("solo8", [solo8], CANONICAL, tmp_path / "one", resume=fleet_run, record=False), store)
    branch = tmp_path / "branch"
    train(TrainRequest("solo8", [solo8], CANONICAL, branch, resume=fleet_run, record=False, more_robots={"go1": [go1]}), store)
    assert RunDir(branch).metrics()[-1]["iteration"] == 3  # two more iterations after the fleet run's two


@pytest.mark.parametrize("task, more, expected", [
    (tiny_task(), {"go1": []}, r"one policy over robots solo8, go1 needs observation.layout canonical .*not 'robot'"),
    (with_overrides(CANONICAL, {"pca.enabled": True}, "test"), {"go1": []}, r"the PCA motion reward is fitted to one robot's motions"),
    (with_overrides(CANONICAL, {"ppo.envs": 1}, "test"), {"go1": []}, r"ppo.envs 1: a run over 2 robots needs at least one copy per robot"),
    (CANONICAL, {"solo8": []}, r"robot solo8 given twice"),
])
def test_what_one_policy_cannot_share_is_refused_before_the_folder_is_made(fleet_motions, tmp_path, task, more, expected):
    store, _, solo8, go1 = fleet_motions
    more = {robot: [solo8 if robot == "solo8" else go1] for robot in more}
    with pytest.raises(XferError, match=expected):
        train(TrainRequest("solo8", [solo8], task, tmp_path / "run", record=False, more_robots=more), store)
    assert not (tmp_path / "run").exists()


def test_the_cli_trains_several_robots_on_a_raw_motion_in_the_canonical_layout(fleet_motions, tmp_path):
    store, raw, _, _ = fleet_motions
    common = ["--motion", raw, "--iterations", "1", "--envs", "2", "--no-record", "--store", str(store.root)]
    result = CliRunner().invoke(app, ["train", "--robots", "solo8,go1", "--run-dir", str(tmp_path / "run"), *common])
    assert result.exit_code == 0, result.output
    config = json.loads((tmp_path / "run" / "config.json").read_text())
    assert list(config["robots"]) == ["solo8", "go1"] and config["task"]["observation"]["layout"] == "canonical"
    for args, expected in ((["--robot", "solo8", "--robots", "solo8,go1"], r"give --robot ROBOT .* or --robots R1,R2"),
                           (["--robots", " , "], r"--robots ' , ': expected a comma list"), (["--robots", "go1,go1"], r"a robot given twice \(go1, go1\)")):
        result = CliRunner().invoke(app, ["train", *args, "--run-dir", str(tmp_path / "refused"), *common])
        assert isinstance(result.exception, XferError) and re.search(expected, str(result.exception)), result.output
        assert not (tmp_path / "refused").exists()


def test_a_robot_trains_beside_its_morphology_variants_and_plays_on_one(fleet_motions, tmp_path):
    store, raw, solo8, _ = fleet_motions
    task = with_overrides(CANONICAL, {"morphology_randomization.variants": 2, "morphology_randomization.segment_length": [0.9, 1.1]}, "test")
    run = tmp_path / "run"
    train(TrainRequest("solo8", [solo8], task, run, record=False), store)
    config = RunDir(run).read_config()
    variants = config["variants"]
    assert list(variants) == ["solo8_v0", "solo8_v1"] and list(trained_robots(config)) == ["solo8"]
    assert [config["robots"]["solo8"]["envs"], *(entry["envs"] for entry in variants.values())] == [2, 1, 1]
    assert all(entry["of"] == "solo8" and 0.9 <= entry["factors"]["segment_length"] <= 1.1 for entry in variants.values())
    assert {"robot_rmse_rad/solo8", "robot_rmse_rad/solo8_v0", "robot_rmse_rad/solo8_v1"} <= set(RunDir(run).metrics()[-1])
    variant = variants["solo8_v1"]["robot_yaml"]
    (motion,) = retarget_many(store, variant, "mask", [raw])
    assert evaluate_run(run, store, ONE, motion_id=motion.motion_id, robot=variant).robot == "solo8_v1"
