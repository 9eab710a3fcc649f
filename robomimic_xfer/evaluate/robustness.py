"""The robustness sweep's summary: per factor value, falls, non-foot contact, contact match and joint RMSE over its
seeds; and the robustness score, the fraction of sweep rollouts (value x seed) in which the robot neither fell nor
touched the floor with a non-foot part."""

from __future__ import annotations

import numpy as np

from ..sim.reference import Reference
from .metrics import contact_match, fall_frames, joint_rmse
from .protocol import EvalProtocol
from .recording import Rollouts
from .result import Robustness, SweepPoint


def robustness_summary(rollouts: Rollouts, reference: Reference, morphology, protocol: EvalProtocol) -> Robustness:
    """``rollouts`` recorded by ``record_sweep`` under ``protocol``, summarised per sweep value."""
    frames = rollouts.frames
    fell = fall_frames(rollouts, morphology, protocol) < frames
    clean = ~fell & ~rollouts.nonfoot.any(axis=1)
    seeds = len(protocol.seeds)
    factors: dict[str, list[SweepPoint]] = {}
    for index, (name, value) in enumerate(protocol.sweep_points):
        at = np.arange(index * seeds, (index + 1) * seeds)
        factors.setdefault(name, []).append(SweepPoint(
            value=value, falls=int(fell[at].sum()), nonfoot_contact_fraction=float(rollouts.nonfoot[at].mean()),
            contact_match=contact_match(rollouts.contacts[at], reference.contacts[:frames]),
            joint_rmse_rad=joint_rmse(rollouts.joint_pos[at], reference.joint_pos[:frames]),
        ))
    return Robustness(score=float(clean.mean()), rollouts=len(clean), factors=factors)
