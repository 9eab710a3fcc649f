"""The run directory of ``xfer train``: its layout and the only code that reads or writes it.

::

    RUN_DIR/
      config.json                   what is trained: robot, motions (``motion_ids``), every robot with its
                                    motions (``robots``), task, seed, sizes, machine (written atomically)
      metrics.jsonl                 one JSON line per PPO iteration, appended and flushed; a kill can tear at most
                                    the last line, which readers skip
      checkpoints/model_<it>.pt     rsl-rl checkpoints after iteration <it>, written atomically
      pca.json                      the motion PCA of the PCA reward, when it is on
      snapshots/policy_<M>min.pt    the policy after M minutes, when asked for
      policy.pt                     the TorchScript actor, exported when training stops
      policy.onnx                   the same actor as ONNX (input ``obs``, output ``actions``; docs/deploy.md)
      training.rrd                  the live Rerun recording of the metrics

A new run goes into a folder that is missing or empty; any other folder is refused unless ``force`` moves its
content aside (never deleted). Resuming continues a run in its own folder from its latest checkpoint, with the
metrics after that checkpoint dropped, or branches into a new folder from any checkpoint.
"""

from __future__ import annotations

import json
import os
import re
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

from .atomic import atomic_open, atomic_path, naming_the_file, write_text_atomic
from .errors import XferError

CONFIG = "config.json"
METRICS = "metrics.jsonl"
CHECKPOINTS = "checkpoints"
PCA = "pca.json"
POLICY = "policy.pt"
ONNX_POLICY = "policy.onnx"
TRAINING_RECORDING = "training.rrd"
REQUIRED_CONFIG_KEYS = ("robot", "robot_yaml", "motion_ids", "task")
CHECKPOINT_NAME = re.compile(r"model_(\d+)\.pt")


def trained_robots(config: dict) -> dict[str, dict]:
    """Robot name -> its ``robot_yaml`` and ``motion_ids``, for every robot a run's ``config.json`` trained on
    (``robots``; the first is also ``robot``). A run written before runs over several robots names its one robot."""
    return config.get("robots") or {config["robot"]: {"robot_yaml": config["robot_yaml"], "motion_ids": config["motion_ids"]}}


@dataclass(frozen=True)
class RunDir:
    path: Path

    @property
    def config_path(self) -> Path:
        return self.path / CONFIG

    @property
    def metrics_path(self) -> Path:
        return self.path / METRICS

    @property
    def policy_path(self) -> Path:
        return self.path / POLICY

    @property
    def onnx_policy_path(self) -> Path:
        return self.path / ONNX_POLICY

    @property
    def pca_path(self) -> Path:
        return self.path / PCA

    @property
    def recording_path(self) -> Path:
        return self.path / TRAINING_RECORDING

    def is_run(self) -> bool:
        return self.config_path.is_file()

    def checkpoint_path(self, iteration: int) -> Path:
        return self.path / CHECKPOINTS / f"model_{iteration}.pt"

    def snapshot_path(self, minutes: float) -> Path:
        """Where the policy exported after ``minutes`` of training goes."""
        return self.path / "snapshots" / f"policy_{minutes:g}min.pt"

    def checkpoints(self) -> list[tuple[int, Path]]:
        """(iteration, path) of every checkpoint, oldest first; other files in ``checkpoints/`` are ignored."""
        found = []
        for path in (self.path / CHECKPOINTS).glob("model_*.pt"):
            match = CHECKPOINT_NAME.fullmatch(path.name)
            if match:
                found.append((int(match.group(1)), path))
        return sorted(found)

    def read_config(self) -> dict:
        try:
            config = json.loads(self.config_path.read_text())
        except FileNotFoundError:
            raise XferError(f"{self.path}: not a run directory (no {CONFIG}; `xfer train` writes one)") from None
        except (json.JSONDecodeError, UnicodeDecodeError) as exc:
            raise XferError(f"{self.config_path}: not valid JSON ({exc})") from exc
        if not isinstance(config, dict):
            raise XferError(f"{self.config_path}: expected a JSON object")
        if "motion_id" in config and "motion_ids" not in config:  # a run of one motion, written before generalists
            config["motion_ids"] = [config.pop("motion_id")]
        missing = [key for key in REQUIRED_CONFIG_KEYS if key not in config]
        if missing:
            raise XferError(f"{self.config_path}: missing {', '.join(missing)}")
        return config

    def write_config(self, config: dict) -> None:
        write_text_atomic(json.dumps(config, indent=2) + "\n", self.config_path)

    def write_pca(self, pca: dict) -> None:
        write_text_atomic(json.dumps(pca) + "\n", self.pca_path)

    def metrics(self) -> list[dict]:
        """The metrics lines; a torn last line (a kill while appending) is skipped, a bad line before it is an error."""
        if not self.metrics_path.is_file():
            return []
        lines = [line for line in self.metrics_path.read_text(errors="replace").splitlines() if line.strip()]
        parsed = []
        for number, line in enumerate(lines, 1):
            try:
                parsed.append(json.loads(line))
            except json.JSONDecodeError as exc:
                if number == len(lines):
                    break
                raise XferError(f"{self.metrics_path}, line {number}: not a JSON metrics line ({exc})") from exc
        return parsed

    def append_metrics(self, line: dict) -> None:
        """Append one iteration's line and push it to disk, so a kill loses at most the line being written."""
        with naming_the_file(self.metrics_path), self.metrics_path.open("a") as handle:
            handle.write(json.dumps(line) + "\n")
            handle.flush()
            os.fsync(handle.fileno())

    def keep_metrics_until(self, iteration: int, lines: list[dict] | None = None) -> None:
        """Rewrite the metrics with only the lines of iterations up to ``iteration`` (from ``lines``, default this
        run's own): what a resume from that iteration's checkpoint starts from."""
        kept = [line for line in (self.metrics() if lines is None else lines) if line.get("iteration", -1) <= iteration]
        with atomic_open(self.metrics_path) as handle:
            handle.write("".join(json.dumps(line) + "\n" for line in kept).encode())

    def save_checkpoint(self, iteration: int, save: Callable[[str], None]) -> Path:
        """``save(path)`` writes the checkpoint after ``iteration``; it lands atomically at ``checkpoint_path``."""
        path = self.checkpoint_path(iteration)
        with atomic_path(path) as temporary:
            save(str(temporary))
        return path


