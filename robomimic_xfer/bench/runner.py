"""``xfer bench``: prepare a suite's references, run its cells (skipping those already done), write its tables.

The bench folder (default ``runs/bench/<suite>``) holds the suite's own motion store (``store/``) and one folder
per cell (``cells/<robot>/<motion>/<method>[-seed<k>]/``: ``result.json`` and, for trained methods, the run; a
generalist's cells share one run, ``cells/<robot>/_suite/<method>[-seed<k>]/run``). A cell whose ``result.json``
matches its current specification is done; so is a cell that another suite's bench folder beside it (a sibling of
``runs/bench/<suite>``) has finished with the same specification, whose result and run are copied in (with every
cell sharing its run). Any other cell runs again from scratch (with every cell sharing its run, so one generalist's
results all come from one policy), so an interrupted bench resumes where it stopped. Runs that fine-tune another
cell's run (``init_from``) train after it, and again whenever it does.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

from ..errors import XferError
from ..loaders.ingest import ingest
from ..retarget.pipeline import retarget_many
from ..store import MotionStore
from ..yaml_config import ConfigError
from ..evaluate.result import EvalResult
from .cell import CellJob, borrowed_results, cell_job, finished_result, training_groups, training_stages
from .executors import executor_named
from .leaderboard import leaderboard_document, write_tables
from .suite import LoadedSuite, cells


@dataclass
class BenchProgress:
    """Callbacks of a bench run: ``planned(total, done, borrowed)`` (the cells, those already done, and how many of
    those were copied from another suite's bench folder), then ``finished(job, result)`` or ``failed(job, exc)``."""

    planned: Callable[[int, int, int], None] = lambda total, done, borrowed: None
    finished: Callable[[CellJob, EvalResult], None] = lambda job, result: None
    failed: Callable[[CellJob, BaseException], None] = lambda job, exc: None


def prepare_references(loaded: LoadedSuite, store: MotionStore) -> dict[tuple[str, str, str], str]:
    """Ingest the suite's dataset and retarget each motion for each robot and method: (robot, retarget, label) -> id."""
    suite = loaded.suite
    ingest(None if suite.dataset == "sample" else suite.dataset, store)
    raw = store.catalog(stage="raw")
    ids = {}
    for index, label in enumerate(suite.motions):
        match = raw[raw["label"] == label]
        if match.empty:
            raise ConfigError(f"{loaded.path}: motions.{index}: no raw motion labelled {label!r} in {suite.dataset}; "
                              f"labels there: {', '.join(sorted(set(raw['label'])))}")
        ids[label] = match["motion_id"].iloc[0]
    references = {}
    for robot in suite.robots:
        for retarget in dict.fromkeys(method.retarget for method in suite.methods if method.runs_on(robot)):
            motions = retarget_many(store, robot, retarget, list(ids.values()))
            for label, motion in zip(ids, motions):
                references[(robot, retarget, label)] = motion.motion_id
    return references


def run_suite(loaded: LoadedSuite, out: Path, workers: int | None = None, executor: str = "local",
              address: str | None = None, progress: BenchProgress | None = None) -> dict:
    """Run every cell not yet done and write the suite's tables; returns the leaderboard document."""
    progress = progress or BenchProgress()
    cpus = os.cpu_count() or 1
    workers = workers or cpus
    threads = max(1, cpus // workers)
    store = MotionStore(out / "store")
    references = prepare_references(loaded, store)
    def of(robot: str, retarget: str) -> dict[str, str]:
        return {label: references[(robot, retarget, label)] for label in loaded.suite.motions}

    by_key: dict[str, CellJob] = {}
    for cell in cells(loaded.suite):  # a fine-tuned cell's source (an earlier method, same robot and motion) comes first
        source = cell.source(loaded)
        by_key[cell.key] = cell_job(loaded, cell, of(cell.robot, cell.method.retarget), store.root, out, threads,
                                    {robot: of(robot, cell.method.retarget) for robot in cell.training_robots(loaded.suite.robots)},
                                    None if source is None else by_key[source.key])
    jobs = list(by_key.values())
    results = {job.key: finished_result(job) for job in jobs}
    stages: list[list[list[CellJob]]] = []
    retrained: set[str] = set()
    borrowed_cells = 0
    for stage in training_stages(training_groups(jobs)):  # a run fine-tuning one that trains again trains again too
        todo = []
        for group in stage:
            if group[0].init_from in retrained:
                todo.append(group)
            elif any(results[job.key] is None for job in group):
                borrowed = borrowed_results(group, out)
                if borrowed is None:
                    todo.append(group)
                else:
                    results |= {job.key: result for job, result in zip(group, borrowed)}
                    borrowed_cells += len(group)
        retrained |= {group[0].run_folder for group in todo if group[0].run_folder is not None}
        stages.append(todo)
    progress.planned(len(jobs), len(jobs) - sum(len(group) for todo in stages for group in todo), borrowed_cells)
    errors: list[str] = []
    failed_runs: set[str] = set()  # training runs that failed: the runs fine-tuning them cannot start

    def finished(job: CellJob, result: EvalResult) -> None:
        results[job.key] = result
        progress.finished(job, result)

    def failed(job: CellJob, exc: BaseException) -> None:
        errors.append(f"{job.key}: {exc}")
        if job.run_folder is not None:
            failed_runs.add(job.run_folder)
        progress.failed(job, exc)

    for todo in stages:
        runnable = [group for group in todo if group[0].init_from not in failed_runs]
        for job in (job for group in todo if group[0].init_from in failed_runs for job in group):
            failed(job, XferError(f"the run it fine-tunes, {job.init_from}, failed"))
        if runnable:
            executor_named(executor).run(runnable, workers, threads, address, finished, failed)
    if errors:
        raise XferError("cells failed (the others are kept; rerun to retry):\n" + "\n".join(errors))
    document = leaderboard_document(loaded, list(results.values()))
    write_tables(loaded, document)
    return document
