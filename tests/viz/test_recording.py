"""Recordings read back with ``rerun.chunk.RrdReader``: entity paths, frame counts and logged values; no viewer."""

from __future__ import annotations

import sys
from collections import defaultdict

import numpy as np
import pytest
from typer.testing import CliRunner

from robomimic_xfer.bench.cell import RESULT_FILE, motion_cells
from robomimic_xfer.bench.suite import SHARED_RUNS
from robomimic_xfer.cli import app
from robomimic_xfer.errors import XferError
from robomimic_xfer.motion import slugify
from robomimic_xfer.retarget.pipeline import retarget_many
from robomimic_xfer.robots import load_morphology
from robomimic_xfer.sim.reference import reference_from_motion
from robomimic_xfer.train.runner import TrainRequest, train
from robomimic_xfer.viz.blueprint import FOLLOW, default_blueprint
from robomimic_xfer.viz.recording import record_comparison, record_motion, record_run
from robomimic_xfer.viz.training_log import TrainingRecording
from tests.conftest import cell_result, tiny_task


def read_recording(path) -> dict[str, dict[str, list]]:
    """entity path -> column -> values over all rows (blobs left out), and the blueprint stores."""
    from rerun.chunk import RrdReader

    columns: dict[str, dict[str, list]] = defaultdict(lambda: defaultdict(list))
    for chunk in RrdReader(path).stream():
        batch = chunk.to_record_batch()
        for name in batch.schema.names:
            if not name.endswith(":blob") and name != "rerun.controls.RowId":
                columns[chunk.entity_path][name].extend(batch.column(name).to_pylist())
    return columns


def test_motion_recording_shows_source_reference_and_open_loop_side_by_side(solo8_motion, tmp_path):
    from rerun.chunk import RrdReader

    store, motion_id = solo8_motion
    path = record_motion(store, motion_id, tmp_path / "motion.rrd")
    data = read_recording(path)
    assert RrdReader(path).blueprints, "no default blueprint"
    # the robots, from their URDFs, under one role each: Solo's visual meshes; the Go1's Collada visuals, which Rerun
    # cannot draw, left out and its collision shapes filled instead; each robot's fixed transforms kept apart
    assert {"/source/go1", "/reference/solo", "/simulated/solo"} <= set(data)
    assert any(p.startswith("/reference/solo/visual_geometries/") for p in data)
    assert not any(p.startswith("/source/go1/visual_geometries/") for p in data)
    trunk = data["/source/go1/collision_geometries/box/trunk/collision_0"]
    assert trunk["Boxes3D:fill_mode"] and trunk["Boxes3D:half_sizes"]
    for role, fixed in (("source", "source/trunk"), ("reference", "reference/FL_FOOT"), ("simulated", "simulated/FL_FOOT")):
        assert [fixed] in data[f"/{role}/tf_static"]["Transform3D:child_frame"]
    assert path.stat().st_size < 15e6
    # frame counts: 300 recorded frames; the simulation has one per policy step, 299
    assert len(data["/source/base_pose"]["time"]) == 300 and len(data["/reference/base_pose"]["time"]) == 300
    assert len(data["/simulated/base_pose"]["time"]) == 299 and len(data["/simulated/joints/FL_KFE"]["time"]) == 299
    assert data["/simulated/base_pose"]["Transform3D:child_frame"][0] == ["simulated/base_link"]
    # logged values: the reference curves are the stored reference, side-by-side offsets are applied
    reference = reference_from_motion(store.load(motion_id), load_morphology("solo8").canonical_joints)
    logged = np.array(data["/curves/joints/HL/HL_KFE/reference"]["Scalars:scalars"]).ravel()
    assert np.allclose(logged, reference.joint_pos[:299, load_morphology("solo8").canonical_joints.index("HL_KFE")])
    source_y = np.array(data["/source/base_pose"]["Transform3D:translation"])[:, 0, 1]
    simulated_y = np.array(data["/simulated/base_pose"]["Transform3D:translation"])[:, 0, 1]
    assert source_y.mean() > 0.5 and simulated_y.mean() < -0.5
    # knees on the floor open loop (the paper's Fig. 3): red markers exactly on the frames flagged non-foot
    nonfoot = np.array(data["/curves/tracking/nonfoot_contact"]["Scalars:scalars"]).ravel() > 0.5
    markers = np.array([len(points) for points in data["/simulated/nonfoot_contacts"]["Points3D:positions"]])
    assert nonfoot.mean() > 0.1 and np.array_equal(markers > 0, nonfoot)
    assert all(len(feet) == 4 for feet in data["/reference/feet"]["Points3D:positions"])
    assert {"reward", "joints", "foot_contact"} <= {p.rsplit("/", 1)[1] for p in data if p.startswith("/curves/reward/")}
    assert "contact_match" in data["/metrics"]["TextDocument:text"][0][0]
    # the camera tracks /follow/marker, kept under the robots' mean forward position; labels ride above their robots
    bases = [np.array(data[f"/{role}/base_pose"]["Transform3D:translation"])[:299, 0] for role in ("source", "reference", "simulated")]
    follow = np.array(data["/follow"]["Transform3D:translation"])[:, 0]
    assert np.allclose(follow[:, 0], np.mean([base[:, 0] for base in bases], axis=0)) and np.allclose(follow[:, 1:], 0.0)
    eye = default_blueprint(("reference",), 0.6).root_container.contents[0].properties["EyeControls3D"]
    assert eye.tracking_entity.as_arrow_array().to_pylist() == [f"/{FOLLOW}/marker"] and f"/{FOLLOW}/marker" in data
    label = np.array(data["/simulated/label"]["Points3D:positions"])[:, 0]
    assert len(label) == 299 and np.allclose(label[:, :2], bases[2][:, :2]) and (label[:, 2] > bases[2][:, 2]).all()
    assert data["/simulated/label"]["Points3D:labels"][0][0].startswith("simulated: solo8")


