"""Suite YAMLs: the shipped ones load, the grid they expand to, and errors that name the file and key."""

from __future__ import annotations

import pytest

from robomimic_xfer.bench.cell import cell_job
from robomimic_xfer.bench.suite import cells, list_suites, load_suite
from robomimic_xfer.yaml_config import ConfigError

from tests.bench.conftest import write_suite


def test_shipped_suites_load_and_expand():
    assert {"smoke", "go1_to_solo8", "go1_to_anymal"} <= set(list_suites())
    solo8 = load_suite("go1_to_solo8")
    grid = cells(solo8.suite)
    trained = [cell for cell in grid if cell.method.policy == "ppo"]
    motions, methods, seeds = len(solo8.suite.motions), len(solo8.suite.methods), len(solo8.suite.seeds)
    open_loop = sum(method.policy == "open-loop" for method in solo8.suite.methods)
    assert len(grid) == motions * (open_loop + (methods - open_loop) * seeds)
    assert all(cell.seed is None for cell in grid if cell.method.policy == "open-loop")
    assert len({cell.key for cell in grid}) == len(grid) and trained
    assert {robot for robot in load_suite("go1_to_anymal").suite.robots} == {"anymal", "anymal_c"}


def test_cell_keys_are_folder_names():
    (cell, *_) = cells(load_suite("smoke").suite)
    assert cell.key == "solo8/trot-forward-slowly/open-loop-mask"


def test_digest_follows_the_content(tmp_path):
    first = write_suite(tmp_path)
    assert write_suite(tmp_path).digest == first.digest
    assert write_suite(tmp_path, seeds=[0, 1]).digest != first.digest


@pytest.mark.parametrize(("changes", "message"), [
    ({"budget": {"envs": 4}}, r"tiny.yaml: budget: .*give minutes, iterations or both"),
    ({"methods": [{"name": "a", "retarget": "warp", "policy": "ppo"}]}, r"tiny.yaml: methods.0.retarget: Value error, 'warp' is not a retargeting method; expected one of mask, ik"),
    ({"methods": [{"name": "a", "retarget": "ik", "policy": "ppo"}, {"name": "A", "retarget": "mask", "policy": "ppo"}]},
     "method names must be distinct"),
    ({"protocol": {"seed": [1]}}, r"tiny.yaml: protocol: .*seed: Extra inputs"),
    ({"colour": "red"}, "tiny.yaml: colour: unknown key"),
])
def test_bad_suites_are_named(tmp_path, changes, message):
    with pytest.raises(ConfigError, match=message):
        write_suite(tmp_path, **changes)


def test_unknown_suite_lists_the_shipped_ones():
    with pytest.raises(ConfigError, match="no suite 'nope'; shipped suites: .*smoke"):
        load_suite("nope")


def test_methods_name_their_task_and_overrides(tmp_path):
    methods = [
        {"name": "paper", "retarget": "mask", "policy": "ppo", "task": "paper"},
        {"name": "faithful, gamma 0.99", "retarget": "mask", "policy": "ppo", "overrides": {"ppo.gamma": 0.99}},
        {"name": "faithful", "retarget": "mask", "policy": "ppo"},
    ]
    loaded = write_suite(tmp_path, methods=methods)
    paper, slow, faithful = (loaded.task(method) for method in loaded.suite.methods)
    assert paper.rewards.joint_error == "norm" and not paper.reference_state_init
    assert slow.ppo.gamma == 0.99 and faithful.ppo.gamma != 0.99 and slow.rewards == faithful.rewards
    jobs = [cell_job(loaded, cell, dict.fromkeys(loaded.suite.motions, "id"), tmp_path / "store", tmp_path / "out", 1) for cell in cells(loaded.suite)]
    assert len({job.digest for job in jobs}) == 3 and jobs[1].task["ppo"]["gamma"] == 0.99
    with pytest.raises(ConfigError, match=r"tiny.yaml: method 'x': task: .*ppo.gama: unknown task key"):
        write_suite(tmp_path, methods=[{"name": "x", "retarget": "mask", "policy": "ppo", "overrides": {"ppo.gama": 1}}])
    with pytest.raises(ConfigError, match=r"tiny.yaml: method 'x': task: no task 'fast'"):
        write_suite(tmp_path, methods=[{"name": "x", "retarget": "mask", "policy": "ppo", "task": "fast"}])
