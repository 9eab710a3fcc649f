"""Fine-tuning (``xfer train --init-from``): a new run from a trained run's weights, on another motion or another
robot of the same sizes; what does not fit is refused before anything is written."""

from __future__ import annotations

import pytest
import torch
from typer.testing import CliRunner

from robomimic_xfer.cli import app
from robomimic_xfer.errors import XferError
from robomimic_xfer.retarget.pipeline import retarget_many
from robomimic_xfer.run_dir import RunDir
from robomimic_xfer.train.runner import TrainRequest, train
from tests.conftest import tiny_task

TINY = tiny_task()


def _raw(store, label: str) -> str:
    raw = store.catalog(stage="raw")
    return raw[raw["label"] == label]["motion_id"].iloc[0]


def _checkpoint(run, iteration: int) -> dict:
    return torch.load(RunDir(run).checkpoint_path(iteration), weights_only=True)


def test_init_from_starts_a_new_run_from_the_trained_weights_on_another_motion(tiny_run, solo8_motion, tmp_path):
    store, _ = solo8_motion
    (bound,) = retarget_many(store, "solo8", "mask", [_raw(store, "bound forward slowly")])
    tuned = tmp_path / "tuned"
    result = CliRunner().invoke(app, ["train", "--robot", "solo8", "--motion", bound.motion_id, "--iterations", "1", "--envs", "4",
                                      "--init-from", str(tiny_run), "--no-record", "--run-dir", str(tuned), "--store", str(store.root)])
    assert result.exit_code == 0, result.output
    source, start = _checkpoint(tiny_run, 1), _checkpoint(tuned, 0)
    config = RunDir(tuned).read_config()
    assert config["initialized_from"] == str(RunDir(tiny_run).checkpoint_path(1))
    assert [line["iteration"] for line in RunDir(tuned).metrics()] == [0]  # a new run: iteration 0, no history
    # the observation normaliser goes on counting from the trained run's samples: its weights were loaded
    count = "obs_normalizer.count"
    ppo = config["task"]["ppo"]
    assert start["actor_state_dict"][count] == source["actor_state_dict"][count] + ppo["envs"] * ppo["steps_per_env"]
    # a fresh optimiser: Adam has made one iteration's steps, not the trained run's and one more
    steps_per_iteration = ppo["epochs"] * ppo["mini_batches"]
    assert steps_per_iteration == TINY.ppo.epochs * TINY.ppo.mini_batches
    assert {float(state["step"]) for state in start["optimizer_state_dict"]["state"].values()} == {steps_per_iteration}
    assert {float(state["step"]) for state in source["optimizer_state_dict"]["state"].values()} == {2 * steps_per_iteration}


def test_init_from_starts_at_the_learning_rate_the_source_reached(tiny_run, solo8_motion, tmp_path):
    """Not at ``ppo.learning_rate``: the source's adaptive rate, which one update (one epoch, one mini-batch) moves
    by one step of 1.5 at most."""
    store, motion_id = solo8_motion
    path = RunDir(tiny_run).checkpoint_path(1)
    saved = torch.load(path, weights_only=True)
    reached = 3.3e-5
    saved["optimizer_state_dict"]["param_groups"][0]["lr"] = reached
    torch.save(saved, path)
    one_step = TINY.model_copy(update={"ppo": TINY.ppo.model_copy(update={"iterations": 1, "epochs": 1, "mini_batches": 1})})
    assert one_step.ppo.learning_rate > 20 * reached
    train(TrainRequest("solo8", [motion_id], one_step, tmp_path / "tuned", init_from=tiny_run, record=False), store)
    rate = _checkpoint(tmp_path / "tuned", 0)["optimizer_state_dict"]["param_groups"][0]["lr"]
    assert reached / 1.5 - 1e-12 <= rate <= reached * 1.5 + 1e-12


def test_init_from_another_robot_of_the_same_sizes(solo8_motion, tmp_path):
    store, _ = solo8_motion
    trot = _raw(store, "trot forward slowly")
    (go1,) = retarget_many(store, "go1", "mask", [trot])
    (a1,) = retarget_many(store, "a1", "mask", [trot])
    source = tmp_path / "go1"
    train(TrainRequest("go1", [go1.motion_id], TINY, source, record=False), store)
    train(TrainRequest("a1", [a1.motion_id], TINY, tmp_path / "a1", init_from=source, record=False), store)
    config = RunDir(tmp_path / "a1").read_config()
    assert config["robot"] == "a1" and config["initialized_from"] == str(RunDir(source).checkpoint_path(1))


def test_what_does_not_fit_is_refused_naming_it_before_anything_is_written(tiny_run, solo8_motion, tmp_path):
    store, motion_id = solo8_motion
    (anymal,) = retarget_many(store, "anymal_c", "mask", [store.row(motion_id)["parent_id"]])
    target = tmp_path / "target"
    with pytest.raises(XferError, match=r"--init-from .*model_1.pt: its networks do not fit this task \(trained for robot solo8: "
                                         r"observation size 46, action size 8; this task's robot anymal_c: observation size \d+, action size 12\)"):
        train(TrainRequest("anymal_c", [anymal.motion_id], TINY, target, init_from=tiny_run), store)
    tanh = TINY.model_copy(update={"ppo": TINY.ppo.model_copy(update={"activation": "tanh"})})
    with pytest.raises(XferError, match=r"--init-from .*: its networks are not this task's \(ppo.activation: the checkpoint's 'elu', this task's 'tanh'\)"):
        train(TrainRequest("solo8", [motion_id], tanh, target, init_from=tiny_run), store)
    with pytest.raises(XferError, match="give --resume .* or --init-from .*, not both"):
        train(TrainRequest("solo8", [motion_id], TINY, target, resume=tiny_run, init_from=tiny_run), store)
    with pytest.raises(XferError, match=r"--init-from .*nowhere: no such run directory or checkpoint"):
        train(TrainRequest("solo8", [motion_id], TINY, target, init_from=tmp_path / "nowhere"), store)
    broken = tmp_path / "model_3.pt"
    broken.write_bytes(b"\x80\x04not a checkpoint")
    with pytest.raises(XferError, match="--init-from .*model_3.pt: not a checkpoint written by `xfer train`"):
        train(TrainRequest("solo8", [motion_id], TINY, target, init_from=broken), store)
    assert not target.exists()
