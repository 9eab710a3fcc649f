"""The robustness protocol: its schema, the sweep's rollouts (one factor at a time, the nominal point equal to the
nominal rollout), the score on constructed rollouts, and ``xfer eval --protocol``."""

from __future__ import annotations

import json

import numpy as np
import pytest
from typer.testing import CliRunner

from robomimic_xfer.cli import app
from robomimic_xfer.errors import XferError
from robomimic_xfer.evaluate import evaluate_open_loop, load_protocol
from robomimic_xfer.evaluate.protocol import shipped_protocols
from robomimic_xfer.evaluate.recording import Rollouts
from robomimic_xfer.evaluate.result import result_file_name
from robomimic_xfer.evaluate.robustness import robustness_summary
from robomimic_xfer.robots import load_sim_model
from robomimic_xfer.sim.randomization import FACTORS
from robomimic_xfer.sim.reference import load_reference
from robomimic_xfer.yaml_config import ConfigError

SWEEP = load_protocol(seeds=[0], gain_scales=[1.0], sweep={"friction": [1.0], "payload_fraction": [0.3]})


def test_shipped_protocols_and_the_sweep_schema(tmp_path):
    assert shipped_protocols() == ["default", "robustness"]
    robust = load_protocol("robustness")
    assert set(robust.sweep) <= set(FACTORS) and robust.sweep_rollouts == len(robust.sweep_points) * len(robust.seeds)
    assert load_protocol().sweep == {} and load_protocol().sweep_points == []
    assert SWEEP.sweep_points == [("friction", 1.0), ("payload_fraction", 0.3)]
    bad = tmp_path / "bad.yaml"
    bad.write_text("seeds: [0]\njoint_noise_rad: 0.0\ngain_scales: [1.0]\nfall_height_fraction: 0.5\nfall_tilt_rad: 1.0\n"
                   "sweep:\n  gravity: [1.0]\n")
    with pytest.raises(ConfigError, match=r"bad.yaml: sweep: .*unknown factor\(s\) gravity; expected some of friction"):
        load_protocol(bad)
    with pytest.raises(ConfigError, match="no protocol 'nope'; shipped protocols: default, robustness"):
        load_protocol("nope")


def _constructed(fell: list[bool], touched: list[bool]) -> Rollouts:
    """Rollouts of 2 frames: a fall is a base on the floor on the last frame; a touch is a non-foot flag."""
    count = len(fell)
    base_pos = np.zeros((count, 2, 3))
    base_pos[:, :, 2] = 0.3
    base_pos[np.array(fell), 1, 2] = 0.0
    zeros = lambda *shape: np.zeros((count, 2, *shape))  # noqa: E731
    nonfoot = np.zeros((count, 2), dtype=bool)
    nonfoot[np.array(touched), 0] = True
    return Rollouts(fps=50.0, physics_dt=0.001, joint_pos=zeros(8), joint_vel=zeros(8), joint_target=zeros(8), base_pos=base_pos,
                    base_quat=np.tile([1.0, 0, 0, 0], (count, 2, 1)), base_vel=zeros(6), contacts=np.ones((count, 2, 4), dtype=bool),
                    nonfoot=nonfoot, feet_pos=zeros(4, 3), torque=zeros(8), torque_joint_vel=zeros(8), states=zeros(0), rewards={})


def test_score_is_the_share_of_sweep_rollouts_without_fall_or_nonfoot_contact(solo8_motion):
    store, motion_id = solo8_motion
    sim = load_sim_model("solo8")
    reference = load_reference(store, "solo8", motion_id)
    protocol = load_protocol(seeds=[0, 1], sweep={"friction": [0.5, 1.0], "push_mps": [0.5]})
    rollouts = _constructed(fell=[True, False, False, False, False, False], touched=[False, True, False, False, False, True])
    summary = robustness_summary(rollouts, reference, sim.morphology, protocol)
    assert summary.score == pytest.approx(3 / 6) and summary.rollouts == 6
    assert [(point.value, point.falls) for point in summary.factors["friction"]] == [(0.5, 1), (1.0, 0)]
    assert summary.factors["friction"][0].nonfoot_contact_fraction == pytest.approx(0.25)  # one frame of four
    assert summary.factors["push_mps"][0].nonfoot_contact_fraction == pytest.approx(0.25)


def test_sweep_plays_one_factor_at_a_time_and_its_nominal_point_is_the_nominal_rollout(solo8_motion):
    store, motion_id = solo8_motion
    result = evaluate_open_loop(store, "solo8", motion_id, SWEEP)
    nominal, loaded = result.robustness.factors["friction"][0], result.robustness.factors["payload_fraction"][0]
    for key in ("joint_rmse_rad", "contact_match", "nonfoot_contact_fraction"):  # the same rollout, to rounding
        assert getattr(nominal, key) == pytest.approx(result.metrics[key], rel=1e-12)
    # 30 % more mass on the base: the knees sink to the floor more often and the joints track worse
    assert loaded.nonfoot_contact_fraction > nominal.nonfoot_contact_fraction and loaded.joint_rmse_rad > nominal.joint_rmse_rad
    assert result.robustness.rollouts == 2 and result.engine == "mujoco"
    with pytest.raises(XferError, match="sweep runs in mujoco only"):
        evaluate_open_loop(store, "solo8", motion_id, SWEEP, engine="pybullet")


def test_eval_cli_prints_the_sweep_and_names_its_file(solo8_motion, tmp_path):
    store, motion_id = solo8_motion
    protocol = tmp_path / "sweep.yaml"
    protocol.write_text("seeds: [0]\njoint_noise_rad: 0.0\ngain_scales: [1.0]\nfall_height_fraction: 0.5\nfall_tilt_rad: 1.0\n"
                        "sweep:\n  latency_ms: [40]\n")
    out = tmp_path / "result.json"
    outcome = CliRunner().invoke(app, ["eval", "--baseline", "open-loop", "--robot", "solo8", "--motion", motion_id,
                                       "--protocol", str(protocol), "--out", str(out), "--store", str(store.root)])
    assert outcome.exit_code == 0, outcome.output
    assert "robustness score" in outcome.output and "latency_ms" in outcome.output
    written = json.loads(out.read_text())
    assert written["robustness"]["factors"]["latency_ms"][0]["value"] == 40.0 and written["protocol"]["sweep"] == {"latency_ms": [40.0]}
    assert result_file_name("eval", "robustness", "mujoco") == "eval-robustness.json"
    assert result_file_name("eval", str(protocol), "pybullet") == "eval-pybullet.json"
    assert result_file_name("m-open-loop", None, "mujoco") == "m-open-loop.json"
