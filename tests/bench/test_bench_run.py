"""The tiny smoke suite end to end: local pool, resume after an interruption, a local Ray, the CLI, and workers
that die with a killed bench."""

from __future__ import annotations

import json
import subprocess
import sys
import time
from pathlib import Path

import pytest
from typer.testing import CliRunner

from robomimic_xfer.bench.cell import RESULT_FILE, motion_cells
from robomimic_xfer.bench.leaderboard import check_tables
from robomimic_xfer.bench.runner import BenchProgress, run_suite
from robomimic_xfer.cli import app
from robomimic_xfer.errors import XferError
from robomimic_xfer.evaluate.result import EvalResult
from robomimic_xfer.store import MotionStore
from robomimic_xfer.viz.recording import record_comparison
from robomimic_xfer.yaml_config import ConfigError
from tests.bench.conftest import write_suite


def counting_progress() -> tuple[BenchProgress, dict]:
    seen = {"planned": None, "borrowed": None, "finished": []}
    progress = BenchProgress(planned=lambda total, done, borrowed: seen.update(planned=(total, done), borrowed=borrowed),
                             finished=lambda job, result: seen["finished"].append(job.key))
    return progress, seen


def test_local_pool_end_to_end_then_resume(tiny_suite, tmp_path):
    out = tmp_path / "bench"
    progress, seen = counting_progress()
    document = run_suite(tiny_suite, out, workers=2, progress=progress)
    assert seen["planned"] == (4, 0) and len(seen["finished"]) == 4
    assert [entry["method"] for entry in document["cells"]] == [m.name for m in tiny_suite.suite.methods]
    assert check_tables(tiny_suite) == []
    trained = [entry for entry in document["cells"] if entry["policy"] == "ppo"]
    assert all(entry["training"]["iterations"] == 2 and entry["training"]["env_steps"] == 2 * 24 * 4 for entry in trained)
    assert (out / "cells" / trained[0]["key"] / "run" / "policy.pt").is_file()
    # an interrupted run: one cell never finished, another left a half-written result
    (out / "cells" / trained[0]["key"] / RESULT_FILE).unlink()
    (out / "cells" / document["cells"][0]["key"] / RESULT_FILE).write_text('{"cell": ')
    progress, seen = counting_progress()
    again = run_suite(tiny_suite, out, workers=1, progress=progress)
    assert seen["planned"] == (4, 2) and sorted(seen["finished"]) == sorted([trained[0]["key"], document["cells"][0]["key"]])
    assert again["cells"][0]["metrics"] == document["cells"][0]["metrics"]  # open loop is deterministic
    # a changed suite invalidates its cells
    progress, seen = counting_progress()
    run_suite(write_suite(tmp_path, seeds=[1], methods=tiny_suite.suite.model_dump()["methods"][:1] + [
        {"name": "PPO (mask)", "retarget": "mask", "policy": "ppo"}]), out, workers=1, progress=progress)
    assert seen["planned"] == (2, 1)  # the open-loop cell is the same; the PPO cell has another seed


