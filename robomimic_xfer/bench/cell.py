"""One cell of a suite as a plain, picklable job, and the function that runs cells in a worker process (local pool
or Ray): train when the method is PPO (once for the cells that share a run: a generalist's, a robot left out's, or a
policy over the robots'; from scratch, or from another cell's run when fine-tuning), evaluate each under the
protocol, write ``result.json`` into each cell's folder."""

from __future__ import annotations

import hashlib
import json
import shutil
from dataclasses import dataclass
from pathlib import Path

from .. import __version__
from ..atomic import copy_folder_atomic
from ..errors import XferError
from ..evaluate.result import CellRecord, EvalResult
from .suite import ROBOT_SCOPES, SHARED_RUNS, Cell, LoadedSuite

RESULT_FILE = "result.json"


@dataclass(frozen=True)
class CellJob:
    """Everything a worker needs to run one cell. The fields up to ``toolkit_version`` are its specification,
    whose ``digest`` identifies what the result depends on (all of it but the suite's name, so the same cell in two
    suites has one digest: ``borrowed_results``); the rest say where and how it runs."""

    suite: str
    key: str
    robot: str
    motion: str
    motion_id: str
    train_motion_ids: list[str]  # the references of ``robot`` the policy trains on (empty for open loop, or when it never saw the robot)
    method: dict  # the suite's Method, dumped
    seed: int | None  # None for open loop
    budget: dict | None  # the run's Budget (the suite's, or a multiple: ``BUDGET_PER``), dumped; None for open loop
    task: dict  # the resolved task, overrides applied (keys at their defaults left out): a changed task reruns the cell
    protocol: dict  # the protocol's keys that differ from the default protocol
    engines: list[str]  # other simulators the cell is also evaluated in
    toolkit_version: str
    digest: str
    store: str
    folder: str
    run_folder: str | None  # the training run (None for open loop); cells of one generalist share it
    threads: int
    train_robots: dict[str, list[str]] | None = None  # a policy over several robots (``ROBOT_SCOPES``): robot -> its references
    init_from: str | None = None  # fine-tuning (the method's ``init_from``): the training run this cell's run starts from

    def record(self) -> CellRecord:
        return CellRecord(suite=self.suite, key=self.key, robot=self.robot, motion=self.motion, method=self.method,
                          seed=self.seed, digest=self.digest)


def cell_job(loaded: LoadedSuite, cell: Cell, references: dict[str, str], store: Path, out: Path, threads: int,
             robot_references: dict[str, dict[str, str]] | None = None, source: CellJob | None = None) -> CellJob:
    """The job of ``cell``; ``references`` maps each suite motion's label to its reference id for the cell's robot and
    retargeting, ``robot_references`` the same for each robot (what a policy over several robots needs), ``source``
    the job of the cell whose run it fine-tunes (``Cell.source``): its digest is part of this one's."""
    budget = cell.budget(loaded.suite)
    train_robots = None
    if cell.method.train_on in ROBOT_SCOPES:
        labels = cell.training_motions(loaded.suite.motions)
        train_robots = {robot: [(robot_references or {})[robot][label] for label in labels] for robot in cell.training_robots(loaded.suite.robots)}
    spec = {
        "suite": loaded.name, "key": cell.key, "robot": cell.robot, "motion": cell.motion, "motion_id": references[cell.motion],
        "train_motion_ids": (train_robots.get(cell.robot, []) if train_robots is not None
                             else [references[label] for label in cell.training_motions(loaded.suite.motions)]),
        "method": cell.method.specification(), "seed": cell.seed,
        "budget": None if budget is None else budget.model_dump(),
        "task": loaded.task(cell.method).model_dump(exclude_defaults=True), "protocol": loaded.suite.protocol_keys,
        "engines": loaded.suite.engines, "toolkit_version": __version__,
    }
    trained = {} if train_robots is None else {"train_robots": train_robots}  # only then: every other cell keeps its digest
    started = {} if source is None else {"init_from": source.digest}
    content = {key: value for key, value in spec.items() if key != "suite"}
    digest = hashlib.sha256(json.dumps(content | trained | started, sort_keys=True).encode()).hexdigest()[:16]
    run_folder = None if cell.method.policy == "open-loop" else str(out / "cells" / cell.run_key / "run")
    return CellJob(**spec, digest=digest, store=str(store), folder=str(out / "cells" / cell.key), run_folder=run_folder, threads=threads,
                   train_robots=train_robots, init_from=None if source is None else source.run_folder)


