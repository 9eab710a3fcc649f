"""PPO end to end: two iterations, checkpoints, resume, the exported policy, requests refused before training, and
the run directory's guarantees (nothing overwritten, a failed resume changes nothing, kills and interrupts)."""

from __future__ import annotations

import json
import signal
import subprocess
import sys
import time

import pytest
import torch
import yaml
from typer.testing import CliRunner

from robomimic_xfer.cli import app
from robomimic_xfer.errors import XferError
from robomimic_xfer.evaluate.harness import training_summary
from robomimic_xfer.retarget.pipeline import retarget_many
from robomimic_xfer.run_dir import RunDir
from robomimic_xfer.sim.task import TaskConfig, load_task, task_path, with_overrides
from robomimic_xfer.store.selection import select_motions
from robomimic_xfer.train.runner import UNBOUNDED_ITERATIONS, TrainingInterrupted, TrainRequest, train, with_budget
from robomimic_xfer.yaml_config import ConfigError
from tests.conftest import tiny_task

TINY = tiny_task()


def test_two_iterations_checkpoint_resume_and_export(solo8_motion, tmp_path):
    store, motion_id = solo8_motion
    run = tmp_path / "run"
    policy_path = train(TrainRequest("solo8", [motion_id], TINY, run), store)
    assert sorted(p.name for p in (run / "checkpoints").iterdir()) == ["model_0.pt", "model_1.pt"]
    lines = [json.loads(line) for line in (run / "metrics.jsonl").read_text().splitlines()]
    assert [line["iteration"] for line in lines] == [0, 1]
    assert {"reward/orientation", "reward/foot_contact", "track/contact_match", "loss/surrogate"} <= set(lines[0])
    assert {"termination/nonfoot_contact", "termination/orientation", "termination/joints"} <= set(lines[0])
    assert all(1e-5 <= line["learning_rate"] <= 1e-2 for line in lines)  # rsl-rl's adaptive schedule's bounds
    config = json.loads((run / "config.json").read_text())
    size = 22 + TINY.observation.reference_frames * (8 + 4)
    assert config["robot"] == "solo8" and config["observation_size"] == size and config["task"]["ppo"]["envs"] == 4
    policy = torch.jit.load(str(policy_path))
    assert policy(torch.zeros(3, size)).shape == (3, 8)
    train(TrainRequest("solo8", [motion_id], TINY, run, resume=run), store)
    iterations = [json.loads(line)["iteration"] for line in (run / "metrics.jsonl").read_text().splitlines()]
    assert iterations == [0, 1, 2, 3]  # resumed after the last checkpoint


def test_bad_requests_fail_before_training(solo8_motion, tmp_path):
    store, motion_id = solo8_motion
    with pytest.raises(XferError, match="expected a motion retargeted for anymal_c"):
        train(TrainRequest("anymal_c", [motion_id], TINY, tmp_path / "a"), store)
    assert not (tmp_path / "a").exists()
    run = tmp_path / "solo"
    train(TrainRequest("solo8", [motion_id], TINY, run), store)
    (anymal,) = retarget_many(store, "anymal_c", "mask", [store.row(motion_id)["parent_id"]])
    with pytest.raises(XferError, match="trained for robot solo8, not anymal_c"):
        train(TrainRequest("anymal_c", [anymal.motion_id], TINY, tmp_path / "b", resume=run), store)
    broken = yaml.safe_load(task_path().read_text())
    broken["ppo"]["learning_rat"] = 1.0
    path = tmp_path / "task.yaml"
    path.write_text(yaml.safe_dump(broken))
    with pytest.raises(ConfigError, match="task.yaml: ppo.learning_rat: unknown key"):
        load_task(path)


def test_train_command_retargets_first_and_writes_a_run(solo8_motion, tmp_path):
    store, motion_id = solo8_motion
    raw_id = store.load(store.row(motion_id)["parent_id"]).provenance.parent_id
    result = CliRunner().invoke(app, ["train", "--robot", "solo8", "--motion", raw_id, "--iterations", "1", "--envs", "4",
                                      "--run-dir", str(tmp_path / "cli-run"), "--store", str(store.root)])
    assert result.exit_code == 0, result.output
    assert (tmp_path / "cli-run" / "policy.pt").exists() and "trained solo8" in result.output


