"""Where cells run: a local pool of processes (the default) or a Ray cluster (``pip install 'robomimic-xfer[ray]'``).

Both run units of cells (``cell.training_groups``: the cells that share one training run, run in one worker) and
call ``on_result(job, result)`` as each cell finishes and ``on_error(job, exception)`` when its unit fails; the
other units go on. With Ray, every node needs robomimic-xfer installed and the bench folder (store and cells) on a
file system all of them see.
"""

from __future__ import annotations

import multiprocessing
import os
import threading
import time
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass
from typing import Callable

from ..errors import XferError
from ..evaluate.result import EvalResult
from .cell import CellJob, run_cells

OnResult = Callable[[CellJob, EvalResult], None]
OnError = Callable[[CellJob, BaseException], None]


Unit = list[CellJob]


def report(unit: Unit, results: list[EvalResult] | None, exc: BaseException | None, on_result: OnResult, on_error: OnError) -> None:
    """Each cell of ``unit``: its result, or the unit's error."""
    for index, job in enumerate(unit):
        if exc is None:
            on_result(job, results[index])
        else:
            on_error(job, exc)


def run_local(units: list[Unit], workers: int, on_result: OnResult, on_error: OnError) -> None:
    """``workers`` processes (spawned, so each has its own MuJoCo and torch threads); one worker runs in-process."""
    if workers == 1:
        for unit in units:
            try:
                results, failure = run_cells(unit), None
            except Exception as exc:  # noqa: BLE001 - a failed unit is reported, the others still run
                results, failure = None, exc
            report(unit, results, failure, on_result, on_error)
        return
    with ProcessPoolExecutor(max_workers=workers, mp_context=multiprocessing.get_context("spawn"),
                             initializer=die_with_parent, initargs=(os.getpid(),)) as pool:
        futures = {pool.submit(run_cells, unit): unit for unit in units}
        try:
            for future in as_completed(futures):
                exc = future.exception()
                report(futures[future], None if exc else future.result(), exc, on_result, on_error)
        except BaseException:
            pool.shutdown(wait=False, cancel_futures=True)
            raise


PARENT_POLL_S = 0.5


def die_with_parent(parent: int) -> None:
    """In a pool worker: exit as soon as the bench process ``parent`` is gone, however it ended (SIGKILL included),
    so no worker keeps training into a cell folder nobody collects."""

    def watch() -> None:
        while os.getppid() == parent:
            time.sleep(PARENT_POLL_S)
        os._exit(1)

    threading.Thread(target=watch, name="die-with-parent", daemon=True).start()


def run_ray(units: list[Unit], address: str | None, on_result: OnResult, on_error: OnError, local_cpus: int) -> None:
    """Each unit a Ray task asking for as many CPUs as it runs threads; ``address`` None starts a local Ray."""
    try:
        import ray
    except ImportError:
        raise XferError("--executor ray needs Ray: pip install 'robomimic-xfer[ray]'") from None
    started = not ray.is_initialized()
    if started:
        options = {"address": address} if address else {"num_cpus": local_cpus}
        ray.init(include_dashboard=False, log_to_driver=False, **options)
    try:
        remote = ray.remote(run_cells)
        pending = {remote.options(num_cpus=unit[0].threads).remote(unit): unit for unit in units}
        while pending:
            (ready,), _ = ray.wait(list(pending), num_returns=1)
            unit = pending.pop(ready)
            try:
                results, failure = ray.get(ready), None
            except ray.exceptions.RayTaskError as exc:
                results, failure = None, exc.cause if exc.cause is not None else exc
            report(unit, results, failure, on_result, on_error)
    finally:
        if started:
            ray.shutdown()


@dataclass(frozen=True)
class Executor:
    """A way to run cells: ``run(units, workers, threads_per_job, address, on_result, on_error)``."""

    name: str
    summary: str  # one line for help texts
    run: Callable[[list[Unit], int, int, "str | None", OnResult, OnError], None]


EXECUTORS = {executor.name: executor for executor in (
    Executor("local", "a pool of processes on this machine",
             lambda units, workers, threads, address, on_result, on_error: run_local(units, min(workers, max(1, len(units))), on_result, on_error)),
    Executor("ray", "a Ray cluster, local unless --address; pip install 'robomimic-xfer[ray]'",
             lambda units, workers, threads, address, on_result, on_error: run_ray(units, address, on_result, on_error, local_cpus=workers * threads)),
)}


def executor_named(name: str) -> Executor:
    if name not in EXECUTORS:
        raise XferError(f"--executor {name!r}: expected one of {', '.join(EXECUTORS)}")
    return EXECUTORS[name]
