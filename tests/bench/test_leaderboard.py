"""Leaderboard tables from constructed results: grid order, means, best in bold, and ``--check``."""

from __future__ import annotations

import json

import pytest
from typer.testing import CliRunner

from robomimic_xfer.bench.leaderboard import (
    SPEED_MARK, WORSE_MARK, check_tables, installed_versions, leaderboard_document, render_markdown, version_differences, write_tables,
)
from robomimic_xfer.bench.suite import BUDGET_PER, TRAIN_ON, cells, list_suites, load_suite
from robomimic_xfer.cli import app
from robomimic_xfer.evaluate.metrics import METRICS
from robomimic_xfer.evaluate.result import EvalResult
from robomimic_xfer.sim.task import load_task

from tests.bench.conftest import write_suite


def fake_results(loaded, nonfoot: dict[str, float]) -> list[dict]:
    """One result per cell, as the JSON of ``EvalResult`` (tests edit them, then ``typed`` reads them); every metric
    0.5 except non-foot contact, set per method name."""
    results = []
    for cell in cells(loaded.suite):
        metrics = {metric.key: 0.5 for metric in METRICS} | {"nonfoot_contact_fraction": nonfoot[cell.method.name]}
        training = None if cell.method.policy == "open-loop" else {"wall_s": 120.0, "iterations": 10, "env_steps": 7680,
                                                                   "machine": {"platform": "Linux", "processor": "x86_64", "threads": 1}}
        results.append({
            "toolkit_version": "0.1.0", "subject": "open-loop" if training is None else "policy", "run_dir": None,
            "robot": cell.robot, "motion_id": f"id-{cell.method.retarget}", "metrics": metrics, "training": training,
            "protocol": {"seeds": [0], "gain_scales": [1.0], "joint_noise_rad": 0.02, "fall_height_fraction": 0.5,
                         "fall_tilt_rad": 1.0, "threads": 1},
            "task": TASK, "pca_source": "store", "evaluated_on": {},
            "cell": {"suite": loaded.name, "key": cell.key, "robot": cell.robot, "motion": cell.motion,
                     "method": cell.method.specification(), "seed": cell.seed, "digest": "0" * 16},
        })
    return results


def typed(results: list[dict]) -> list[EvalResult]:
    return [EvalResult.model_validate(result) for result in results]


TASK = load_task().model_dump()
NONFOOT = {"open loop (mask)": 0.2, "open loop (ik)": 0.18, "PPO (mask)": 0.0, "PPO + PCA (mask)": 0.004}


def test_table_rows_are_methods_and_the_best_is_bold(tiny_suite):
    document = leaderboard_document(tiny_suite, typed(list(reversed(fake_results(tiny_suite, NONFOOT)))))
    assert [entry["method"] for entry in document["cells"]] == list(NONFOOT)  # grid order, whatever came first
    markdown = render_markdown(document)
    rows = {line.split(" | ")[0].lstrip("| "): line for line in markdown.splitlines() if line.startswith("| ") and "---" not in line}
    assert set(rows) == {"method", *NONFOOT}
    assert "| **0.0** |" in rows["PPO (mask)"] and "| 0.4 |" in rows["PPO + PCA (mask)"]
    assert "| 20.0 |" in rows["open loop (mask)"]
    # forward speed has no better direction: never bold; tied columns are bold in every row
    assert rows["PPO (mask)"].endswith("| 0.500 | 2.0 | 7,680 |") and rows["open loop (ik)"].endswith("| 0.500 | - | - |")
    assert all("| **0.500** |" in rows[method] for method in NONFOOT)
    assert "1 thread(s) per cell" in markdown


def test_several_motions_get_a_mean_table(tmp_path):
    loaded = write_suite(tmp_path, motions=["trot forward slowly", "bound forward slowly"])
    results = fake_results(loaded, NONFOOT)
    for result in results:
        if result["cell"]["motion"] == "bound forward slowly":
            result["metrics"]["nonfoot_contact_fraction"] += 0.1
    markdown = render_markdown(leaderboard_document(loaded, typed(results)))
    assert "Mean over the 2 motions." in markdown and "### bound forward slowly" in markdown
    mean_table = markdown.split("Mean over the 2 motions.")[1].split("###")[0]
    assert "| open loop (mask) | 25.0 |" in mean_table  # (20 + 30) / 2


