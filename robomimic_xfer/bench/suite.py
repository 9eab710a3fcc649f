"""Benchmark suites: a YAML file in ``leaderboards/`` validated by this schema (keys documented in
docs/leaderboards.md), and the grid of cells it expands to: robot x motion x method x seed.
"""

from __future__ import annotations

import hashlib
import json
import re
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any, Literal

from pydantic import Field, ValidationError, field_validator, model_validator

from ..shipped import installed_copy, shipped_dir
from ..sim.backends import BACKENDS, DEFAULT_BACKEND, Simulation
from ..yaml_config import ConfigError, StrictModel, load_yaml_model, shipped_names, shipped_or_path

LEADERBOARDS_DIR = shipped_dir("leaderboards")
TRAIN_ON = {  # what a trained method's policies learn from, per robot and seed
    "motion": "one policy per motion, trained on it (a specialist)",
    "suite": "one policy over every motion of the suite (a generalist), evaluated on each",
    "others": "one policy per motion over every other motion of the suite (leave one out: evaluated on the motion it never saw)",
    "robots": "one policy over every motion of the suite on every robot of the method (one policy, many robots), evaluated on each",
    "other_robots": "one policy per robot over every motion of the method's other robots (leave one robot out: evaluated on the robot it never saw, zero-shot)",
}
ROBOT_SCOPES = ("robots", "other_robots")  # the ``TRAIN_ON`` names whose one policy trains over several robots (the canonical layout)
BUDGET_PER = {  # how much of the suite's budget a trained method's run gets
    "run": "the same budget as one specialist",
    "motion": "the budget of all the specialists of the motions it trains on (the suite's budget times their number)",
    "robot": "the budget of one run per robot it trains on (the suite's budget times the robots)",
}
SHARED_RUNS = "_suite"  # cells/<robot>/_suite/<method>: the run a generalist's cells share; cells/_suite/<method>: a policy
# over the robots (train_on: robots); no robot or motion slug starts with _
FOLDER_NAME = re.compile(r"[A-Za-z0-9][^/\\]*")  # what a cell's folders are named after (slugged): never a path or empty


def folder_name(value: str) -> str:
    """``value`` (a method's name, a motion's label, a robot YAML's stem) if a cell folder can be named after it, else
    a ValueError: it must start with a letter or digit and hold no ``/`` or ``\\``, so its slug is one folder."""
    if not FOLDER_NAME.fullmatch(value):
        raise ValueError(f"{value!r}: names a bench folder, so it must start with a letter or digit and hold no / or \\")
    return value


class Budget(StrictModel):
    minutes: float | None = Field(default=None, gt=0)  # wall-clock training time per trained cell
    iterations: int | None = Field(default=None, gt=0)  # PPO iterations per trained cell
    envs: int | None = Field(default=None, gt=0)  # parallel robot copies (default: the task's)

    @model_validator(mode="after")
    def _bounded(self) -> "Budget":
        if self.minutes is None and self.iterations is None:
            raise ValueError("give minutes, iterations or both: training stops at whichever comes first")
        return self

    def times(self, runs: int) -> "Budget":
        """``runs`` times this budget: minutes and iterations multiplied, the copies as they are."""
        return self.model_copy(update={"minutes": self.minutes and self.minutes * runs,
                                       "iterations": self.iterations and self.iterations * runs})


