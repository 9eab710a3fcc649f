"""The harness on the bundled sample: the open-loop baseline is deterministic, a trained run is scored with its
training record, bad run directories are named, and ``xfer eval`` writes its JSON result."""

from __future__ import annotations

import json

import pytest
from typer.testing import CliRunner

from robomimic_xfer.cli import app
from robomimic_xfer.errors import XferError
from robomimic_xfer.evaluate import evaluate_open_loop, evaluate_run, load_protocol
from robomimic_xfer.evaluate.metrics import METRICS, TRACKING, worse_than
from robomimic_xfer.evaluate.report import open_loop_warning
from robomimic_xfer.evaluate.result import EvalResult
from robomimic_xfer.sim.task import load_task
from robomimic_xfer.yaml_config import ConfigError

SHORT = load_protocol(seeds=[0], gain_scales=[1.0, 0.9])


def test_open_loop_baseline_is_deterministic_and_complete(solo8_motion):
    store, motion_id = solo8_motion
    first = evaluate_open_loop(store, "solo8", motion_id, SHORT)
    second = evaluate_open_loop(store, "solo8", motion_id, SHORT)
    assert first == second
    metrics = first.metrics
    assert {metric.key for metric in METRICS} <= set(metrics)
    assert first.subject == "open-loop" and first.protocol.gain_scales == [1.0, 0.9]
    # the mask reference on Solo8 open loop: the paper's Fig. 3 failure, knees on the floor (REFERENCE.md section 7)
    assert metrics["nonfoot_contact_fraction"] > 0.1 and metrics["nonfoot_contact_events"] >= 1
    assert 0.5 < metrics["contact_match"] < 0.95 and metrics["falls"] == 0 and metrics["completed_fraction"] == 1.0
    assert 0.0 < metrics["torque_rms_nm"] < metrics["torque_peak_nm"] <= 2.7 + 1e-9  # Solo8's torque limit
    assert metrics["dtw_joint_rad"] <= metrics["joint_rmse_rad"] + 1e-9


def test_a_motion_shorter_than_the_pca_window_is_scored_without_pca_distance(tmp_path):
    """Not the PCA error of a window nobody asked for (or a ValueError, where the store had a longer motion)."""
    from robomimic_xfer.loaders.ingest import ingest
    from robomimic_xfer.retarget.pipeline import retarget_many
    from robomimic_xfer.store import MotionStore
    from tests.conftest import EXCERPT_FILES, shared_path

    rows = shared_path("saytap_go1_excerpts", EXCERPT_FILES[0]).read_text().splitlines()
    (tmp_path / "short.csv").write_text("\n".join(rows[:5]) + "\n")
    store = MotionStore(tmp_path / "store")
    (motion,) = retarget_many(store, "solo8", "mask", ingest(str(tmp_path / "short.csv"), store).added)
    result = evaluate_open_loop(store, "solo8", motion.motion_id, SHORT)
    assert result.metrics["pca_distance"] is None and result.metrics["joint_rmse_rad"] >= 0


def test_gains_change_the_result(solo8_motion):
    store, motion_id = solo8_motion
    stiff = evaluate_open_loop(store, "solo8", motion_id, load_protocol(seeds=[0], gain_scales=[1.0]))
    soft = evaluate_open_loop(store, "solo8", motion_id, load_protocol(seeds=[0], gain_scales=[0.5]))
    assert soft.metrics["joint_rmse_rad"] > stiff.metrics["joint_rmse_rad"]


def test_trained_run_reports_training_and_cli_writes_json(solo8_motion, tiny_run, tmp_path):
    store, motion_id = solo8_motion
    run = tiny_run
    result = evaluate_run(run, store, SHORT)
    assert result.subject == "policy" and result.run_dir == str(run)
    assert result.training.iterations == 2 and result.training.env_steps == 2 * 8 * 4
    assert result.training.wall_s > 0 and result.training.machine["threads"] == load_task().threads
    baseline = evaluate_open_loop(store, "solo8", motion_id, SHORT, load_task()).metrics
    assert result.open_loop == {key: baseline[key] for key in TRACKING}
    assert result.worse_than_open_loop == worse_than(result.metrics, baseline)
    protocol = tmp_path / "protocol.yaml"
    protocol.write_text("seeds: [0]\njoint_noise_rad: 0.0\ngain_scales: [1.0]\nfall_height_fraction: 0.5\nfall_tilt_rad: 1.0\n")
    runner = CliRunner()
    outcome = runner.invoke(app, ["eval", str(run), "--protocol", str(protocol), "--store", str(store.root)])
    assert outcome.exit_code == 0, outcome.output
    written = json.loads((run / "eval.json").read_text())
    assert written["protocol"]["joint_noise_rad"] == 0.0 and written["metrics"]["contact_match"] >= 0
    assert ("tracks worse than open loop" in outcome.output) == bool(written["worse_than_open_loop"])
    baseline = tmp_path / "baseline.json"
    outcome = runner.invoke(app, ["eval", "--baseline", "open-loop", "--robot", "solo8", "--motion", motion_id,
                                  "--protocol", str(protocol), "--out", str(baseline), "--store", str(store.root)])
    assert outcome.exit_code == 0, outcome.output
    assert json.loads(baseline.read_text())["subject"] == "open-loop"


