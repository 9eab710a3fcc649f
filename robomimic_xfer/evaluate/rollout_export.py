"""``xfer eval --export-rollouts``: the evaluation's rollouts as a LeRobot dataset, one episode per rollout.

Features as in every export (``lerobot_fields``); ``action`` is the PD joint targets the robot was given (the
reference plus the policy's correction; the reference alone in open loop). Episodes are in protocol order: gain
scales, then seeds; the README says which is which. The motion's licence carries over.
"""

from __future__ import annotations

from pathlib import Path

from ..lerobot_fields import FIELD_ORDER, card_text, episode, features_for
from ..lerobot_layout import write_dataset
from ..loaders.lerobot import CARD_FILE
from ..motion import Motion
from .protocol import EvalProtocol
from .recording import Rollouts


def export_rollouts(rollouts: Rollouts, motion: Motion, protocol: EvalProtocol, out: Path) -> int:
    """Write ``rollouts`` (of reference ``motion``) to ``out``; returns the episode count."""
    fields = list(FIELD_ORDER)  # a rollout records every field
    runs = [(scale, seed) for scale in protocol.gain_scales for seed in protocol.seeds]
    episodes = [
        episode(motion.label, {
            "joint_pos": rollouts.joint_pos[r], "joint_vel": rollouts.joint_vel[r], "base_pos": rollouts.base_pos[r],
            "base_quat": rollouts.base_quat[r], "base_lin_vel": rollouts.base_vel[r, :, :3],
            "base_ang_vel": rollouts.base_vel[r, :, 3:], "contact": rollouts.contacts[r],
        }, rollouts.joint_target[r])
        for r in range(len(runs))
    ]
    card = card_text(name=f"xfer_rollouts_{motion.robot}", title=f"Evaluation rollouts of {motion.motion_id}",
                     robot=motion.robot, licence=motion.licence, attribution=f"derived from {motion.source} ({motion.motion_id})",
                     fields=fields, joint_names=motion.joint_names, canonical_joints=motion.canonical_joints)
    lines = [f"# Evaluation rollouts of {motion.motion_id} (robomimic-xfer)", "",
             "One episode per rollout of the evaluation protocol; `action` is the PD joint targets. Licence: "
             f"{motion.licence}, derived from {motion.source}.", "", "| episode | PD gain scale | seed |", "|---|---|---|"]
    lines += [f"| {i} | {scale:g} | {seed} |" for i, (scale, seed) in enumerate(runs)]
    return write_dataset(out, fps=rollouts.fps, robot_type=motion.robot, features=features_for(fields, motion.joint_names),
                         episodes=episodes, extra_files={CARD_FILE: card, "README.md": "\n".join(lines) + "\n"})