def training_groups(jobs: list[CellJob]) -> list[list[CellJob]]:
    """``jobs`` in units that run in one worker: the cells sharing a training run together, every other cell alone."""
    groups: dict[str, list[CellJob]] = {}
    for job in jobs:
        groups.setdefault(job.run_folder or job.key, []).append(job)
    return list(groups.values())


def training_stages(groups: list[list[CellJob]]) -> list[list[list[CellJob]]]:
    """``groups`` (in ``training_groups``' order, where a run's source comes first) in stages that run one after the
    other: first the units trained from scratch, then those fine-tuning a run of the stage before, and so on."""
    stage_of: dict[str, int] = {}
    stages: list[list[list[CellJob]]] = []
    for group in groups:
        source = group[0].init_from
        stage = 0 if source is None else stage_of[source] + 1
        if group[0].run_folder is not None:
            stage_of[group[0].run_folder] = stage
        stages.extend([] for _ in range(stage + 1 - len(stages)))
        stages[stage].append(group)
    return stages


def stored_result(folder: Path) -> EvalResult | None:
    """The ``result.json`` of a cell folder, or None when there is none or it is torn or not a result."""
    try:
        return EvalResult.read(folder / RESULT_FILE)
    except (FileNotFoundError, XferError):
        return None


def _ran_as(result: EvalResult | None, job: CellJob) -> bool:
    """Whether ``result`` is a finished result of ``job``'s specification (its digest)."""
    return result is not None and result.cell is not None and result.cell.digest == job.digest


def finished_result(job: CellJob) -> EvalResult | None:
    """The stored result of ``job`` when it ran to the end with this same specification, else None."""
    result = stored_result(Path(job.folder))
    return result if _ran_as(result, job) else None


def borrowed_results(group: list[CellJob], out: Path) -> list[EvalResult] | None:
    """The results of ``group`` (one cell, or the cells sharing one run) taken from another suite's bench folder
    beside ``out`` (``runs/bench/<other suite>``) that ran every one of them to the end with the same specification,
    with the run they share copied in: an ablation's baseline row is the same cell on every board that has it. Each
    result is written to its cell's folder as this suite's. None when no other bench folder holds them all."""
    others = sorted(path.parent for path in out.parent.glob("*/cells") if path.is_dir() and path.parent.resolve() != out.resolve())
    for other in others:
        found = [stored_result(other / Path(job.folder).relative_to(out)) for job in group]
        if not all(_ran_as(result, job) for result, job in zip(found, group)):
            continue
        run = None if group[0].run_folder is None else Path(group[0].run_folder)
        if run is not None:
            lent = other / run.relative_to(out)
            if not lent.is_dir():
                continue
            copy_folder_atomic(lent, run)
        results = [result.model_copy(update={"cell": job.record(), "run_dir": job.run_folder}) for result, job in zip(found, group)]
        for result, job in zip(results, group):
            result.write(Path(job.folder) / RESULT_FILE)
        return results
    return None