def test_motions_name_all_a_list_or_a_label_of_one_retargeting(solo8_motion, tmp_path):
    store, trot = solo8_motion
    raw = store.catalog(stage="raw")
    bound_raw = raw[raw["label"] == "bound forward slowly"]["motion_id"].iloc[0]
    (bound,) = retarget_many(store, "solo8", "mask", [bound_raw])
    (ik,) = retarget_many(store, "solo8", "ik", [bound_raw])
    assert select_motions(store, "solo8", "all", "mask") == [trot, bound.motion_id]  # the ik copy is another method's
    assert select_motions(store, "solo8", "label:BOUND", "ik") == [ik.motion_id]
    assert select_motions(store, "solo8", f" {bound.motion_id[:20]}, {trot},{trot}", "mask") == [bound.motion_id, trot]
    with pytest.raises(XferError, match="no motion retargeted for solo8 by mask .* matches"):
        select_motions(store, "solo8", "label:moonwalk", "mask")
    with pytest.raises(XferError, match="expected all, a comma list"):
        select_motions(store, "solo8", " , ", "mask")
    runner = CliRunner()
    result = runner.invoke(app, ["train", "--robot", "solo8", "--motions", "label:trot,bound", "--store", str(store.root)])
    assert result.exit_code == 1 and "no motion retargeted" in str(result.exception)
    result = runner.invoke(app, ["train", "--robot", "solo8", "--motion", trot, "--motions", "all", "--store", str(store.root)])
    assert result.exit_code == 1 and "give --motion ID (one motion) or --motions" in str(result.exception)
    run = tmp_path / "generalist"
    result = runner.invoke(app, ["train", "--robot", "solo8", "--motions", "all", "--iterations", "1", "--envs", "4",
                                 "--no-record", "--run-dir", str(run), "--store", str(store.root)])
    assert result.exit_code == 0, result.output
    assert RunDir(run).read_config()["motion_ids"] == [trot, bound.motion_id]
    line = RunDir(run).metrics()[-1]  # each motion's share of the draws and its running error are logged
    assert sum(line[f"sampling/{motion_id}"] for motion_id in (trot, bound.motion_id)) == pytest.approx(1.0)
    assert line[f"motion_rmse_rad/{bound.motion_id}"] > 0


def test_minutes_alone_train_for_that_long_and_with_iterations_whichever_comes_first():
    task = load_task()
    bounded, budget = with_budget(task, None, 5.0)
    assert bounded.ppo.iterations == UNBOUNDED_ITERATIONS and budget == 300.0
    bounded, budget = with_budget(task, 40, 5.0)
    assert bounded.ppo.iterations == 40 and budget == 300.0
    bounded, budget = with_budget(task, 40, None, envs=8)
    assert bounded.ppo.iterations == 40 and bounded.ppo.envs == 8 and budget is None
    assert with_budget(task, None, None) == (task, None)


def test_a_time_budget_stops_training_and_exports_snapshots(solo8_motion, tmp_path):
    store, motion_id = solo8_motion
    task, budget = with_budget(TINY, None, 0.05)  # 3 s, iterations unbounded
    run = tmp_path / "timed"
    train(TrainRequest("solo8", [motion_id], task, run, budget_s=budget, record=False, snapshot_minutes=(0.01,)), store)
    lines = [json.loads(line) for line in (run / "metrics.jsonl").read_text().splitlines()]
    assert len(lines) >= 2 and lines[-1]["elapsed_s"] >= 3.0 and lines[-2]["elapsed_s"] < 3.0  # stopped by time alone
    assert RunDir(run).snapshot_path(0.01).is_file() and (run / "policy.pt").is_file()


def test_shipped_tasks_paper_and_faithful():
    paper, faithful = load_task("paper"), load_task()
    assert paper.rewards.weights == {"orientation": 0.2, "joints": 0.2, "foot_contact": 0.3, "action_difference": 0.2, "max_torque": 0.1}
    assert paper.rewards.sigmas == {"orientation": 0.14, "joints": 0.3, "action_difference": 0.35}
    assert (paper.rewards.joint_error, paper.rewards.foot_contact_match, paper.observation.reference_frames) == ("norm", "all", 0)
    assert not paper.reference_state_init and paper.terminations.joint_rmse_rad is None
    assert faithful.reference_state_init and faithful.terminations.joint_rmse_rad is not None
    with pytest.raises(ConfigError, match="no task 'fast'; shipped tasks: faithful, paper, robust"):
        load_task("fast")


def test_task_overrides_are_validated_by_key():
    task = with_overrides(load_task(), {"terminations.joint_rmse_rad": None, "rewards.sigmas.joints": 0.2, "ppo.gamma": 0.9})
    assert task.terminations.joint_rmse_rad is None and task.rewards.sigmas["joints"] == 0.2 and task.ppo.gamma == 0.9
    with pytest.raises(ConfigError, match="suite.yaml: ppo.gama: unknown task key"):
        with_overrides(load_task(), {"ppo.gama": 0.9}, "suite.yaml")
    with pytest.raises(ConfigError, match="suite.yaml: ppo.gamma: Input should be less than or equal to 1"):
        with_overrides(load_task(), {"ppo.gamma": 2.0}, "suite.yaml")
    with pytest.raises(ConfigError, match="rewards.weights: Value error, unknown reward term.s. speed"):
        with_overrides(load_task(), {"rewards.weights.speed": 1.0})


