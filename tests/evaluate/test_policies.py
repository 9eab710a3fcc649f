"""The exported policy files: ONNX and TorchScript give the same actions and play the same rollouts; rollouts export
to LeRobot."""

from __future__ import annotations

import json

import numpy as np
import onnxruntime
import pytest
import torch
from typer.testing import CliRunner

from robomimic_xfer import lerobot_layout as layout
from robomimic_xfer.cli import app
from robomimic_xfer.errors import XferError
from robomimic_xfer.evaluate import evaluate_open_loop, evaluate_run, load_protocol
from robomimic_xfer.evaluate.harness import run_subject
from robomimic_xfer.evaluate.metrics import METRIC_BY_KEY
from robomimic_xfer.evaluate.policies import POLICY_FORMATS, POLICY_INFO, load_run_policy
from robomimic_xfer.evaluate.recording import record_rollouts
from robomimic_xfer.loaders.ingest import ingest
from robomimic_xfer.robots.mjcf import load_sim_model
from robomimic_xfer.run_dir import RunDir
from robomimic_xfer.sim.reference import load_reference
from robomimic_xfer.store import MotionStore

ONE = load_protocol(seeds=[0, 1], gain_scales=[1.0])


def test_onnx_and_torchscript_compute_the_same_actions(tiny_run):
    run = RunDir(tiny_run)
    config = run.read_config()
    observations = np.random.default_rng(0).normal(0.0, 2.0, (64, config["observation_size"])).astype(np.float32)
    session = onnxruntime.InferenceSession(str(run.onnx_policy_path), providers=["CPUExecutionProvider"])
    assert [i.name for i in session.get_inputs()] == ["obs"] and [o.name for o in session.get_outputs()] == ["actions"]
    onnx_actions = session.run(["actions"], {"obs": observations})[0]
    torch_actions = torch.jit.load(str(run.policy_path))(torch.from_numpy(observations)).detach().numpy()
    assert onnx_actions.shape == (64, config["action_size"])
    assert np.abs(onnx_actions - torch_actions).max() < 1e-5
    assert np.abs(torch_actions).max() > 1e-3  # a real actor, not zeros


def test_evaluating_the_onnx_file_plays_the_same_rollouts(solo8_motion, tiny_run):
    """Closed loop, the runtimes' 1e-5 differences (above) stay small until a contact flips on one of them and the
    rollouts part (a chaotic system), so the rollouts are compared over their first second and the figures only
    for being the same set."""
    store, _ = solo8_motion
    subject = {name: run_subject(tiny_run, name) for name in ("onnx", "torchscript")}
    reference = load_reference(store, subject["onnx"].robot, subject["onnx"].motion_id)
    sim = load_sim_model(subject["onnx"].robot)
    played = {name: record_rollouts(sim, reference, s.task, ONE, s.policy) for name, s in subject.items()}
    second = int(reference.fps)
    targets = {name: rollouts.joint_target[:, :second] for name, rollouts in played.items()}
    np.testing.assert_allclose(targets["onnx"], targets["torchscript"], atol=1e-4)
    assert np.abs(targets["onnx"] - reference.joint_pos[None, :second]).max() > 1e-3  # the policy acts: not open loop
    from_onnx = evaluate_run(tiny_run, store, ONE, "onnx")
    assert from_onnx.policy_format == "onnx" and from_onnx.metrics.keys() >= METRIC_BY_KEY.keys()  # every metric


def test_policy_formats_refuse_unknown_names_and_missing_files(tiny_run):
    with pytest.raises(XferError, match="--policy 'tflite': expected one of torchscript, onnx"):
        load_run_policy(RunDir(tiny_run), "tflite")
    RunDir(tiny_run).onnx_policy_path.unlink()
    with pytest.raises(XferError, match="policy.onnx: no exported policy"):
        load_run_policy(RunDir(tiny_run), "onnx")
    assert set(POLICY_FORMATS) == {"torchscript", "onnx"}


