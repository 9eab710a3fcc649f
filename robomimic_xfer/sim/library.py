"""A motion library: several references of one robot as padded arrays, indexed by (motion, frame).

The environment tracks one library; a specialist's holds one motion, a generalist's every motion it trains on.
Frames past a motion's end repeat its last frame, so any (motion, frame) index is valid.
"""

from __future__ import annotations

from dataclasses import dataclass, fields
from typing import Sequence

import numpy as np

from ..errors import XferError
from .reference import Reference

FIELDS = tuple(field.name for field in fields(Reference) if field.name not in ("motion_id", "fps"))  # the per-frame arrays


@dataclass(frozen=True)
class MotionLibrary:
    motion_ids: tuple[str, ...]
    fps: float
    lengths: np.ndarray  # (M,) frames of each motion
    joint_pos: np.ndarray  # (M, T_max, dof)
    joint_vel: np.ndarray  # (M, T_max, dof)
    base_pos: np.ndarray  # (M, T_max, 3)
    base_quat: np.ndarray  # (M, T_max, 4)
    base_lin_vel: np.ndarray  # (M, T_max, 3) base frame
    base_ang_vel: np.ndarray  # (M, T_max, 3) base frame
    contacts: np.ndarray  # (M, T_max, 4) bool

    @classmethod
    def of(cls, references: Reference | Sequence[Reference]) -> "MotionLibrary":
        """The library of ``references`` (one or several, all of one robot's joints and one frame rate)."""
        refs = [references] if isinstance(references, Reference) else list(references)
        if not refs:
            raise XferError("a motion library needs at least one reference")
        rates = sorted({ref.fps for ref in refs})
        widths = sorted({ref.joint_pos.shape[1] for ref in refs})
        if len(rates) > 1 or len(widths) > 1:
            raise XferError(f"the motions {', '.join(ref.motion_id for ref in refs)} differ in frame rate ({rates}) "
                            f"or joints ({widths}); one library needs one of each (resample them to one rate: reference.resampled)")
        longest = max(ref.frames for ref in refs)

        def padded(array: np.ndarray) -> np.ndarray:
            return np.concatenate([array, np.repeat(array[-1:], longest - len(array), axis=0)])

        arrays = {name: np.stack([padded(getattr(ref, name)) for ref in refs]) for name in FIELDS}
        return cls(motion_ids=tuple(ref.motion_id for ref in refs), fps=rates[0],
                   lengths=np.array([ref.frames for ref in refs]), **arrays)

    @property
    def motions(self) -> int:
        return len(self.motion_ids)