def test_training_is_recorded_live_and_in_the_run_view(solo8_motion, tiny_run, tmp_path, monkeypatch):
    store, motion_id = solo8_motion
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    run = tiny_run
    live = read_recording(run / "training.rrd")
    assert live["/training/track/contact_match"]["iteration"] == [0, 1]
    data = read_recording(record_run(store, run, tmp_path / "run.rrd"))
    assert data["/training/loss/surrogate"]["iteration"] == [0, 1]
    assert len(data["/simulated/base_pose"]["time"]) == 299 and "/source/go1" in data
    outcome = CliRunner().invoke(app, ["view", str(run), "--motion", motion_id[:24], "--store", str(store.root)])
    assert outcome.exit_code == 0, outcome.output  # a run played on a motion named by a prefix of its id
    assert (run / f"view-{motion_id}.rrd").is_file()
    quiet = tmp_path / "quiet"
    train(TrainRequest("solo8", [motion_id], tiny_task(), quiet, record=False), store)
    assert (quiet / "policy.pt").is_file() and not (quiet / "training.rrd").exists()


def test_training_goes_on_without_rerun(tmp_path, monkeypatch):
    monkeypatch.setitem(sys.modules, "rerun", None)  # import rerun now fails
    with pytest.warns(RuntimeWarning, match="no Rerun recording"):
        recording = TrainingRecording(tmp_path / "training.rrd")
    recording.log({"iteration": 0, "reward": 1.0})
    recording.close()
    assert not (tmp_path / "training.rrd").exists()


def test_view_cli_saves_and_says_how_to_open(solo8_motion, tmp_path, monkeypatch):
    store, motion_id = solo8_motion
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    monkeypatch.chdir(tmp_path)
    runner = CliRunner()
    outcome = runner.invoke(app, ["view", motion_id, "--store", str(store.root)])
    assert outcome.exit_code == 0, outcome.output
    assert (tmp_path / "runs" / "view" / f"{motion_id}.rrd").is_file() and "rerun --serve-web" in outcome.output
    raw = store.catalog(stage="raw")["motion_id"].iloc[0]
    with pytest.raises(XferError, match="is raw: `xfer view` shows retargeted motions"):
        record_motion(store, raw, tmp_path / "raw.rrd")
    assert not (tmp_path / "raw.rrd").exists()


@pytest.mark.parametrize(("extra", "bind", "says"), [([], "127.0.0.1", "this machine only"), (["--bind", "0.0.0.0"], "0.0.0.0", "every machine that can reach it: warning")])
def test_serve_web_listens_on_this_machine_unless_told(solo8_motion, tmp_path, monkeypatch, extra, bind, says):
    store, motion_id = solo8_motion
    calls = []
    monkeypatch.setattr("robomimic_xfer.viz.viewer.subprocess.call", lambda command: calls.append(command) or 0)
    outcome = CliRunner().invoke(app, ["view", motion_id, "--serve-web", *extra, "--save", str(tmp_path / "v.rrd"), "--store", str(store.root)])
    assert outcome.exit_code == 0, outcome.output
    (command,) = calls
    assert command[-4:] == ["--serve-web", "--bind", bind, str(tmp_path / "v.rrd")]
    assert f"on {bind} ({says}" in outcome.output
    assert ("anyone who connects can read the recording" in outcome.output) == (bind == "0.0.0.0")