@pytest.mark.parametrize("fmt", ["torchscript", "onnx"])
def test_a_truncated_random_or_other_robots_policy_is_a_one_line_error(solo8_motion, tiny_run, fmt):
    import onnx

    store, _ = solo8_motion
    run = RunDir(tiny_run)
    path = POLICY_FORMATS[fmt].file(run)
    good = path.read_bytes()
    for data in (good[: len(good) // 2], np.random.default_rng(0).bytes(4096), b""):
        path.write_bytes(data)
        with pytest.raises(XferError, match=rf"{path.name}: not a policy exported by `xfer train` \("):
            load_run_policy(run, fmt)
    path.write_bytes(good)
    load_run_policy(run, fmt)  # the run's own: it records solo8 and the run's sizes
    go1 = json.dumps({"robot": "go1", "observation_size": 62, "action_size": 12})  # what go1's exported policy records
    if fmt == "torchscript":
        torch.jit.load(str(path)).save(str(path), _extra_files={POLICY_INFO: go1})
    else:
        graph = onnx.load(str(path))
        onnx.helper.set_model_props(graph, {POLICY_INFO: go1})
        onnx.save(graph, str(path))
    size = run.read_config()["observation_size"]
    with pytest.raises(XferError, match=rf"{path.name}: exported for robot 'go1' \(62 observation values, 12 actions\), but this "
                                        rf"run trains robot 'solo8' \({size} observation values, 8 actions\)"):
        load_run_policy(run, fmt)
    outcome = CliRunner().invoke(app, ["eval", str(tiny_run), "--policy", fmt, "--store", str(store.root)])
    assert outcome.exit_code == 1 and "exported for robot 'go1'" in str(outcome.exception)


def test_a_policy_recording_nothing_is_checked_by_its_sizes(tiny_run):
    """A policy file exported before policies recorded their robot: one step must map the run's observations to its
    actions."""
    run = RunDir(tiny_run)
    size = run.read_config()["observation_size"]
    for network, message in ((torch.nn.Linear(size + 10, 8), rf"does not take the {size} observation values of this run's task"),
                             (torch.nn.Linear(size, 12), r"maps one observation to actions of shape \(1, 12\), but robot 'solo8' has 8")):
        torch.jit.script(network).save(str(run.policy_path))
        with pytest.raises(XferError, match=rf"policy.pt: {message}"):
            load_run_policy(run)


def test_open_loop_rollouts_export_to_lerobot(solo8_motion, tmp_path):
    store, motion_id = solo8_motion
    out = tmp_path / "rollouts"
    evaluate_open_loop(store, "solo8", motion_id, ONE, rollouts_out=out)
    info = json.loads((out / layout.INFO).read_text())
    reference = load_reference(store, "solo8", motion_id)
    assert info["total_episodes"] == 2 and info["robot_type"] == "solo8"
    episodes = list(layout.iter_episodes(out, ["action", "observation.state", "observation.contact"]))
    steps = len(episodes[0].columns["action"])
    np.testing.assert_allclose(episodes[0].columns["action"], reference.joint_pos[:steps])  # open loop: targets are the reference
    assert not np.array_equal(episodes[0].columns["observation.state"], episodes[1].columns["observation.state"])  # two seeds
    assert set(np.unique(episodes[0].columns["observation.contact"])) <= {0.0, 1.0}
    again = MotionStore(tmp_path / "again")
    assert len(ingest(str(out), again).added) == 2
    assert "| 1 | 1 | 1 |" in (out / "README.md").read_text()


def test_cli_eval_onnx_and_export_rollouts(solo8_motion, tiny_run, tmp_path):
    store, _ = solo8_motion
    protocol = tmp_path / "protocol.yaml"
    protocol.write_text("seeds: [0]\njoint_noise_rad: 0.0\ngain_scales: [1.0]\nfall_height_fraction: 0.5\nfall_tilt_rad: 1.0\n")
    out = tmp_path / "rollouts"
    result = CliRunner().invoke(app, ["eval", str(tiny_run), "--policy", "onnx", "--export-rollouts", str(out), "--protocol",
                                      str(protocol), "--out", str(tmp_path / "eval.json"), "--store", str(store.root)])
    assert result.exit_code == 0, result.output
    assert json.loads((tmp_path / "eval.json").read_text())["policy_format"] == "onnx"
    assert json.loads((out / layout.INFO).read_text())["total_episodes"] == 1
    again = CliRunner().invoke(app, ["eval", str(tiny_run), "--export-rollouts", str(out), "--store", str(store.root)])
    assert again.exit_code == 1 and "exists and is not an empty folder" in str(again.exception)