class Method(StrictModel):
    name: str  # row label in the tables, and (slugged) the cells' folder name
    retarget: str  # how the Go1 reference becomes the target's: a name of RETARGET_METHODS
    policy: Literal["open-loop", "ppo"]  # the open-loop baseline, or a PPO residual policy trained per cell
    pca: bool = False  # with ppo: add the PCA motion reward
    train_on: Literal[tuple(TRAIN_ON)] = "motion"  # type: ignore[valid-type]  # with ppo: a name of TRAIN_ON
    budget_per: Literal[tuple(BUDGET_PER)] = "run"  # type: ignore[valid-type]  # with ppo: a name of BUDGET_PER
    task: str | None = None  # this method's task: a shipped task's name or a YAML relative to the suite (default: the suite's)
    overrides: dict[str, Any] = {}  # task keys changed for this method, dotted: {terminations.joint_rmse_rad: null}
    robots: list[str] | None = Field(default=None, min_length=1)  # the suite's robots this method runs on (default: all)
    init_from: str | None = None  # with ppo: fine-tune: the name of an earlier PPO method whose policy for the same cell each run starts from
    budget: Budget | None = None  # with ppo: this method's budget instead of the suite's (``budget_per`` multiplies it)

    @field_validator("name")
    @classmethod
    def _folder_name(cls, value: str) -> str:
        return folder_name(value)

    @field_validator("retarget")
    @classmethod
    def _known_method(cls, value: str) -> str:
        from ..retarget.methods import RETARGET_METHODS

        if value not in RETARGET_METHODS:
            raise ValueError(f"{value!r} is not a retargeting method; expected one of {', '.join(RETARGET_METHODS)}")
        return value

    @model_validator(mode="after")
    def _trains_to_choose(self) -> "Method":
        if self.policy == "open-loop" and self.train_on != "motion":
            raise ValueError(f"train_on {self.train_on!r}: an open-loop method trains nothing")
        if self.policy == "open-loop" and self.budget_per != "run":
            raise ValueError(f"budget_per {self.budget_per!r}: an open-loop method trains nothing")
        if self.policy == "open-loop" and (self.init_from is not None or self.budget is not None):
            raise ValueError("init_from and budget: an open-loop method trains nothing")
        if self.init_from is not None and self.train_on in ROBOT_SCOPES:
            raise ValueError(f"init_from with train_on {self.train_on!r}: a fine-tuned run trains on the cell's robot "
                             "(train_on: motion, suite or others), starting from a policy that may have trained over several")
        if self.train_on in ROBOT_SCOPES and self.pca:
            raise ValueError(f"train_on {self.train_on!r}: the PCA motion reward is fitted to one robot's motions; a policy over several robots trains without it")
        return self

    def runs_on(self, robot: str) -> bool:
        """Whether this method has cells on the suite's robot ``robot``."""
        return self.robots is None or robot in self.robots

    def specification(self) -> dict:
        """The method as a cell's specification records it: every key that says how its cells are made, so not
        ``robots`` (which cells there are), and not ``budget_per``, ``init_from`` or ``budget`` at their defaults
        (added after the first tables were made, so they leave those cells current)."""
        later = {"budget_per": "run", "init_from": None, "budget": None}
        return self.model_dump(exclude={"robots"} | {key for key, default in later.items() if getattr(self, key) == default})


class Suite(StrictModel):
    description: str
    dataset: str = "sample"  # what `xfer ingest` reads: "sample" (the bundled SayTap excerpt) or a location
    motions: list[str] = Field(min_length=1)  # raw motions by label (the episode's language instruction)
    robots: list[str] = Field(min_length=1)  # target robots: shipped names or robot YAML paths
    methods: list[Method] = Field(min_length=1)
    seeds: list[int] = Field(default=[0], min_length=1)  # training seeds; open-loop cells run once
    budget: Budget
    task: str | None = None  # a shipped task's name or a task YAML relative to the suite file (default: faithful)
    protocol: dict | str = {}  # a shipped protocol's name, or overrides of the default protocol's keys (docs/metrics.md)
    engines: list[str] = []  # other simulators every cell is also evaluated in (sim-to-sim): names of ENGINES
    backend: Literal[tuple(BACKENDS)] = DEFAULT_BACKEND  # type: ignore[valid-type]  # the simulation backend cells train and play on
    device: str | None = None  # its device (warp: default the first CUDA GPU)

    @field_validator("motions")
    @classmethod
    def _motion_folders(cls, value: list[str]) -> list[str]:
        return [folder_name(label) for label in value]

    @field_validator("robots")
    @classmethod
    def _robot_folders(cls, value: list[str]) -> list[str]:
        for robot in value:
            folder_name(Path(robot).stem if robot.endswith((".yaml", ".yml")) else robot)
        return value

    @field_validator("protocol")
    @classmethod
    def _known_protocol(cls, value: dict | str) -> dict | str:
        from ..evaluate.protocol import load_protocol

        try:
            load_protocol(value) if isinstance(value, str) else load_protocol(**value)
        except ValidationError as exc:
            raise ValueError("; ".join(f"{'.'.join(map(str, e['loc']))}: {e['msg']}" for e in exc.errors())) from None
        except ConfigError as exc:
            raise ValueError(str(exc)) from None
        return value

    @field_validator("engines")
    @classmethod
    def _known_engines(cls, value: list[str]) -> list[str]:
        from ..evaluate.engines import DEFAULT_ENGINE, ENGINES

        others = [name for name in ENGINES if name != DEFAULT_ENGINE]
        unknown = [name for name in value if name not in others]
        if unknown:
            raise ValueError(f"unknown engine(s) {', '.join(unknown)}; expected some of {', '.join(others)} (cells always play in {DEFAULT_ENGINE})")
        return value

    @property
    def protocol_keys(self) -> dict:
        """What the cells' protocol changes from the default: the overrides, or every key of the named protocol."""
        from ..evaluate.protocol import load_protocol

        return self.protocol if isinstance(self.protocol, dict) else load_protocol(self.protocol).model_dump(exclude={"threads"})

    @model_validator(mode="after")
    def _unique_names(self) -> "Suite":
        for kind, names in (("method names", [method.name for method in self.methods]), ("motions", list(self.motions))):
            if len(set(names)) != len(names) or len({slug(name) for name in names}) != len(names):
                raise ValueError(f"{kind} must be distinct (also as folder names): {names}")
        for index, method in enumerate(self.methods):
            strangers = [robot for robot in method.robots or () if robot not in self.robots]
            if strangers:
                raise ValueError(f"methods.{index}.robots: {strangers} are not robots of the suite ({', '.join(self.robots)})")
        lonely = [method.name for method in self.methods if method.train_on == "others" and len(self.motions) < 2]
        if lonely:
            raise ValueError(f"methods {lonely} train on the other motions (train_on: others): the suite needs two motions or more")
        names = [method.name for method in self.methods]
        for index, method in enumerate(self.methods):
            if method.init_from is None:
                continue
            if method.init_from not in names[:index]:
                raise ValueError(f"methods.{index}.init_from: {method.init_from!r} is not a method listed before {method.name!r} "
                                 f"(one of {', '.join(names[:index]) or 'none'})")
            source = self.methods[names.index(method.init_from)]
            if source.policy != "ppo":
                raise ValueError(f"methods.{index}.init_from: {source.name!r} is open loop; a run can only start from a trained policy")
            if method.train_on == "suite" and source.train_on in ("motion", "others"):
                raise ValueError(f"methods.{index}.init_from: {source.name!r} has one policy per motion (train_on: {source.train_on}), "
                                 f"{method.name!r} one run per robot (train_on: suite): it would not know which to start from")
            missing = [robot for robot in method.robots or self.robots if not source.runs_on(robot)]
            if missing:
                raise ValueError(f"methods.{index}.init_from: {source.name!r} has no policy for {', '.join(missing)}; give "
                                 f"{method.name!r} robots it runs on")
        for method in self.methods:
            if method.train_on in ROBOT_SCOPES:
                robots = method.robots or self.robots
                if len(robots) < 2:
                    raise ValueError(f"method {method.name!r} trains over several robots (train_on: {method.train_on}): it needs two robots or more, not {robots}")
                if self.engines:
                    raise ValueError(f"method {method.name!r} trains over several robots (train_on: {method.train_on}), in the canonical observation "
                                     f"layout, which {', '.join(self.engines)} cannot play; leave engines out of this suite")
        return self