def test_train_command_takes_a_shipped_task_by_name(solo8_motion, tmp_path):
    store, motion_id = solo8_motion
    result = CliRunner().invoke(app, ["train", "--robot", "solo8", "--motion", motion_id, "--task", "paper", "--iterations", "1",
                                      "--envs", "4", "--no-record", "--run-dir", str(tmp_path / "paper"), "--store", str(store.root)])
    assert result.exit_code == 0, result.output
    config = json.loads((tmp_path / "paper" / "config.json").read_text())
    assert config["task"]["rewards"]["weights"]["action_difference"] == 0.2 and config["observation_size"] == 22


def test_a_randomised_run_records_its_ranges_in_the_config(solo8_motion, tmp_path):
    """``--task robust``: the run's config.json holds the randomisation it trained under, and reads back as it."""
    store, motion_id = solo8_motion
    result = CliRunner().invoke(app, ["train", "--robot", "solo8", "--motion", motion_id, "--task", "robust", "--iterations", "1",
                                      "--envs", "4", "--no-record", "--run-dir", str(tmp_path / "robust"), "--store", str(store.root)])
    assert result.exit_code == 0, result.output
    config = RunDir(tmp_path / "robust").read_config()
    assert config["task"]["randomization"]["friction"] == [0.5, 1.25]
    assert TaskConfig.model_validate(config["task"]).randomization == load_task("robust").randomization


def test_a_new_run_never_overwrites_a_folder_and_force_moves_it_aside(solo8_motion, tmp_path):
    store, motion_id = solo8_motion
    mine = tmp_path / "mine"
    mine.mkdir()
    (mine / "notes.txt").write_text("my notes")
    with pytest.raises(XferError, match="is not empty and not a run"):
        train(TrainRequest("solo8", [motion_id], TINY, mine), store)
    assert [p.name for p in mine.iterdir()] == ["notes.txt"]
    train(TrainRequest("solo8", [motion_id], TINY, mine, force=True), store)
    (aside,) = tmp_path.glob("mine.old-*")
    assert (aside / "notes.txt").read_text() == "my notes" and RunDir(mine).is_run()
    with pytest.raises(XferError, match="is a run already: `--resume"):
        train(TrainRequest("solo8", [motion_id], TINY, mine), store)


def test_a_failed_resume_changes_nothing(tiny_run, solo8_motion):
    store, motion_id = solo8_motion
    before = {path: path.read_bytes() for path in tiny_run.rglob("*") if path.is_file()}
    wider = TINY.model_copy(update={"observation": TINY.observation.model_copy(update={"reference_frames": 0})})
    with pytest.raises(XferError, match="its networks do not fit this task"):
        train(TrainRequest("solo8", [motion_id], wider, tiny_run, resume=tiny_run), store)
    tanh = TINY.model_copy(update={"ppo": TINY.ppo.model_copy(update={"activation": "tanh"})})
    with pytest.raises(XferError, match=r"its networks are not this task's \(ppo.activation: the checkpoint's 'elu', this task's 'tanh'\)"):
        train(TrainRequest("solo8", [motion_id], tanh, tiny_run, resume=tiny_run), store)
    (tiny_run / "checkpoints" / "model_5.pt").write_bytes(b"\x80\x04not a checkpoint")
    with pytest.raises(XferError, match="not a checkpoint written by `xfer train`"):
        train(TrainRequest("solo8", [motion_id], TINY, tiny_run, resume=tiny_run), store)
    (tiny_run / "checkpoints" / "model_5.pt").unlink()
    assert {path: path.read_bytes() for path in tiny_run.rglob("*") if path.is_file()} == before


def test_a_resume_with_another_network_is_refused_naming_both(tiny_run, solo8_motion, tmp_path):
    store, motion_id = solo8_motion
    narrower = TINY.model_copy(update={"ppo": TINY.ppo.model_copy(update={"hidden_dims": [64], "obs_normalization": not TINY.ppo.obs_normalization})})
    loose = tmp_path / "elsewhere" / "model_1.pt"  # a checkpoint outside its run: it records its own network
    loose.parent.mkdir()
    loose.write_bytes(RunDir(tiny_run).checkpoint_path(1).read_bytes())
    with pytest.raises(XferError, match=r"ppo.hidden_dims: the checkpoint's \[128, 128\], this task's \[64\]; ppo.obs_normalization: "):
        train(TrainRequest("solo8", [motion_id], narrower, tmp_path / "branch", resume=loose), store)
    old = torch.load(loose, weights_only=True)  # a checkpoint from before checkpoints recorded the network: its run's task
    del old["infos"]["network"]
    torch.save(old, RunDir(tiny_run).checkpoint_path(1))
    tanh = TINY.model_copy(update={"ppo": TINY.ppo.model_copy(update={"activation": "tanh"})})
    with pytest.raises(XferError, match=r"ppo.activation: the checkpoint's 'elu', this task's 'tanh'"):
        train(TrainRequest("solo8", [motion_id], tanh, tiny_run, resume=tiny_run), store)
    assert not (tmp_path / "branch").exists()