def test_generalist_and_leave_one_out_cells(tmp_path):
    motions = ["trot forward slowly", "bound forward slowly"]
    loaded = write_suite(tmp_path, motions=motions, methods=[
        {"name": "generalist", "retarget": "mask", "policy": "ppo", "train_on": "suite"},
        {"name": "leave one out", "retarget": "mask", "policy": "ppo", "train_on": "others"},
    ])
    out = tmp_path / "bench"
    document = run_suite(loaded, out, workers=2)
    cells = {(entry["motion"], entry["method"]): entry for entry in document["cells"]}
    ids = {motion: cells[(motion, "generalist")]["motion_id"] for motion in motions}
    shared = out / "cells" / "solo8" / "_suite" / "generalist-seed0" / "run"
    for motion in motions:  # one generalist policy, evaluated on each motion it trained on
        assert cells[(motion, "generalist")]["training"]["motion_ids"] == [ids[m] for m in motions]
        result = EvalResult.read(out / "cells" / cells[(motion, "generalist")]["key"] / RESULT_FILE)
        assert result.run_dir == str(shared) and result.motion_id == ids[motion]
        (other,) = set(motions) - {motion}  # left out: trained on the other motion only, evaluated on this one
        assert cells[(motion, "leave one out")]["training"]["motion_ids"] == [ids[other]]
        assert cells[(motion, "leave one out")]["motion_id"] == ids[motion]
    assert json.loads((shared / "config.json").read_text())["motion_ids"] == [ids[m] for m in motions]
    # a generalist cell lost: both of its cells run again (one policy behind the row), the others stay
    (out / "cells" / cells[(motions[1], "generalist")]["key"] / RESULT_FILE).unlink()
    progress, seen = counting_progress()
    run_suite(loaded, out, workers=1, progress=progress)
    assert seen["planned"] == (4, 2) and sorted(seen["finished"]) == sorted(cells[(m, "generalist")]["key"] for m in motions)


def test_cells_another_suite_finished_are_copied_with_their_run(tmp_path):
    motions = ["trot forward slowly", "bound forward slowly"]
    baseline = [{"name": "open loop (mask)", "retarget": "mask", "policy": "open-loop"},
                {"name": "generalist", "retarget": "mask", "policy": "ppo", "train_on": "suite"}]
    first = write_suite(tmp_path, "first", motions=motions, methods=baseline)
    before = {entry["key"]: entry for entry in run_suite(first, tmp_path / "bench" / "first", workers=2)["cells"]}
    ablation = write_suite(tmp_path, "second", motions=motions, methods=baseline + [
        {"name": "generalist, gamma 0.9", "retarget": "mask", "policy": "ppo", "train_on": "suite", "overrides": {"ppo.gamma": 0.9}}])
    out = tmp_path / "bench" / "second"
    progress, seen = counting_progress()
    document = run_suite(ablation, out, workers=2, progress=progress)
    assert seen["planned"] == (6, 4) and seen["borrowed"] == 4  # the baseline rows: copied, not run again
    assert sorted(seen["finished"]) == sorted(entry["key"] for entry in document["cells"] if entry["method"] == "generalist, gamma 0.9")
    shared = out / "cells" / "solo8" / "_suite" / "generalist-seed0" / "run"
    for entry in document["cells"]:
        if entry["key"] in before:
            assert entry["metrics"] == before[entry["key"]]["metrics"]
            result = EvalResult.read(out / "cells" / entry["key"] / RESULT_FILE)
            assert result.cell.suite == "second" and result.run_dir == (None if entry["policy"] == "open-loop" else str(shared))
    assert (shared / "policy.pt").is_file() and check_tables(ablation) == []
    # a bench folder lends a generalist only whole: with one of its cells lost in both, the run trains again
    lost = next(entry["key"] for entry in document["cells"] if entry["method"] == "generalist")
    for folder in ("first", "second"):
        (tmp_path / "bench" / folder / "cells" / lost / RESULT_FILE).unlink()
    progress, seen = counting_progress()
    run_suite(ablation, tmp_path / "bench" / "third", workers=2, progress=progress)
    assert seen["planned"] == (6, 4) and seen["borrowed"] == 4
    assert sorted(seen["finished"]) == sorted(entry["key"] for entry in document["cells"] if entry["method"] == "generalist")
    other = write_suite(tmp_path, "fourth", motions=motions, seeds=[1], methods=baseline)
    progress, seen = counting_progress()
    run_suite(other, tmp_path / "bench" / "fourth", workers=2, progress=progress)
    assert seen["planned"] == (4, 2) and seen["borrowed"] == 2  # another seed: only open loop (which has none) is the same