@dataclass(frozen=True)
class LoadedSuite:
    name: str
    path: Path
    suite: Suite
    tables_dir: Path | None = None  # where its tables are, default beside the suite YAML

    @property
    def digest(self) -> str:
        """A hash of the suite's content and of the tasks its methods resolve to: tables made from another content,
        or under a task that has changed since, are stale. Keys at their schema defaults are left out, so a key added
        to the schema with a default that keeps the old behaviour leaves the tables current."""
        content = {"suite": self.suite.model_dump(exclude_defaults=True),
                   "tasks": [self.task(method).model_dump(exclude_defaults=True) for method in self.suite.methods]}
        return hashlib.sha256(json.dumps(content, sort_keys=True).encode()).hexdigest()[:16]

    def task_path(self, method: Method) -> Path:
        """The task YAML ``method`` trains and plays with: its own, else the suite's, else the default task."""
        from ..sim.task import task_path

        name = method.task or self.suite.task
        relative = name is not None and name.endswith((".yaml", ".yml"))
        return task_path((self.path.parent / name).resolve() if relative else name)

    def task(self, method: Method):
        """``method``'s task, overrides applied (a ``TaskConfig``), in the canonical layout when it trains over several
        robots or fine-tunes a policy of that layout."""
        from ..sim.task import load_task, with_overrides

        task = with_overrides(load_task(self.task_path(method)), method.overrides, f"{self.path}: method {method.name!r}: overrides")
        source = self.source(method)  # a fine-tuned run sees the layout of the policy it starts from
        if method.train_on in ROBOT_SCOPES or (source is not None and self.task(source).observation.layout == "canonical"):
            task = task.model_copy(update={"observation": task.observation.model_copy(update={"layout": "canonical"})})
        if (self.suite.backend, self.suite.device) == (DEFAULT_BACKEND, None):
            return task
        return Simulation(self.suite.backend, self.suite.device).applied_to(task)

    def source(self, method: Method) -> Method | None:
        """The method whose policies ``method``'s runs start from (``init_from``), or None."""
        return next((other for other in self.suite.methods if other.name == method.init_from), None)

    @property
    def markdown_path(self) -> Path:
        return (self.tables_dir or self.path.parent) / f"{self.path.stem}.md"

    @property
    def json_path(self) -> Path:
        return (self.tables_dir or self.path.parent) / f"{self.path.stem}.json"

    def writable(self, bench_folder: Path) -> "LoadedSuite":
        """The suite with its tables written to ``bench_folder`` when it is a shipped suite of an installed (read-only)
        copy; otherwise unchanged (a checkout's tables stay beside their YAML, where they are committed)."""
        if installed_copy() and self.path.resolve().is_relative_to(LEADERBOARDS_DIR.resolve()):
            return replace(self, tables_dir=bench_folder)
        return self