def test_several_robots_get_a_summary_per_robot_and_method_with_its_worst_motion(tmp_path):
    motions = ["trot forward slowly", "bound forward slowly"]
    methods = [{"name": "open loop (ik)", "retarget": "ik", "policy": "open-loop"},
               {"name": "PPO (mask)", "retarget": "mask", "policy": "ppo", "robots": ["solo8"]}]
    loaded = write_suite(tmp_path, robots=["solo8", "anymal_c"], motions=motions, methods=methods)
    results = fake_results(loaded, {"open loop (ik)": 0.2, "PPO (mask)": 0.0})
    for result in results:
        if result["robot"] == "anymal_c" and result["cell"]["motion"] == "bound forward slowly":
            result["metrics"]["contact_match"] = 0.3
    markdown = render_markdown(leaderboard_document(loaded, typed(results)))
    summary = markdown.split("## Summary")[1].split("\n## ")[0]
    rows = [line for line in summary.splitlines() if line.startswith("| ") and "---" not in line][1:]
    assert [row.split(" | ")[:2] for row in rows] == [["| solo8", "open loop (ik)"], ["| solo8", "PPO (mask)"], ["| anymal_c", "open loop (ik)"]]
    assert rows[2].startswith("| anymal_c | open loop (ik) | 40.0 |") and rows[2].endswith("| bound forward slowly (30.0) |")
    single = render_markdown(leaderboard_document(write_suite(tmp_path), typed(fake_results(write_suite(tmp_path), NONFOOT))))
    assert "## Summary" not in single  # one robot: its own mean table says it all


def test_methods_trained_on_other_motions_are_explained(tmp_path):
    loaded = write_suite(tmp_path, motions=["trot forward slowly", "bound forward slowly"], methods=[
        {"name": "open loop (mask)", "retarget": "mask", "policy": "open-loop"},
        {"name": "PPO (mask)", "retarget": "mask", "policy": "ppo"},
        {"name": "generalist", "retarget": "mask", "policy": "ppo", "train_on": "suite"},
        {"name": "left out", "retarget": "mask", "policy": "ppo", "train_on": "others"},
        {"name": "generalist, 2x", "retarget": "mask", "policy": "ppo", "train_on": "suite", "budget_per": "motion"},
        {"name": "generalist, 18 min", "retarget": "mask", "policy": "ppo", "train_on": "suite", "budget": {"minutes": 18}},
        {"name": "PPO, 9 min", "retarget": "mask", "policy": "ppo", "budget": {"minutes": 9, "envs": 96}}])
    document = leaderboard_document(loaded, typed(fake_results(loaded, {"open loop (mask)": 0.2, "PPO (mask)": 0.0, "generalist": 0.01, "left out": 0.02,
                                                                         "generalist, 2x": 0.0, "generalist, 18 min": 0.0, "PPO, 9 min": 0.0})))
    assert [entry["train_on"] for entry in document["cells"][:7]] == ["motion", "motion", "suite", "others", "suite", "suite", "motion"]
    assert [entry["budget_per"] for entry in document["cells"][:7]] == ["run"] * 4 + ["motion"] + ["run"] * 2
    notes = [line for line in render_markdown(document).splitlines() if line.startswith("Rows `")]
    assert notes == [f"Rows `generalist`: {TRAIN_ON['suite']}, on the same budget as one specialist.",
                     f"Rows `left out`: {TRAIN_ON['others']}, on the same budget as one specialist.",
                     f"Rows `generalist, 2x`: {TRAIN_ON['suite']}, on {BUDGET_PER['motion']}.",
                     f"Rows `generalist, 18 min`: {TRAIN_ON['suite']}, on its own budget, 18 min.",  # not one specialist's
                     "Rows `PPO, 9 min`: trained on its own budget, 9 min, 96 copies."]


