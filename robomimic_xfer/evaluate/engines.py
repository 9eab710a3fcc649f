"""The simulators an evaluation can play its rollouts in (``xfer eval --engine``), by name.

``mujoco`` is the simulator the policies train in (``recording.record_rollouts``); ``pybullet`` plays the same
reference and policy in PyBullet (``pybullet_engine.record_rollouts_pybullet``), a sim-to-sim check that needs the
optional extra ``sim2sim``. Every engine's recorder has ``record_rollouts``' signature and returns ``Rollouts``.
"""

from __future__ import annotations

import importlib
from dataclasses import dataclass
from typing import TYPE_CHECKING, Callable

from ..errors import XferError
from ..extras import require_extra

if TYPE_CHECKING:
    from .recording import Rollouts

DEFAULT_ENGINE = "mujoco"


@dataclass(frozen=True)
class Engine:
    name: str
    summary: str
    extra: str | None  # the optional dependency extra it needs (pip install 'robomimic-xfer[extra]'), None: none
    module: str  # where its recorder lives (imported when first used, so an absent extra fails only then)
    function: str
    requires: tuple[str, ...] = ()  # modules it imports, checked before the recorder is returned


ENGINES = {
    "mujoco": Engine("mujoco", "MuJoCo, the simulator the policies train in", None, "robomimic_xfer.evaluate.recording", "record_rollouts"),
    "pybullet": Engine("pybullet", "PyBullet, sim-to-sim: the same robot, PD and reference in a second physics engine", "sim2sim",
                       "robomimic_xfer.evaluate.pybullet_engine", "record_rollouts_pybullet", requires=("pybullet",)),
}


def engine_recorder(name: str) -> Callable[..., "Rollouts"]:
    """The record function of engine ``name`` (``record_rollouts``' signature); an ``XferError`` for an unknown
    name, or for an engine whose optional extra is not installed."""
    engine = ENGINES.get(name)
    if engine is None:
        raise XferError(f"unknown engine {name!r}; expected one of {', '.join(ENGINES)}")
    require_extra(f"engine {name!r}", engine.requires, engine.extra)
    return getattr(importlib.import_module(engine.module), engine.function)