def test_a_comparison_puts_each_method_in_its_lane_beside_open_loop(solo8_motion, tiny_run, tmp_path):
    store, motion_id = solo8_motion
    other = tmp_path / "other"
    train(TrainRequest("solo8", [motion_id], tiny_task(), other, seed=1, record=False), store)
    # a bench motion folder: the cells' results name the methods
    cells = tmp_path / "cells" / "solo8" / "trot"
    for method, run in (("PPO (mask)", tiny_run), ("PPO + PCA (mask)", other)):
        cell = cells / slugify(method)
        cell.mkdir(parents=True)
        run.rename(cell / "run")
        cell_result(motion_id, method).write(cell / RESULT_FILE)
    outcome = CliRunner().invoke(app, ["view", str(cells), "--save", str(tmp_path / "compare.rrd"), "--store", str(store.root)])
    assert outcome.exit_code == 0, outcome.output
    data = read_recording(tmp_path / "compare.rrd")
    lanes = ("open-loop", "ppo-mask", "ppo-pca-mask")
    assert all(f"/simulated/{lane}/base_pose" in data for lane in lanes)
    offsets = [np.array(data[f"/simulated/{lane}/base_pose"]["Transform3D:translation"])[:, 0, 1].mean() for lane in lanes]
    assert offsets[0] > offsets[1] > offsets[2]  # one lane after the other
    assert all(f"/curves/tracking/joint_error_rad/{lane}" in data and f"/curves/joints/FL/FL_KFE/{lane}" in data for lane in lanes)
    assert "/curves/joints/FL/FL_KFE/reference" in data
    header = data["/metrics"]["TextDocument:text"][0][0].splitlines()[2]
    assert header == "| metric | open loop | PPO (mask) | PPO + PCA (mask) | unit |"
    labels = [data[f"/simulated/{lane}/label"]["Points3D:labels"][0][0] for lane in lanes]
    assert labels == ["simulated: solo8, open loop", "simulated: solo8, PPO (mask)", "simulated: solo8, PPO + PCA (mask)"]
    # runs of another reference are refused
    (ik_motion,) = retarget_many(store, "solo8", "ik", [store.row(motion_id)["parent_id"]])
    ik_run = tmp_path / "ik"
    train(TrainRequest("solo8", [ik_motion.motion_id], tiny_task(), ik_run, record=False), store)
    with pytest.raises(XferError, match="a comparison needs one robot and one reference"):
        record_comparison(store, [("a", cells / "ppo-mask" / "run"), ("b", ik_run)], tmp_path / "mixed.rrd")
    named = CliRunner().invoke(app, ["view", str(ik_run), motion_id, "--store", str(store.root)])
    assert named.exit_code == 1 and f"{motion_id}: not run directories" in str(named.exception)


def test_a_bench_folder_comparison_plays_a_generalist_on_the_folders_motion(solo8_motion, tiny_run, tmp_path):
    store, motion_id = solo8_motion
    (ik_motion,) = retarget_many(store, "solo8", "ik", [store.row(motion_id)["parent_id"]])
    shared = tmp_path / "cells" / "solo8" / SHARED_RUNS / "generalist" / "run"  # where a generalist's run lives
    train(TrainRequest("solo8", [ik_motion.motion_id, motion_id], tiny_task(), shared, record=False), store)
    cells = tmp_path / "cells" / "solo8" / "trot"
    for method, run in (("PPO (mask)", tiny_run), ("generalist", None)):
        cell = cells / slugify(method)
        cell.mkdir(parents=True)
        if run is not None:
            run.rename(cell / "run")
        cell_result(motion_id, method).write(cell / RESULT_FILE)
    runs, left_out, played = motion_cells(cells)
    assert runs == [("generalist", shared), ("PPO (mask)", cells / "ppo-mask" / "run")] and left_out == [] and played == motion_id
    outcome = CliRunner().invoke(app, ["view", str(cells), "--save", str(tmp_path / "compare.rrd"), "--store", str(store.root)])
    assert outcome.exit_code == 0, outcome.output  # the generalist, trained on two motions, plays the folder's
    data = read_recording(tmp_path / "compare.rrd")
    assert all(f"/simulated/{lane}/base_pose" in data for lane in ("open-loop", "generalist", "ppo-mask"))