def test_missing_cells_are_refused(tiny_suite):
    with pytest.raises(ValueError, match="no result for cells solo8/trot-forward-slowly/ppo-mask-seed0"):
        leaderboard_document(tiny_suite, typed([r for r in fake_results(tiny_suite, NONFOOT) if r["cell"]["method"]["name"] != "PPO (mask)"]))


@pytest.mark.parametrize("name", list_suites())
def test_every_shipped_board_is_current_with_its_suite(name):
    assert check_tables(load_suite(name)) == []


def test_check_catches_a_stale_table_and_a_changed_suite(tmp_path):
    loaded = write_suite(tmp_path)
    assert "missing" in check_tables(loaded)[0]
    write_tables(loaded, leaderboard_document(loaded, typed(fake_results(loaded, NONFOOT))))
    assert check_tables(loaded) == []
    runner = CliRunner()
    assert runner.invoke(app, ["bench", str(loaded.path), "--check"]).exit_code == 0
    document = json.loads(loaded.json_path.read_text())
    document["cells"][2]["metrics"]["contact_match"] = 0.99  # the JSON changed, the Markdown did not
    loaded.json_path.write_text(json.dumps(document))
    (problem,) = check_tables(loaded)
    assert "tiny.md: stale against tiny.json" in problem
    assert runner.invoke(app, ["bench", str(loaded.path), "--check"]).exit_code == 1
    assert runner.invoke(app, ["bench", str(loaded.path), "--render"]).exit_code == 0
    assert check_tables(loaded) == [] and "| **99.0** |" in loaded.markdown_path.read_text()
    changed = write_suite(tmp_path, seeds=[3])
    assert any("made from another version" in problem for problem in check_tables(changed))


def test_committed_tables_are_current():
    """Every shipped suite with committed tables: the Markdown is what its JSON renders to, for this suite YAML."""
    from robomimic_xfer.bench.suite import list_suites, load_suite

    committed = [load_suite(name) for name in list_suites() if load_suite(name).json_path.is_file()]
    assert committed, "no committed leaderboard tables"
    assert [problem for loaded in committed for problem in check_tables(loaded)] == []


def test_rows_worse_than_open_loop_are_marked_and_flagged_replays_named(tiny_suite):
    results = fake_results(tiny_suite, NONFOOT)
    for result in results:
        if result["cell"]["method"]["name"] == "PPO (mask)":
            result["worse_than_open_loop"] = ["joint_rmse_rad"]
        elif result["training"] is not None:
            result["worse_than_open_loop"] = []
        result["replay"] = {"recorded_forward_mps": 0.34, "simulated_forward_mps": 0.27, "forward_correlation": -0.51,
                            "pitch_rate_correlation": 0.42, "flags": ["velocity_mismatch", "pitch_mismatch"]}
    markdown = render_markdown(leaderboard_document(tiny_suite, typed(results)))
    rows = [line for line in markdown.splitlines() if line.startswith("| ")]
    assert any(row.startswith(f"| PPO (mask) {WORSE_MARK} |") for row in rows)
    assert any(row.startswith("| PPO + PCA (mask) |") for row in rows)  # tracks at least as well: unmarked
    assert f"{WORSE_MARK} PPO (mask) tracks worse than open loop on the same reference: trot forward slowly, seed 0: joint RMSE." in markdown
    assert ("correlation -0.51. Pitch rate against the recorded gyro: correlation 0.42. **Flagged: the replay does not follow its "
            "record (velocity_mismatch, pitch_mismatch)") in markdown