def test_one_policy_over_the_robots_and_leaving_a_robot_out(tmp_path):
    loaded = write_suite(tmp_path, robots=["solo8", "go1"], methods=[
        {"name": "fleet", "retarget": "mask", "policy": "ppo", "train_on": "robots"},
        {"name": "held out", "retarget": "mask", "policy": "ppo", "train_on": "other_robots"},
    ])
    out = tmp_path / "bench"
    document = run_suite(loaded, out, workers=1)
    cells = {(entry["robot"], entry["method"]): entry for entry in document["cells"]}
    ids = {robot: cells[(robot, "fleet")]["motion_id"] for robot in ("solo8", "go1")}
    fleet = out / "cells" / "_suite" / "fleet-seed0" / "run"
    assert list(json.loads((fleet / "config.json").read_text())["robots"]) == ["solo8", "go1"]
    for robot, other in (("solo8", "go1"), ("go1", "solo8")):  # one policy played on each robot; the one left out never saw it
        assert cells[(robot, "fleet")]["training"]["motion_ids"] == [ids["solo8"], ids["go1"]]
        assert EvalResult.read(out / "cells" / cells[(robot, "fleet")]["key"] / RESULT_FILE).run_dir == str(fleet)
        held_out = EvalResult.read(out / "cells" / cells[(robot, "held out")]["key"] / RESULT_FILE)
        assert held_out.robot == robot and held_out.motion_id == ids[robot] and held_out.training.motion_ids == [ids[other]]
    assert check_tables(loaded) == [] and "one policy over every motion of the suite on every robot" in loaded.markdown_path.read_text()
    runs, _, played = motion_cells(out / "cells" / "go1" / "trot-forward-slowly")  # `xfer view` of a motion folder
    assert dict(runs) == {"fleet": fleet, "held out": out / "cells" / "go1" / "_suite" / "held-out-seed0" / "run"} and played == ids["go1"]
    recording = record_comparison(MotionStore(out / "store"), runs, tmp_path / "compare.rrd", played)
    assert recording.stat().st_size > 0



def test_fine_tuned_cells_start_from_their_source_run_and_follow_it(tmp_path):
    loaded = write_suite(tmp_path, robots=["solo8", "go1"], methods=[
        {"name": "held out", "retarget": "mask", "policy": "ppo", "train_on": "other_robots"},
        {"name": "tuned", "retarget": "mask", "policy": "ppo", "init_from": "held out", "budget": {"iterations": 1, "envs": 4}},
    ])
    out = tmp_path / "bench"
    document = run_suite(loaded, out, workers=2)
    cells = {(entry["robot"], entry["method"]): entry for entry in document["cells"]}
    for robot in ("solo8", "go1"):
        tuned = out / "cells" / cells[(robot, "tuned")]["key"] / "run"
        started = json.loads((tuned / "config.json").read_text())["initialized_from"]
        assert Path(started).parent.parent == out / "cells" / robot / "_suite" / "held-out-seed0" / "run"  # its checkpoints/
        assert cells[(robot, "tuned")]["training"]["iterations"] == 1 and cells[(robot, "held out")]["training"]["iterations"] == 2
    assert "each run starts from the weights of `held out`'s policy" in loaded.markdown_path.read_text()
    (out / "cells" / cells[("go1", "held out")]["key"] / RESULT_FILE).unlink()  # go1's source trains again, so its fine-tuning does
    progress, seen = counting_progress()
    run_suite(loaded, out, workers=1, progress=progress)
    assert seen["planned"] == (4, 2) and sorted(seen["finished"]) == sorted(cells[("go1", method)]["key"] for method in ("held out", "tuned"))