def prepare_new_run(path: Path, force: bool = False) -> Path | None:
    """Make ``path`` an empty folder for a new run. A folder with content is refused, or with ``force`` renamed
    aside (``<name>.old-<time>``, returned) so nothing is lost."""
    if path.exists() and not path.is_dir():
        raise XferError(f"--run-dir {path}: a file, not a folder")
    if not path.exists() or not any(path.iterdir()):
        path.mkdir(parents=True, exist_ok=True)
        return None
    if not force:
        what = f"is a run already: `--resume {path}` continues it," if RunDir(path).is_run() else "is not empty and not a run:"
        raise XferError(f"--run-dir {path} {what} pick another folder, or --force to move its content aside")
    stamp = time.strftime("%Y%m%d-%H%M%S")
    aside, suffix = path.with_name(f"{path.name}.old-{stamp}"), 1
    while aside.exists():
        aside, suffix = path.with_name(f"{path.name}.old-{stamp}-{suffix}"), suffix + 1
    path.rename(aside)
    path.mkdir()
    return aside


@dataclass(frozen=True)
class ResumePoint:
    """Where a resume starts: the checkpoint, its iteration, and the run it belongs to (None: a loose file)."""

    checkpoint: Path
    iteration: int
    run: RunDir | None


def resume_point(resume: Path, option: str = "--resume") -> ResumePoint:
    """The checkpoint ``option`` (``--resume`` or ``--init-from``) names: a run directory (its latest checkpoint) or a
    checkpoint file."""
    if resume.is_dir():
        run = RunDir(resume)
        checkpoints = run.checkpoints()
        if not checkpoints:
            raise XferError(f"{option} {resume}: no {CHECKPOINTS}/model_<iteration>.pt in it")
        iteration, path = checkpoints[-1]
        return ResumePoint(path, iteration, run)
    if not resume.is_file():
        raise XferError(f"{option} {resume}: no such run directory or checkpoint")
    match = CHECKPOINT_NAME.fullmatch(resume.name)
    if not match:
        raise XferError(f"{option} {resume}: a checkpoint is named model_<iteration>.pt")
    owner = RunDir(resume.parent.parent) if resume.parent.name == CHECKPOINTS else None
    return ResumePoint(resume, int(match.group(1)), owner if owner is not None and owner.is_run() else None)