def test_rows_off_the_leg_scaled_speed_are_marked(tiny_suite):
    results = fake_results(tiny_suite, NONFOOT)  # every row moves at 0.5 m/s
    for result in results:
        result["metrics"]["forward_mps"] = 0.3 if result["cell"]["method"]["name"] == "PPO (mask)" else 0.5
        result["replay"] = {"recorded_forward_mps": 0.45, "simulated_forward_mps": 0.4, "forward_correlation": 0.9,
                            "flags": [], "scaled_forward_mps": 0.45}
    markdown = render_markdown(leaderboard_document(tiny_suite, typed(results)))
    rows = [line for line in markdown.splitlines() if line.startswith("| ")]
    assert "Scaled by leg length to this robot, the recorded speed is +0.450 m/s." in markdown
    assert any(row.startswith(f"| PPO (mask) {SPEED_MARK} |") for row in rows)  # 0.3 is 33 % below 0.45
    assert any(row.startswith("| PPO + PCA (mask) |") for row in rows)  # 0.5 is 11 % above: unmarked
    assert f"{SPEED_MARK} PPO (mask) moves at +0.300 m/s, more than 30% off the leg-length-scaled recorded speed (+0.450 m/s)." in markdown


def test_tables_record_the_versions_they_were_written_with_and_check_names_differences(tiny_suite, monkeypatch):
    document = leaderboard_document(tiny_suite, typed(fake_results(tiny_suite, NONFOOT)))
    assert document["versions"] == installed_versions() and document["versions"]["mujoco"] != "missing"
    assert f"mujoco {document['versions']['mujoco']}" in render_markdown(document)
    assert version_differences(document) == []
    older = document | {"versions": document["versions"] | {"torch": "1.0.0"}}
    assert version_differences(older) == [f"torch: tables made with 1.0.0, installed {installed_versions()['torch']}"]


def test_robustness_and_other_engines_become_columns(tiny_suite):
    from robomimic_xfer.evaluate.result import Robustness, SweepPoint

    results = typed(fake_results(tiny_suite, NONFOOT))
    point = SweepPoint(value=0.4, falls=1, nonfoot_contact_fraction=0.1, contact_match=0.8, joint_rmse_rad=0.1)
    scores = {"open loop (mask)": 0.0, "open loop (ik)": 0.25, "PPO (mask)": 0.75, "PPO + PCA (mask)": 0.5}
    results = [result.model_copy(update={
        "robustness": Robustness(score=scores[result.cell.method["name"]], rollouts=4, factors={"friction": [point]}),
        "sim2sim": {"pybullet": {"contact_match": 0.6, "nonfoot_contact_fraction": 0.01, "joint_rmse_rad": 0.2, "falls": 0}},
        "protocol": result.protocol.model_copy(update={"sweep": {"friction": [0.4]}}),
    }) for result in results]
    document = leaderboard_document(tiny_suite, results)
    assert document["cells"][2]["robustness_score"] == 0.75 and document["cells"][2]["sim2sim"]["pybullet"]["falls"] == 0
    markdown = render_markdown(document)
    header = next(line for line in markdown.splitlines() if line.startswith("| method"))
    assert "| robust. (%) | pybullet contact match (%) | pybullet non-foot (%) | pybullet joint RMSE (rad) | pybullet falls (rollouts) |" in header
    row = next(line for line in markdown.splitlines() if line.startswith("| PPO (mask)"))
    assert "| **75.0** | **60.0** | **1.0** | **0.200** | **0** |" in row
    assert "Robustness (`robust.`)" in markdown and "friction 0.4" in markdown and "Sim-to-sim" in markdown
    plain = render_markdown(leaderboard_document(tiny_suite, typed(fake_results(tiny_suite, NONFOOT))))
    assert "robust." not in plain and "pybullet" not in plain


def test_an_assisted_source_replay_is_named_in_the_motions_note():
    from robomimic_xfer.bench.leaderboard import _replay_note

    replay = {"simulated_forward_mps": 0.42, "recorded_forward_mps": 0.41, "forward_correlation": 0.68, "flags": []}
    assert "assisted" not in _replay_note(replay)
    note = _replay_note(replay | {"assisted": True, "assist_torque_ratio": 0.17})
    assert "fell open loop and was assisted" in note and "RMS 0.17 of the robot's weight" in note