@dataclass(frozen=True)
class Cell:
    """One evaluation of the grid; ``seed`` is None for open-loop methods."""

    robot: str
    motion: str  # label
    method: Method
    seed: int | None

    @property
    def key(self) -> str:
        return f"{slug(self.robot)}/{slug(self.motion)}/{self._method_seed}"

    @property
    def run_key(self) -> str:
        """The folder (under ``cells/``) of the training run this cell evaluates: its own, the one every cell of a
        robot's generalist (``train_on: suite``) or of a robot left out (``other_robots``) shares, or the one of a
        policy over the robots (``robots``), shared by all its cells."""
        scope = self.method.train_on
        if scope == "robots":
            return f"{SHARED_RUNS}/{self._method_seed}"
        return f"{slug(self.robot)}/{SHARED_RUNS}/{self._method_seed}" if scope in ("suite", "other_robots") else self.key

    @property
    def _method_seed(self) -> str:
        return slug(self.method.name) + ("" if self.seed is None else f"-seed{self.seed}")

    def budget(self, suite: Suite) -> Budget | None:
        """The training budget of this cell's run (``BUDGET_PER``); None for open loop, which trains nothing."""
        if self.method.policy == "open-loop":
            return None
        budget = self.method.budget or suite.budget
        if self.method.budget_per == "run":
            return budget
        robots = len(self.training_robots(suite.robots))
        return budget.times(robots if self.method.budget_per == "robot" else len(self.training_motions(suite.motions)) * robots)

    def source(self, loaded: "LoadedSuite") -> "Cell | None":
        """The cell whose policy this cell's run starts from (its method's ``init_from``: same robot, motion and
        seed), or None for a run from scratch."""
        source = loaded.source(self.method)
        return None if source is None else Cell(self.robot, self.motion, source, self.seed)

    def training_motions(self, motions: list[str]) -> list[str]:
        """The labels among the suite's ``motions`` this cell's policy trains on, on each of its training robots
        (none for open loop)."""
        if self.method.policy == "open-loop":
            return []
        if self.method.train_on in ("motion", "others"):
            return [self.motion] if self.method.train_on == "motion" else [m for m in motions if m != self.motion]
        return list(motions)

    def training_robots(self, robots: list[str]) -> list[str]:
        """The robots among the suite's ``robots`` this cell's policy trains on: the cell's own, or (``ROBOT_SCOPES``)
        every robot of the method, or every other one (none for open loop)."""
        if self.method.policy == "open-loop":
            return []
        if self.method.train_on not in ROBOT_SCOPES:
            return [self.robot]
        mine = [robot for robot in robots if self.method.runs_on(robot)]
        return mine if self.method.train_on == "robots" else [robot for robot in mine if robot != self.robot]


def slug(text: str) -> str:
    return re.sub(r"[^a-z0-9]+", "-", Path(text).stem.lower() if text.endswith(".yaml") else text.lower()).strip("-")


def list_suites() -> list[str]:
    return shipped_names(LEADERBOARDS_DIR)


def load_suite(name_or_path: str | Path) -> LoadedSuite:
    """A shipped suite by name (``leaderboards/<name>.yaml``) or a suite YAML by path."""
    path = shipped_or_path(name_or_path, LEADERBOARDS_DIR, "suite")
    loaded = LoadedSuite(path.stem, path, load_yaml_model(path, Suite))
    for method in loaded.suite.methods:
        try:
            task = loaded.task(method)
        except ConfigError as exc:
            raise ConfigError(f"{path}: method {method.name!r}: task: {exc}") from exc
        source = loaded.source(method)
        if source is not None and task.network != loaded.task(source).network:
            raise ConfigError(f"{path}: method {method.name!r}: init_from {source.name!r}: its networks ({loaded.task(source).network}) "
                              f"are not this method's task's ({task.network}); fine-tune with the same ppo network keys")
    return loaded


def cells(suite: Suite) -> list[Cell]:
    """The grid, robots outermost: every robot x motion x method (of the methods that run on that robot), trained
    methods once per seed."""
    return [
        Cell(robot, motion, method, seed)
        for robot in suite.robots
        for motion in suite.motions
        for method in suite.methods
        if method.runs_on(robot)
        for seed in ([None] if method.policy == "open-loop" else suite.seeds)
    ]
