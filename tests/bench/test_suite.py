"""Suite YAMLs: the shipped ones load, the grid they expand to, and errors that name the file and key."""

from __future__ import annotations

import re

import pytest

from robomimic_xfer.bench.cell import cell_job, training_groups, training_stages
from robomimic_xfer.bench.suite import BUDGET_PER, ROBOT_SCOPES, TRAIN_ON, cells, list_suites, load_suite, slug
from robomimic_xfer.yaml_config import ConfigError

from tests.bench.conftest import write_suite

ONE_ROBOT_SCOPES = [scope for scope in TRAIN_ON if scope not in ROBOT_SCOPES]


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
    methods = first.suite.model_dump()["methods"]
    spelled = [method | {"train_on": "motion", "task": None} for method in methods]
    assert write_suite(tmp_path, methods=spelled).digest == first.digest  # keys at their defaults change nothing
    changed = [method | {"overrides": {"motion_sampling.kind": "uniform"}} for method in methods]
    assert write_suite(tmp_path, methods=changed).digest != first.digest


@pytest.mark.parametrize(("changes", "message"), [
    ({"budget": {"envs": 4}}, r"tiny.yaml: budget: .*give minutes, iterations or both"),
    ({"methods": [{"name": "a", "retarget": "warp", "policy": "ppo"}]}, r"tiny.yaml: methods.0.retarget: Value error, 'warp' is not a retargeting method; expected one of mask, ik"),
    ({"methods": [{"name": "a", "retarget": "ik", "policy": "ppo"}, {"name": "A", "retarget": "mask", "policy": "ppo"}]},
     "method names must be distinct"),
    ({"protocol": {"seed": [1]}}, r"tiny.yaml: protocol: .*seed: Extra inputs"),
    ({"colour": "red"}, "tiny.yaml: colour: unknown key"),
    ({"methods": [{"name": "a", "retarget": "mask", "policy": "open-loop", "train_on": "suite"}]},
     r"methods.0: Value error, train_on 'suite': an open-loop method trains nothing"),
    ({"methods": [{"name": "a", "retarget": "mask", "policy": "ppo", "train_on": "others"}]},
     r"train on the other motions \(train_on: others\): the suite needs two motions or more"),
    ({"methods": [{"name": "a", "retarget": "mask", "policy": "ppo", "train_on": "all"}]}, r"methods.0.train_on: Input should be 'motion', 'suite', 'others', 'robots' or 'other_robots'"),
    ({"methods": [{"name": "a", "retarget": "mask", "policy": "open-loop", "budget_per": "motion"}]},
     r"methods.0: Value error, budget_per 'motion': an open-loop method trains nothing"),
    ({"methods": [{"name": "a", "retarget": "mask", "policy": "ppo", "budget_per": "cell"}]}, r"methods.0.budget_per: Input should be 'run', 'motion' or 'robot'"),

    ({"protocol": "nope"}, r"tiny.yaml: protocol: .*no protocol 'nope'; shipped protocols: default, robustness"),
    ({"protocol": {"sweep": {"gravity": [1.0]}}}, r"tiny.yaml: protocol: .*unknown factor\(s\) gravity"),
    ({"engines": ["mujoco"]}, r"tiny.yaml: engines: .*unknown engine\(s\) mujoco; expected some of pybullet \(cells always play in mujoco\)"),
    *[({"methods": [{"name": name, "retarget": "mask", "policy": "open-loop"}]},
       rf"tiny.yaml: methods.0.name: Value error, '{re.escape(name)}': names a bench folder, so it must start with a letter or digit")
      for name in ("..", ".", "a/b", "../../elsewhere", "-", "")],
    ({"motions": ["trot forward slowly", "../up"]}, r"tiny.yaml: motions: Value error, '\.\./up': names a bench folder"),
    ({"motions": ["trot forward slowly", "Trot forward slowly!"]}, r"motions must be distinct \(also as folder names\)"),
    ({"robots": ["..", "solo8"]}, r"tiny.yaml: robots: Value error, '\.\.': names a bench folder"),
    ({"robots": ["robots/..yaml"]}, r"tiny.yaml: robots: Value error, '\.': names a bench folder"),
    ({"methods": [{"name": "a", "retarget": "mask", "policy": "ppo", "robots": ["go1"]}]},
     r"tiny.yaml: .*methods.0.robots: \['go1'\] are not robots of the suite \(solo8\)"),
    ({"methods": [{"name": "a", "retarget": "mask", "policy": "ppo", "robots": []}]}, r"methods.0.robots: List should have at least 1 item"),
    ({"methods": [{"name": "a", "retarget": "mask", "policy": "ppo", "train_on": "robots"}]},
     r"method 'a' trains over several robots \(train_on: robots\): it needs two robots or more, not \['solo8'\]"),
    ({"robots": ["solo8", "go1"], "methods": [{"name": "a", "retarget": "mask", "policy": "ppo", "train_on": "other_robots", "pca": True}]},
     r"methods.0: Value error, train_on 'other_robots': the PCA motion reward is fitted to one robot's motions"),
    ({"robots": ["solo8", "go1"], "engines": ["pybullet"], "methods": [{"name": "a", "retarget": "mask", "policy": "ppo", "train_on": "robots"}]},
     r"in the canonical observation layout, which pybullet cannot play"),
    ({"methods": [{"name": "a", "retarget": "mask", "policy": "ppo", "init_from": "b"}, {"name": "b", "retarget": "mask", "policy": "ppo"}]},
     r"methods.0.init_from: 'b' is not a method listed before 'a' \(one of none\)"),
    ({"methods": [{"name": "a", "retarget": "mask", "policy": "ppo", "init_from": "a"}]}, r"'a' is not a method listed before 'a'"),
    ({"methods": [{"name": "a", "retarget": "mask", "policy": "open-loop"}, {"name": "b", "retarget": "mask", "policy": "ppo", "init_from": "a"}]},
     r"methods.1.init_from: 'a' is open loop; a run can only start from a trained policy"),
    ({"methods": [{"name": "a", "retarget": "mask", "policy": "open-loop", "budget": {"minutes": 1}}]},
     r"methods.0: Value error, init_from and budget: an open-loop method trains nothing"),
    ({"methods": [{"name": "a", "retarget": "mask", "policy": "ppo"}, {"name": "b", "retarget": "mask", "policy": "ppo", "train_on": "suite", "init_from": "a"}]},
     r"'a' has one policy per motion \(train_on: motion\), 'b' one run per robot \(train_on: suite\)"),
    ({"robots": ["solo8", "go1"], "methods": [{"name": "a", "retarget": "mask", "policy": "ppo", "robots": ["go1"]},
                                             {"name": "b", "retarget": "mask", "policy": "ppo", "init_from": "a"}]},
     r"methods.1.init_from: 'a' has no policy for solo8; give 'b' robots it runs on"),
    ({"robots": ["solo8", "go1"], "methods": [{"name": "a", "retarget": "mask", "policy": "ppo"},
                                             {"name": "b", "retarget": "mask", "policy": "ppo", "train_on": "robots", "init_from": "a"}]},
     r"init_from with train_on 'robots': a fine-tuned run trains on the cell's robot"),
    ({"methods": [{"name": "a", "retarget": "mask", "policy": "ppo"},
                  {"name": "b", "retarget": "mask", "policy": "ppo", "init_from": "a", "overrides": {"ppo.hidden_dims": [32]}}]},
     r"method 'b': init_from 'a': its networks \(.*\[128, 128\].*\) are not this method's task's \(.*\[32\].*\)"),
    ({"methods": [{"name": "a", "retarget": "mask", "policy": "ppo", "budget": {"envs": 4}}]}, r"methods.0.budget: .*give minutes, iterations or both"),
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


def test_each_method_trains_on_its_motion_the_suite_or_the_others(tmp_path):
    motions = ["trot forward slowly", "trot backward slowly", "bound forward slowly"]
    loaded = write_suite(tmp_path, motions=motions, methods=[{"name": name, "retarget": "mask", "policy": "ppo", "train_on": name}
                                                             for name in ONE_ROBOT_SCOPES])
    references = {label: f"id-{index}" for index, label in enumerate(motions)}
    jobs = {(cell.motion, cell.method.train_on): cell_job(loaded, cell, references, tmp_path / "store", tmp_path / "out", 1)
            for cell in cells(loaded.suite)}
    for motion in motions:
        assert jobs[(motion, "motion")].train_motion_ids == [references[motion]]
        assert jobs[(motion, "suite")].train_motion_ids == list(references.values())
        assert jobs[(motion, "others")].train_motion_ids == [references[m] for m in motions if m != motion]
        assert jobs[(motion, "others")].run_folder == str(tmp_path / "out" / "cells" / jobs[(motion, "others")].key / "run")
    shared = {jobs[(motion, "suite")].run_folder for motion in motions}
    assert shared == {str(tmp_path / "out" / "cells" / "solo8" / "_suite" / "suite-seed0" / "run")}
    units = training_groups(list(jobs.values()))  # the generalist's three cells run as one unit, every other cell alone
    assert sorted(len(unit) for unit in units) == [1] * 6 + [3]
    assert len({job.digest for job in jobs.values()}) == len(jobs)


def test_budget_per_motion_gives_a_run_the_budget_of_the_specialists_it_replaces(tmp_path):
    motions = ["trot forward slowly", "trot backward slowly", "bound forward slowly"]
    methods = [{"name": f"{scope} {per}", "retarget": "mask", "policy": "ppo", "train_on": scope, "budget_per": per}
               for scope in ONE_ROBOT_SCOPES for per in BUDGET_PER] + [{"name": "open loop", "retarget": "mask", "policy": "open-loop"}]
    loaded = write_suite(tmp_path, motions=motions, methods=methods, budget={"minutes": 6, "iterations": 10, "envs": 4})
    references = {label: f"id-{index}" for index, label in enumerate(motions)}
    jobs = {cell.method.name: cell_job(loaded, cell, references, tmp_path / "store", tmp_path / "out", 1)
            for cell in cells(loaded.suite) if cell.motion == motions[0]}
    runs = {"motion": 1, "suite": 3, "others": 2}  # the motions each scope trains on
    for scope in ONE_ROBOT_SCOPES:
        assert jobs[f"{scope} run"].budget == {"minutes": 6, "iterations": 10, "envs": 4}
        assert jobs[f"{scope} motion"].budget == {"minutes": 6 * runs[scope], "iterations": 10 * runs[scope], "envs": 4}
    assert jobs["open loop"].budget is None
    assert "budget_per" not in jobs["suite run"].method and jobs["suite motion"].method["budget_per"] == "motion"
    assert jobs["suite run"].digest != jobs["suite motion"].digest


def test_budget_per_run_leaves_cells_made_before_the_key_current(tmp_path):
    method = {"name": "a", "retarget": "mask", "policy": "ppo"}
    before, spelled = (write_suite(tmp_path, methods=[methods]) for methods in (method, method | {"budget_per": "run"}))
    first, second = (cell_job(loaded, cells(loaded.suite)[0], dict.fromkeys(loaded.suite.motions, "id"), tmp_path, tmp_path, 1)
                     for loaded in (before, spelled))
    assert first.digest == second.digest and before.digest == spelled.digest


def test_a_suite_names_a_shipped_protocol_and_other_engines(tmp_path):
    from robomimic_xfer.evaluate.protocol import load_protocol

    loaded = write_suite(tmp_path, protocol="robustness", engines=["pybullet"])
    job = cell_job(loaded, cells(loaded.suite)[0], {label: "ref" for label in loaded.suite.motions}, tmp_path, tmp_path, 1)
    assert load_protocol(**job.protocol) == load_protocol("robustness").model_copy(update={"threads": 2})
    assert job.engines == ["pybullet"]
    plain = write_suite(tmp_path)
    plain_job = cell_job(plain, cells(plain.suite)[0], {label: "ref" for label in plain.suite.motions}, tmp_path, tmp_path, 1)
    assert plain_job.protocol == {"seeds": [0], "gain_scales": [1.0]} and plain_job.engines == [] and plain_job.digest != job.digest


def test_cell_digest_ignores_task_keys_at_their_defaults(tmp_path):
    """A key added to the task schema with a neutral default (as ``randomization`` was) leaves finished cells valid."""
    (tmp_path / "explicit.yaml").write_text("extends: faithful\nrandomization: {}\n")
    implicit = write_suite(tmp_path)
    explicit = write_suite(tmp_path, task="explicit.yaml")
    robust = write_suite(tmp_path, task="robust")
    digests = [cell_job(loaded, cells(loaded.suite)[-1], {label: "ref" for label in loaded.suite.motions}, tmp_path, tmp_path, 1).digest
               for loaded in (implicit, explicit, robust)]
    assert digests[0] == digests[1] != digests[2]


def test_a_suite_chooses_the_simulation_backend_of_its_cells(tmp_path):
    default, warp = write_suite(tmp_path), write_suite(tmp_path, backend="warp", device="cpu")
    method = default.suite.methods[-1]
    assert (default.task(method).backend, default.task(method).device) == ("mujoco", None)
    assert (warp.task(method).backend, warp.task(method).device) == ("warp", "cpu")
    jobs = [cell_job(loaded, cells(loaded.suite)[-1], {label: "ref" for label in loaded.suite.motions}, tmp_path, tmp_path, 1)
            for loaded in (default, write_suite(tmp_path, backend="mujoco"), warp)]
    assert jobs[0].digest == jobs[1].digest != jobs[2].digest and jobs[2].task["backend"] == "warp"
    with pytest.raises(ConfigError, match="backend"):
        write_suite(tmp_path, backend="jax")


def test_a_method_runs_on_the_robots_it_names(tmp_path):
    methods = [{"name": "open loop", "retarget": "ik", "policy": "open-loop"},
               {"name": "leave one out", "retarget": "mask", "policy": "ppo", "train_on": "others", "robots": ["solo8"]}]
    motions = ["trot forward slowly", "trot backward slowly"]
    loaded = write_suite(tmp_path, robots=["solo8", "anymal_c"], motions=motions, methods=methods)
    grid = [(cell.robot, cell.method.name) for cell in cells(loaded.suite)]
    assert grid.count(("solo8", "leave one out")) == 2 and ("anymal_c", "leave one out") not in grid
    assert grid.count(("anymal_c", "open loop")) == 2
    everywhere = write_suite(tmp_path, robots=["solo8", "anymal_c"], motions=motions,
                             methods=[methods[0], {key: value for key, value in methods[1].items() if key != "robots"}])
    first, second = (cell_job(suite, next(c for c in cells(suite.suite) if c.method.policy == "ppo"),
                              dict.fromkeys(motions, "id"), tmp_path, tmp_path, 1) for suite in (loaded, everywhere))
    assert first.digest == second.digest  # which robots a method runs on leaves its cells' specification alone


def test_a_method_over_the_robots_shares_one_run_and_leaving_a_robot_out_one_run_per_robot(tmp_path):
    robots, motions = ["solo8", "go1", "anymal_c"], ["trot forward slowly", "bound forward slowly"]
    methods = [{"name": "fleet", "retarget": "mask", "policy": "ppo", "train_on": "robots", "budget_per": "motion"},
               {"name": "held out", "retarget": "mask", "policy": "ppo", "train_on": "other_robots", "budget_per": "motion"},
               {"name": "own", "retarget": "mask", "policy": "ppo"},
               {"name": "fleet per robot", "retarget": "mask", "policy": "ppo", "train_on": "robots", "budget_per": "robot"}]
    loaded = write_suite(tmp_path, robots=robots, motions=motions, methods=methods, budget={"minutes": 1, "envs": 4})
    references = {robot: {label: f"{robot}-{index}" for index, label in enumerate(motions)} for robot in robots}
    jobs = {(cell.robot, cell.motion, cell.method.name): cell_job(loaded, cell, references[cell.robot], tmp_path / "store", tmp_path / "out", 1,
                                                                  {robot: references[robot] for robot in cell.training_robots(robots)})
            for cell in cells(loaded.suite)}
    cells_dir = tmp_path / "out" / "cells"
    for (robot, motion, method), job in jobs.items():
        if method == "fleet":
            assert job.train_robots == {other: list(references[other].values()) for other in robots}
            assert job.train_motion_ids == list(references[robot].values()) and job.budget["minutes"] == 6  # 3 robots x 2 motions
            assert job.run_folder == str(cells_dir / "_suite" / "fleet-seed0" / "run")
            assert job.task["observation"]["layout"] == "canonical"
        elif method == "held out":
            assert job.train_robots == {other: list(references[other].values()) for other in robots if other != robot}
            assert job.train_motion_ids == [] and job.budget["minutes"] == 4  # 2 other robots x 2 motions
            assert job.run_folder == str(cells_dir / slug(robot) / "_suite" / "held-out-seed0" / "run")
        elif method == "fleet per robot":
            assert job.budget["minutes"] == 3  # one run's budget for each of the 3 robots
        else:
            assert job.train_robots is None and "layout" not in job.task["observation"]
    units = sorted(len(unit) for unit in training_groups(list(jobs.values())))
    assert units == [1] * 6 + [2] * 3 + [6] * 2  # each own cell alone, one unit per robot left out, each fleet's six together
    alone = write_suite(tmp_path, robots=robots, motions=motions, methods=methods[2:3], budget={"minutes": 1, "envs": 4})
    own = next(cell for cell in cells(alone.suite))
    assert cell_job(alone, own, references[own.robot], tmp_path / "store", tmp_path / "out", 1).digest == jobs[(own.robot, own.motion, "own")].digest


def test_a_fine_tuned_method_starts_each_run_from_its_source_cell(tmp_path):
    robots, motions = ["solo8", "go1"], ["trot forward slowly", "bound forward slowly"]
    methods = [{"name": "held out", "retarget": "mask", "policy": "ppo", "train_on": "other_robots"},
               {"name": "tuned", "retarget": "mask", "policy": "ppo", "init_from": "held out", "budget": {"minutes": 0.5}},
               {"name": "tuned again", "retarget": "mask", "policy": "ppo", "init_from": "tuned", "budget": {"iterations": 3}},
               {"name": "own", "retarget": "mask", "policy": "ppo"}]
    loaded = write_suite(tmp_path, robots=robots, motions=motions, methods=methods, budget={"minutes": 3, "envs": 4})
    references = {robot: {label: f"{robot}-{index}" for index, label in enumerate(motions)} for robot in robots}
    jobs = {}
    for cell in cells(loaded.suite):
        source = cell.source(loaded)
        jobs[cell.key] = cell_job(loaded, cell, references[cell.robot], tmp_path / "store", tmp_path / "out", 1,
                                  {robot: references[robot] for robot in cell.training_robots(robots)},
                                  None if source is None else jobs[source.key])
    by_method = {}
    for job in jobs.values():
        by_method.setdefault(job.method["name"], []).append(job)
    for tuned in by_method["tuned"]:  # each motion's run starts from the policy that never saw the cell's robot
        assert tuned.init_from == str(tmp_path / "out" / "cells" / slug(tuned.robot) / "_suite" / "held-out-seed0" / "run")
        assert tuned.budget == {"minutes": 0.5, "iterations": None, "envs": None} and tuned.train_motion_ids == [tuned.motion_id]
        assert tuned.task["observation"]["layout"] == "canonical"  # the networks it starts from see the canonical layout
    assert {job.init_from for job in by_method["tuned again"]} == {job.run_folder for job in by_method["tuned"]}
    assert all(job.init_from is None and "init_from" not in job.method and "budget" not in job.method for job in by_method["own"])
    assert [job.task["observation"].get("layout") for job in by_method["tuned again"]] == ["canonical"] * 4
    stages = training_stages(training_groups(list(jobs.values())))
    assert [sorted({group[0].method["name"] for group in stage}) for stage in stages] == [["held out", "own"], ["tuned"], ["tuned again"]]
    alone = write_suite(tmp_path, robots=robots, motions=motions, methods=methods[3:], budget={"minutes": 3, "envs": 4})
    own = cells(alone.suite)[0]
    assert cell_job(alone, own, references[own.robot], tmp_path / "store", tmp_path / "out", 1).digest == jobs[own.key].digest
    retrained = write_suite(tmp_path, robots=robots, motions=motions, budget={"minutes": 3, "envs": 4},
                            methods=[methods[0] | {"overrides": {"ppo.gamma": 0.9}}, *methods[1:]])
    held_out = next(cell for cell in cells(retrained.suite) if cell.method.name == "held out")
    tuned_cell = next(cell for cell in cells(retrained.suite) if cell.method.name == "tuned" and cell.key in jobs)
    source = cell_job(retrained, held_out, references[held_out.robot], tmp_path / "store", tmp_path / "out", 1,
                      {robot: references[robot] for robot in held_out.training_robots(robots)})
    tuned = cell_job(retrained, tuned_cell, references[tuned_cell.robot], tmp_path / "store", tmp_path / "out", 1, source=source)
    assert tuned.digest != jobs[tuned_cell.key].digest  # a changed source makes the runs that start from it stale


def test_a_fine_tuned_method_takes_the_layout_of_the_policy_it_starts_from(tmp_path):
    methods = [{"name": "canonical", "retarget": "mask", "policy": "ppo", "overrides": {"observation.layout": "canonical"}},
               {"name": "own layout", "retarget": "mask", "policy": "ppo"},
               {"name": "tuned canonical", "retarget": "mask", "policy": "ppo", "init_from": "canonical"},
               {"name": "tuned own", "retarget": "mask", "policy": "ppo", "init_from": "own layout"}]
    loaded = write_suite(tmp_path, methods=methods)
    layouts = [loaded.task(method).observation.layout for method in loaded.suite.methods]
    assert layouts == ["canonical", "robot", "canonical", "robot"]
