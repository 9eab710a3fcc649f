"""The retargeting methods by name: `--method`, a suite's `retarget:` key, the CLI help and the parametrised tests
all derive from ``RETARGET_METHODS``."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

from ..errors import XferError
from ..motion import Motion
from ..robots.morphology import Morphology
from .ik import ik_retarget
from .mask import mask_retarget

# (source motion, source robot, target robot, own_knees) -> (target columns, report)
Retarget = Callable[[Motion, Morphology, Morphology, bool], tuple[dict, dict]]


@dataclass(frozen=True)
class RetargetMethod:
    name: str
    summary: str  # one line for help texts
    run: Retarget
    uses_own_knees: bool  # whether --own-knees means anything to it (and is recorded in its params)


RETARGET_METHODS = {method.name: method for method in (
    RetargetMethod("mask", "the paper: copy the joints the target has", mask_retarget, True),
    RetargetMethod("ik", "keep the feet's paths", lambda source, source_robot, target, own_knees: ik_retarget(source, source_robot, target), False),
)}


def retarget_method(name: str) -> RetargetMethod:
    if name not in RETARGET_METHODS:
        raise XferError(f"--method {name!r}: expected one of {', '.join(RETARGET_METHODS)}")
    return RETARGET_METHODS[name]


def methods_help() -> str:
    """``mask (the paper: ...) or ik (...)``, for option help."""
    return " or ".join(f"{method.name} ({method.summary})" for method in RETARGET_METHODS.values())
