"""References at the policy's rate (``control.policy_hz``): resampling on constructed references, and one policy
over motions recorded at different rates."""

from __future__ import annotations

import numpy as np
import pytest

from robomimic_xfer.evaluate import load_protocol
from robomimic_xfer.evaluate.harness import evaluation_with_rollouts
from robomimic_xfer.motion import build_motion
from robomimic_xfer.run_dir import RunDir
from robomimic_xfer.sim.reference import Reference, resampled
from robomimic_xfer.sim.task import load_task, shipped_tasks, with_overrides
from robomimic_xfer.train.runner import TrainRequest, train
from robomimic_xfer.yaml_config import ConfigError
from tests.conftest import tiny_task

YAW_RATE = 0.5  # rad/s


def _constructed(fps: float, frames: int) -> Reference:
    """Joint angles and base position linear in time, a base turning at YAW_RATE, the first foot down for the
    first half second only."""
    t = np.arange(frames) / fps
    half = YAW_RATE * t / 2
    quat = np.stack([np.cos(half), np.zeros(frames), np.zeros(frames), np.sin(half)], axis=1)
    contacts = np.zeros((frames, 4), dtype=bool)
    contacts[t < 0.5, 0] = True
    ramp = np.stack([0.1 + 0.2 * t, -0.3 * t], axis=1)
    return Reference(motion_id="constructed", fps=fps, joint_pos=ramp, joint_vel=np.tile([0.2, -0.3], (frames, 1)),
                     base_pos=np.stack([t, 0 * t, 0.3 + 0 * t], axis=1), base_quat=quat,
                     base_lin_vel=np.tile([1.0, 0, 0], (frames, 1)), base_ang_vel=np.tile([0, 0, YAW_RATE], (frames, 1)),
                     contacts=contacts)


def test_a_reference_at_its_own_rate_is_itself():
    reference = _constructed(50.0, 40)
    assert resampled(reference, 50.0) is reference


@pytest.mark.parametrize("source_fps, fps", [(60.0, 50.0), (47.62, 50.0), (50.0, 200.0)])
def test_resampling_keeps_the_time_span_and_interpolates(source_fps, fps):
    reference = _constructed(source_fps, 61)
    out = resampled(reference, fps)
    span = 60 / source_fps
    t = np.arange(out.frames) / fps
    assert out.fps == fps and out.motion_id == reference.motion_id
    assert out.frames == int(np.floor(span * fps + 1e-9)) + 1 and t[-1] <= span + 1e-12
    np.testing.assert_allclose(out.joint_pos, np.stack([0.1 + 0.2 * t, -0.3 * t], axis=1), atol=1e-12)
    np.testing.assert_allclose(out.base_pos[:, 0], t, atol=1e-12)
    np.testing.assert_allclose(np.linalg.norm(out.base_quat, axis=1), 1.0)
    np.testing.assert_allclose(2 * np.arctan2(out.base_quat[:, 3], out.base_quat[:, 0]), YAW_RATE * t, atol=1e-9)  # slerp is exact
    nearest = np.rint(t * source_fps).astype(int)
    np.testing.assert_array_equal(out.contacts, reference.contacts[nearest])
    assert out.contacts[:, 0].any() and not out.contacts[:, 0].all()
    np.testing.assert_allclose(out.base_ang_vel, np.tile([0, 0, YAW_RATE], (out.frames, 1)))


def test_every_shipped_task_plays_at_50_hz_and_the_rate_is_validated():
    assert {load_task(name).control.policy_hz for name in shipped_tasks()} == {50.0}
    for bad in (0, -1, 2000):
        with pytest.raises(ConfigError, match=r"control\.policy_hz"):
            with_overrides(load_task(), {"control.policy_hz": bad}, "task.yaml")


def _at_rate(store, motion_id: str, fps: float) -> str:
    """A copy of a stored reference whose frames are played ``fps`` a second (a faster or slower motion)."""
    motion = store.load(motion_id)
    data = {column: motion.frames[column].to_numpy() for column in motion.frames.columns if column not in ("frame", "time")}
    copy = build_motion(data=data, robot=motion.robot, stage=motion.stage, fps=fps, joint_names=motion.joint_names,
                        canonical_joints=motion.canonical_joints, source=motion.source, licence=motion.licence,
                        label=f"{motion.label} at {fps:g} Hz", provenance=motion.provenance, id_prefix="test", where="test copy")
    store.add(copy)
    return copy.motion_id


def test_one_policy_trains_and_plays_motions_of_different_rates(solo8_motion, tmp_path):
    store, trot = solo8_motion
    faster = _at_rate(store, trot, 60.0)  # 300 frames over 299 / 60 s: at 50 Hz, 250 frames
    run = tmp_path / "mixed"
    train(TrainRequest("solo8", [trot, faster], tiny_task(), run, record=False), store)
    assert RunDir(run).read_config()["motion_ids"] == [trot, faster]
    task = load_task()
    result, rollouts = evaluation_with_rollouts(store, "solo8", faster, load_protocol(seeds=[0], gain_scales=[1.0]), task)
    assert rollouts.fps == 50.0 and rollouts.frames == 249  # policy steps: one less than the frames (at 60 Hz: 299)
    assert result.motion_id == faster
