"""One cell of a suite as a plain, picklable job, and the function that runs it in a worker process (local pool or
Ray): train when the method is PPO, evaluate under the protocol, write ``result.json`` into the cell's folder."""

from __future__ import annotations

import hashlib
import json
import shutil
from pathlib import Path

from .. import __version__
from .suite import Cell, LoadedSuite

RESULT_FILE = "result.json"


def cell_job(loaded: LoadedSuite, cell: Cell, motion_id: str, store: Path, out: Path, threads: int) -> dict:
    """Everything a worker needs to run ``cell``; ``digest`` identifies what its result depends on."""
    suite = loaded.suite
    task = loaded.task(cell.method)
    spec = {
        "suite": loaded.name, "key": cell.key, "robot": cell.robot, "motion": cell.motion, "motion_id": motion_id,
        "method": cell.method.model_dump(), "seed": cell.seed,
        "budget": suite.budget.model_dump() if cell.method.policy == "ppo" else None,  # open loop trains nothing
        "task": task.model_dump(),  # the resolved task, overrides applied: a changed task reruns the cell
        "protocol": suite.protocol,
        "toolkit_version": __version__,
    }
    digest = hashlib.sha256(json.dumps(spec, sort_keys=True).encode()).hexdigest()[:16]
    return spec | {"digest": digest, "store": str(store), "folder": str(out / "cells" / cell.key), "threads": threads}


def stored_result(folder: Path) -> dict | None:
    """The ``result.json`` of a cell folder, or None when there is none or it is torn."""
    try:
        return json.loads((folder / RESULT_FILE).read_text())
    except (FileNotFoundError, json.JSONDecodeError):
        return None


def finished_result(job: dict) -> dict | None:
    """The stored result of ``job`` when it ran to the end with this same specification, else None."""
    result = stored_result(Path(job["folder"]))
    return result if result is not None and result.get("cell", {}).get("digest") == job["digest"] else None


def run_cell(job: dict) -> dict:
    """Train (PPO methods) and evaluate one cell; the result is also written to the cell's ``result.json``."""
    import torch

    from ..evaluate import evaluate_open_loop, evaluate_run, load_protocol, write_result
    from ..retarget.pipeline import source_replay
    from ..sim.task import TaskConfig
    from ..store import MotionStore
    from ..train.runner import TrainRequest, train, with_budget

    torch.set_num_threads(job["threads"])
    store, folder, method, budget = MotionStore(Path(job["store"])), Path(job["folder"]), job["method"], job["budget"]
    protocol = load_protocol(**(job["protocol"] | {"threads": job["threads"]}))
    task = TaskConfig.model_validate(job["task"]).model_copy(update={"threads": job["threads"]})
    if method["policy"] == "open-loop":
        result = evaluate_open_loop(store, job["robot"], job["motion_id"], protocol, task)
    else:
        task, budget_s = with_budget(task, budget["iterations"], budget["minutes"], budget["envs"])
        task = task.model_copy(update={"pca": task.pca.model_copy(update={"enabled": method["pca"]})})
        run = folder / "run"
        shutil.rmtree(run, ignore_errors=True)  # an interrupted cell starts again from scratch
        train(TrainRequest(job["robot"], job["motion_id"], task, run, seed=job["seed"], budget_s=budget_s), store)
        result = evaluate_run(run, store, protocol)
    result["replay"] = source_replay(store, job["motion_id"])
    result["cell"] = {key: job[key] for key in ("suite", "key", "robot", "motion", "method", "seed", "digest")}
    write_result(result, folder / RESULT_FILE)
    return result


def method_of_run(run_dir: Path) -> str | None:
    """The suite method a cell's run directory (``cells/<robot>/<motion>/<method>/run``) trained, from the cell's
    result; None for a run that is not a finished bench cell."""
    result = stored_result(run_dir.parent) if run_dir.name == "run" else None
    try:
        return None if result is None else result["cell"]["method"]["name"]
    except (KeyError, TypeError):
        return None


def motion_cells(folder: Path) -> tuple[list[tuple[str, Path]], list[str]]:
    """A bench motion folder's trained cells on its most common reference, as (method, run directory), and the
    methods left out because they trained on another reference (another retargeting)."""
    found = []
    for cell in sorted(path.parent for path in folder.glob(f"*/{RESULT_FILE}")):
        result = stored_result(cell)
        if result is not None and (cell / "run").is_dir():
            found.append((result["cell"]["method"]["name"], cell / "run", result["motion_id"]))
    if not found:
        return [], []
    motion_ids = [motion_id for _, _, motion_id in found]
    common = max(dict.fromkeys(motion_ids), key=motion_ids.count)
    return [(name, run) for name, run, motion_id in found if motion_id == common], [name for name, _, motion_id in found if motion_id != common]