def run_cells(jobs: list[CellJob]) -> list[EvalResult]:
    """Train (PPO methods; once, into the run all of ``jobs`` share) and evaluate each cell; every result is also
    written to its cell's ``result.json``."""
    import torch

    from ..evaluate import load_protocol
    from ..retarget.pipeline import source_replay
    from ..sim.task import TaskConfig
    from ..store import MotionStore
    from ..train.runner import TrainRequest, train, with_budget

    first = jobs[0]
    if len({job.run_folder for job in jobs}) > 1:
        raise XferError(f"cells {', '.join(job.key for job in jobs)} do not share one training run")
    torch.set_num_threads(first.threads)
    store, method, budget = MotionStore(Path(first.store)), first.method, first.budget
    protocol = load_protocol(**(first.protocol | {"threads": first.threads}))
    task = TaskConfig.model_validate(first.task).model_copy(update={"threads": first.threads})
    run = None if method["policy"] == "open-loop" else Path(first.run_folder)
    if run is not None:
        task, budget_s = with_budget(task, budget["iterations"], budget["minutes"], budget["envs"])
        task = task.model_copy(update={"pca": task.pca.model_copy(update={"enabled": method["pca"]})})
        shutil.rmtree(run, ignore_errors=True)  # an interrupted run starts again from scratch
        (robot, motion_ids), *more = (first.train_robots or {first.robot: first.train_motion_ids}).items()
        init_from = None if first.init_from is None else Path(first.init_from)
        train(TrainRequest(robot, motion_ids, task, run, seed=first.seed, init_from=init_from, budget_s=budget_s, more_robots=dict(more)), store)
    nominal = protocol.model_copy(update={"sweep": {}})  # other engines: the nominal rollouts (the sweep is MuJoCo's)
    results = []
    for job in jobs:
        result = _evaluate(job, store, protocol, task, run)
        sim2sim = {engine: _evaluate(job, store, nominal, task, run, engine).metrics for engine in job.engines}
        result = result.model_copy(update={"replay": source_replay(store, job.motion_id), "cell": job.record(), "sim2sim": sim2sim or None})
        result.write(Path(job.folder) / RESULT_FILE)
        results.append(result)
    return results


def _evaluate(job: CellJob, store, protocol, task, run: Path | None, engine: str | None = None) -> EvalResult:
    """``job``'s cell evaluated in ``engine`` (default: the cells' own, MuJoCo): the open-loop baseline, or the policy
    of ``run`` against its open-loop baseline; in another engine only the metrics are kept, so no baseline."""
    from ..evaluate import evaluate_open_loop, evaluate_run
    from ..evaluate.engines import DEFAULT_ENGINE

    engine = engine or DEFAULT_ENGINE
    if run is None:
        return evaluate_open_loop(store, job.robot, job.motion_id, protocol, task, engine=engine)
    return evaluate_run(run, store, protocol, motion_id=job.motion_id, engine=engine, against_open_loop=engine == DEFAULT_ENGINE,
                        robot=job.robot if job.train_robots else None)


def method_of_run(run_dir: Path) -> str | None:
    """The suite method a cell's run directory (``cells/<robot>/<motion>/<method>/run``) trained, from the cell's
    result; None for a run that is not a finished bench cell."""
    result = stored_result(run_dir.parent) if run_dir.name == "run" else None
    return None if result is None or result.cell is None else result.cell.method.get("name")


def motion_cells(folder: Path) -> tuple[list[tuple[str, Path]], list[str], str | None]:
    """A bench motion folder's trained cells on its most common reference, as (method, run directory: the cell's own
    or the generalist run it shares), the methods left out because they played another reference (another
    retargeting), and that common reference's id (None when the folder has no trained cell)."""
    found = []
    for cell in sorted(path.parent for path in folder.glob(f"*/{RESULT_FILE}")):
        result = stored_result(cell)
        shared = (cell.parent.parent / SHARED_RUNS / cell.name / "run", cell.parent.parent.parent / SHARED_RUNS / cell.name / "run")
        run = next((run for run in (cell / "run", *shared) if run.is_dir()), None)
        if result is not None and result.cell is not None and run is not None:
            found.append((result.cell.method["name"], run, result.motion_id))
    if not found:
        return [], [], None
    motion_ids = [motion_id for _, _, motion_id in found]
    common = max(dict.fromkeys(motion_ids), key=motion_ids.count)
    return ([(name, run) for name, run, motion_id in found if motion_id == common],
            [name for name, _, motion_id in found if motion_id != common], common)
