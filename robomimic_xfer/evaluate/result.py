"""The evaluation result: one typed record (``EvalResult``), the only code that writes or reads its JSON file.

Fields are documented in docs/metrics.md ("The result file"). ``metrics`` maps every key of ``METRICS`` (and each
reward term, ``reward_<term>``) to its value; a bench cell adds ``replay`` (the source replay's fidelity) and
``cell`` (which suite cell it is).
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Literal

from pydantic import BaseModel, ConfigDict, ValidationError

from ..atomic import write_text_atomic
from ..errors import XferError
from ..robots.mjcf import MODEL_PHYSICS_HZ
from ..sim.task import TaskConfig
from .engines import DEFAULT_ENGINE
from .protocol import DEFAULT_PROTOCOL_NAME, EvalProtocol, shipped_protocols

RESULT_SCHEMA_VERSION = 1


def result_file_name(stem: str, protocol: str | None, engine: str) -> str:
    """Where ``xfer eval`` writes a result by default: ``<stem>.json`` (``eval``, ``eval-<motion>``,
    ``<motion>-open-loop``), with ``-<protocol>`` added for a shipped protocol other than the default (by name, not a
    YAML path) and ``-<engine>`` for an engine other than the default, so those evaluations keep their own files."""
    parts = [stem]
    if protocol in shipped_protocols() and protocol != DEFAULT_PROTOCOL_NAME:
        parts.append(protocol)
    if engine != DEFAULT_ENGINE:
        parts.append(engine)
    return "-".join(parts) + ".json"


class Record(BaseModel):
    """A frozen record whose unknown keys are refused."""

    model_config = ConfigDict(extra="forbid", frozen=True)


class TrainingSummary(Record):
    wall_s: float  # wall-clock training time, all sessions of a resumed run
    iterations: int
    env_steps: int
    machine: dict
    motion_ids: list[str] = []  # the motions the policy trained on (the evaluated one may be among them or not)
    physics_hz: float = MODEL_PHYSICS_HZ  # the physics rate it trained at (``control.physics_hz``; runs before the key: 1 kHz)


class CellRecord(Record):
    """The bench cell a result belongs to; ``digest`` identifies the specification it ran."""

    suite: str
    key: str
    robot: str
    motion: str
    method: dict
    seed: int | None  # None for open loop, which has no training seed
    digest: str


class SweepPoint(Record):
    """One value of a robustness sweep's factor, over the protocol's seeds."""

    value: float
    falls: int  # rollouts (of the seeds) that fell
    nonfoot_contact_fraction: float
    contact_match: float
    joint_rmse_rad: float


class Robustness(Record):
    score: float  # fraction of sweep rollouts with no fall and no non-foot floor contact
    rollouts: int  # sweep rollouts: values x seeds
    factors: dict[str, list[SweepPoint]]  # factor -> its values, in the protocol's order


class EvalResult(Record):
    schema_version: int = RESULT_SCHEMA_VERSION
    toolkit_version: str
    subject: Literal["open-loop", "policy"]
    robot: str
    motion_id: str
    run_dir: str | None
    protocol: EvalProtocol
    task: TaskConfig
    pca_source: Literal["run", "store"]
    evaluated_on: dict
    metrics: dict[str, float | int | None]
    training: TrainingSummary | None = None
    policy_format: str | None = None  # the exported file a policy ran from (``evaluate/policies.py``)
    open_loop: dict[str, float | int | None] | None = None  # a policy's open-loop baseline, tracking metrics only
    worse_than_open_loop: list[str] | None = None  # the tracking metrics on which the policy is worse than that
    robustness: Robustness | None = None  # the protocol's sweep, when it has one (``robustness.py``)
    engine: str = "mujoco"  # the simulator that played the rollouts (``engines.py``)
    physics_hz: float = MODEL_PHYSICS_HZ  # the physics rate it was evaluated at: always the models' own 1 kHz
    sim2sim: dict[str, dict[str, float | int | None]] | None = None  # a bench cell's metrics in other engines (nominal protocol)
    replay: dict | None = None
    cell: CellRecord | None = None

    @property
    def rollouts(self) -> int:
        return self.protocol.rollouts

    def write(self, path: Path) -> None:
        write_text_atomic(json.dumps(self.model_dump(mode="json"), indent=2, allow_nan=False) + "\n", path)

    @classmethod
    def read(cls, path: Path) -> "EvalResult":
        """The result in ``path``; a file that is not one is an error naming it and the first bad key."""
        try:
            return cls.model_validate_json(path.read_text())
        except ValidationError as exc:
            first = exc.errors()[0]
            where = ".".join(map(str, first["loc"])) or "(top level)"
            raise XferError(f"{path}: not an evaluation result ({where}: {first['msg']})") from None