def test_resume_after_a_kill_redoes_the_lost_iterations_once(tiny_run, solo8_motion, tmp_path):
    store, motion_id = solo8_motion
    run = RunDir(tiny_run)
    run.checkpoint_path(1).unlink()  # killed after iteration 1's metrics line, before its checkpoint,
    with run.metrics_path.open("a") as handle:  # and while writing iteration 2's line
        handle.write('{"iteration": 2, "collect')
    assert training_summary(tiny_run, {}).iterations == 2  # the torn line does not break reading
    train(TrainRequest("solo8", [motion_id], TINY, tiny_run, resume=tiny_run), store)
    assert [line["iteration"] for line in run.metrics()] == [0, 1, 2]
    with pytest.raises(XferError, match=r"not the latest checkpoint of .* \(model_2.pt is\); resume from it into a new --run-dir"):
        train(TrainRequest("solo8", [motion_id], TINY, tiny_run, resume=run.checkpoint_path(0)), store)
    branch = RunDir(tmp_path / "branch")
    train(TrainRequest("solo8", [motion_id], TINY, branch.path, resume=run.checkpoint_path(0)), store)
    assert [line["iteration"] for line in branch.metrics()] == [0, 1, 2]  # the branch keeps its history up to 0
    assert json.loads(branch.config_path.read_text())["resumed_from"] == str(run.checkpoint_path(0))


def test_an_interrupt_saves_a_checkpoint_and_the_policy_and_time_triggers_checkpoints(solo8_motion, tmp_path):
    store, motion_id = solo8_motion
    rare = TINY.model_copy(update={"ppo": TINY.ppo.model_copy(update={"iterations": 5, "save_interval": 50})})

    def interrupt_after_two(done, total, line):
        if done == 2:
            raise KeyboardInterrupt

    run = tmp_path / "interrupted"
    with pytest.raises(TrainingInterrupted, match=r"after iteration 1: checkpoint .*model_1.pt saved; `xfer train --resume"):
        train(TrainRequest("solo8", [motion_id], rare, run, checkpoint_minutes=60.0), store, progress=interrupt_after_two)
    assert [i for i, _ in RunDir(run).checkpoints()] == [1] and (run / "policy.pt").is_file()
    timed = tmp_path / "timed"
    train(TrainRequest("solo8", [motion_id], rare, timed, checkpoint_minutes=1e-9), store)
    assert [i for i, _ in RunDir(timed).checkpoints()] == [0, 1, 2, 3, 4]  # every iteration: the interval passed


def test_sigterm_stops_xfer_train_with_a_checkpoint(solo8_motion, tmp_path):
    store, motion_id = solo8_motion
    run = RunDir(tmp_path / "killed")
    command = [sys.executable, "-m", "robomimic_xfer", "train", "--robot", "solo8", "--motion", motion_id, "--envs", "4",
               "--iterations", "100000", "--no-record", "--run-dir", str(run.path), "--store", str(store.root)]
    process = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 120
    while len(run.metrics()) < 2 and process.poll() is None and time.monotonic() < deadline:
        time.sleep(0.2)
    process.send_signal(signal.SIGTERM)
    _, stderr = process.communicate(timeout=60)
    assert process.returncode == 1 and "training interrupted after iteration" in stderr, stderr
    assert run.checkpoints() and run.checkpoints()[-1][0] >= 1 and run.policy_path.is_file()


def test_non_finite_losses_stop_training(solo8_motion, tmp_path, monkeypatch):
    from rsl_rl.algorithms import PPO

    store, motion_id = solo8_motion
    monkeypatch.setattr(PPO, "update", lambda self: {"surrogate": float("nan"), "value": 0.1})
    with pytest.raises(XferError, match="iteration 0: PPO losses are not finite .*surrogate nan"):
        train(TrainRequest("solo8", [motion_id], TINY, tmp_path / "nan"), store)
    assert RunDir(tmp_path / "nan").metrics() == []


def test_a_pca_window_longer_than_every_motion_fails_before_the_run_folder(solo8_motion, tmp_path):
    store, motion_id = solo8_motion
    task = with_overrides(TINY, {"pca.enabled": True, "pca.window": 100000})
    with pytest.raises(XferError, match=r"pca.window 100000: no reference motion is 100000 frames long: cannot fit the PCA "
                                        r"\(the longest retargeted motion of solo8 has \d+ frames\)"):
        train(TrainRequest("solo8", [motion_id], task, tmp_path / "pca"), store)
    assert not (tmp_path / "pca").exists()
