"""Deterministic evaluation rollouts over a whole reference: a policy, or the open-loop baseline (zero correction).

Terminations are off (the robot plays the whole reference whatever happens), copies start from the settled first
pose with small joint-angle perturbations, and the numbers a researcher quotes are averaged over copies and frames.
"""

from __future__ import annotations

from typing import Callable

import numpy as np

from ..robots.mjcf import SimModel
from .env import ImitationEnv
from .reference import Reference
from .task import TaskConfig

FALL_HEIGHT_FRACTION = 0.5


def evaluate(
    sim: SimModel,
    reference: Reference,
    task: TaskConfig,
    policy: Callable[[np.ndarray], np.ndarray] | None = None,
    copies: int = 4,
    joint_noise_rad: float = 0.02,
    seed: int = 0,
) -> dict:
    """Mean tracking and plausibility metrics of ``policy`` (actor observations -> actions); None is open loop."""
    quiet = task.model_copy(update={
        "terminations": task.terminations.model_copy(update={"nonfoot_contact": False, "orientation_error_rad": None}),
        "reference_state_init": False,
        "threads": task.threads,
    })
    env = ImitationEnv(sim, reference, quiet, copies, seed)
    rng = np.random.default_rng(seed)
    joint_slots = np.arange(env.batch.qpos.start, env.batch.qpos.stop)[sim.qpos_index]
    env.states[:, joint_slots] += rng.normal(0.0, joint_noise_rad, (copies, sim.morphology.dof))
    records: dict[str, list[np.ndarray]] = {}
    fell = np.zeros(copies, dtype=bool)
    for _ in range(env.max_episode_length):
        observations = env.observations()[0]
        actions = np.zeros((copies, env.num_actions)) if policy is None else policy(observations)
        rewards, _, _, info = env.step(actions)
        height = env.states[:, env.batch.qpos][:, 2]
        fell |= height < FALL_HEIGHT_FRACTION * sim.morphology.standing_base_height
        for key in ("joint_error", "contact_match", "nonfoot", "forward_velocity"):
            records.setdefault(key, []).append(info[key].astype(np.float64))
        records.setdefault("reward", []).append(rewards)
        for name, value in info["terms"].items():
            records.setdefault(f"reward_{name}", []).append(value)
    env.batch.close()
    means = {key: float(np.mean(values)) for key, values in records.items()}
    return {
        "joint_rmse_rad": means.pop("joint_error"),
        "contact_match": means.pop("contact_match"),
        "nonfoot_contact_fraction": means.pop("nonfoot"),
        "forward_mps": means.pop("forward_velocity"),
        "falls": int(fell.sum()),
        "copies": copies,
        **means,
    }