def test_a_failed_source_fails_the_runs_that_fine_tune_it(tmp_path, monkeypatch):
    import robomimic_xfer.train.runner as training

    loaded = write_suite(tmp_path, methods=[
        {"name": "own", "retarget": "mask", "policy": "ppo"},
        {"name": "tuned", "retarget": "mask", "policy": "ppo", "init_from": "own"},
    ])

    def broken(request, store):
        raise XferError(f"no training for {request.run_dir}")

    monkeypatch.setattr(training, "train", broken)
    progress, seen = counting_progress()
    failures = []
    progress.failed = lambda job, exc: failures.append((job.method["name"], str(exc)))
    with pytest.raises(XferError, match=r"tuned-seed0: the run it fine-tunes, \S*/own-seed0/run, failed"):
        run_suite(loaded, tmp_path / "bench", workers=1, progress=progress)
    assert [name for name, _ in failures] == ["own", "tuned"] and "no training for" in failures[0][1]

def test_local_ray_end_to_end(tmp_path):
    pytest.importorskip("ray")
    loaded = write_suite(tmp_path, methods=[{"name": "open loop (mask)", "retarget": "mask", "policy": "open-loop"},
                                            {"name": "PPO (mask)", "retarget": "mask", "policy": "ppo"}])
    runner = CliRunner()
    outcome = runner.invoke(app, ["bench", str(loaded.path), "--executor", "ray", "--jobs", "2", "--out", str(tmp_path / "bench")])
    assert outcome.exit_code == 0, outcome.output
    document = json.loads(loaded.json_path.read_text())
    assert [entry["method"] for entry in document["cells"]] == ["open loop (mask)", "PPO (mask)"]
    assert document["cells"][1]["training"]["iterations"] == 2 and check_tables(loaded) == []


def test_failures_and_bad_requests_are_reported(tmp_path, monkeypatch):
    with pytest.raises(ConfigError, match=r"tiny.yaml: motions.0: no raw motion labelled 'moonwalk' .*labels there: bound forward slowly"):
        run_suite(write_suite(tmp_path, motions=["moonwalk"]), tmp_path / "bench")
    with pytest.raises(ConfigError, match=r"tiny.yaml: method .*: task: .*missing-task.yaml: cannot read"):
        write_suite(tmp_path, task="missing-task.yaml")
    def training_fails(*args, **kwargs):
        raise RuntimeError("the trainer broke")

    monkeypatch.setattr("robomimic_xfer.train.runner.train", training_fails)  # one worker runs the cells in-process
    broken = write_suite(tmp_path)
    progress, seen = counting_progress()
    with pytest.raises(XferError, match=r"cells failed .*\n.*ppo-mask-seed0: the trainer broke"):
        run_suite(broken, tmp_path / "bench", workers=1, progress=progress)
    assert len(seen["finished"]) == 2 and not broken.json_path.exists()  # the open-loop cells ran and are kept
    outcome = CliRunner().invoke(app, ["bench", str(broken.path), "--executor", "slurm"])
    assert outcome.exit_code == 1 and "expected one of local, ray" in str(outcome.exception)


def test_bench_workers_die_with_a_killed_bench(tmp_path):
    psutil = pytest.importorskip("psutil")
    loaded = write_suite(tmp_path, methods=[{"name": "PPO (mask)", "retarget": "mask", "policy": "ppo"}], seeds=[0, 1],
                         budget={"iterations": 100000, "envs": 4})
    bench = subprocess.Popen([sys.executable, "-m", "robomimic_xfer", "bench", str(loaded.path), "--jobs", "2",
                              "--out", str(tmp_path / "bench")], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.monotonic() + 180
    workers: list = []
    while time.monotonic() < deadline and bench.poll() is None:
        metrics = list((tmp_path / "bench" / "cells").glob("**/run/metrics.jsonl"))
        if len(metrics) == 2:  # both workers are training
            workers = [child for child in psutil.Process(bench.pid).children(recursive=True) if "spawn" in " ".join(child.cmdline())]
            break
        time.sleep(0.5)
    assert len(workers) >= 2, "the bench never got two workers training"
    bench.kill()
    bench.wait()
    gone, alive = psutil.wait_procs(workers, timeout=20)
    for orphan in alive:
        orphan.kill()
    assert alive == [], f"workers outlived the killed bench: {[p.pid for p in alive]}"