def test_a_run_plays_motions_it_never_trained_on(solo8_motion, tiny_run, tmp_path):
    from robomimic_xfer.retarget.pipeline import retarget_many
    from robomimic_xfer.train.runner import TrainRequest, train
    from tests.conftest import tiny_task

    store, trot = solo8_motion
    raw = store.catalog(stage="raw")
    (bound,) = retarget_many(store, "solo8", "mask", [raw[raw["label"] == "bound forward slowly"]["motion_id"].iloc[0]])
    unseen = evaluate_run(tiny_run, store, SHORT, motion_id=bound.motion_id[:24])  # a unique prefix names it too
    assert unseen.motion_id == bound.motion_id and unseen.training.motion_ids == [trot]
    assert unseen.metrics["reference_forward_mps"] == evaluate_open_loop(store, "solo8", bound.motion_id, SHORT).metrics["reference_forward_mps"]
    both = tmp_path / "both"
    train(TrainRequest("solo8", [trot, bound.motion_id], tiny_task(), both, record=False), store)
    with pytest.raises(XferError, match=r"on robot solo8: name the motion to play \(--motion ID, a motion of solo8; the run trained on 2: "):
        evaluate_run(both, store, SHORT)
    runner = CliRunner()
    outcome = runner.invoke(app, ["eval", str(both), "--motion", bound.motion_id, "--store", str(store.root)])
    assert outcome.exit_code == 0, outcome.output
    assert "trained on" in outcome.output and "motions, this one among them" in outcome.output
    written = EvalResult.read(both / f"eval-{bound.motion_id}.json")
    assert written.motion_id == bound.motion_id and written.training.motion_ids == [trot, bound.motion_id]
    with pytest.raises(XferError, match="expected a motion retargeted for solo8"):
        evaluate_run(both, store, SHORT, motion_id=raw["motion_id"].iloc[0])


def test_bad_runs_and_requests_are_named(solo8_motion, tmp_path):
    store, _ = solo8_motion
    with pytest.raises(XferError, match="not a run directory"):
        evaluate_run(tmp_path, store, SHORT)
    (tmp_path / "config.json").write_text('{"robot": "solo8"}')
    with pytest.raises(XferError, match="config.json: missing robot_yaml, motion_ids, task"):
        evaluate_run(tmp_path, store, SHORT)
    bad = tmp_path / "bad.yaml"
    bad.write_text("seeds: []\njoint_noise_rad: 0.02\ngain_scales: [1.0]\nfall_height_fraction: 0.5\nfall_tilt_rad: 1.0\nextra: 1\n")
    with pytest.raises(ConfigError, match=r"bad.yaml: seeds: .*\n.*bad.yaml: extra: unknown key"):
        load_protocol(bad)
    runner = CliRunner()
    outcome = runner.invoke(app, ["eval", "--store", str(store.root)])
    assert outcome.exit_code == 1 and "either RUN_DIR or --baseline" in str(outcome.exception)


def test_worse_than_open_loop_follows_each_metrics_direction():
    baseline = {"joint_rmse_rad": 0.2, "contact_match": 0.7, "dtw_joint_rad": 0.19}
    assert worse_than({"joint_rmse_rad": 0.1, "contact_match": 0.9, "dtw_joint_rad": 0.1}, baseline) == []
    assert worse_than({"joint_rmse_rad": 0.3, "contact_match": 0.6, "dtw_joint_rad": 0.1}, baseline) == ["joint_rmse_rad", "contact_match"]
    assert worse_than({"joint_rmse_rad": 0.2, "contact_match": 0.7, "dtw_joint_rad": None}, baseline) == []  # ties are not worse
    result = EvalResult.model_construct(metrics={"joint_rmse_rad": 0.3, "contact_match": 0.6}, open_loop=baseline,
                                        worse_than_open_loop=["joint_rmse_rad", "contact_match"])
    assert open_loop_warning(result) == ("tracks worse than open loop on the same reference: joint RMSE 0.300 against 0.200, "
                                         "contact match 60.0 against 70.0")
    assert open_loop_warning(result.model_copy(update={"worse_than_open_loop": []})) is None
