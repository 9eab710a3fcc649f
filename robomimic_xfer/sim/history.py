"""The actor's short memory (``observation.history_steps``): the joint angles it observed and the corrections it
applied at each of the last N policy steps, newest first. With domain randomisation the actor cannot see the
friction, payload, motor strength or latency a copy plays under; from how its joints answered its last corrections
it can tell. Before an episode's first step the memory repeats its first observation, with zero corrections.
"""

from __future__ import annotations

import numpy as np


class ObservationHistory:
    """N steps of (joint angles (dof,), corrections (actions,)) per copy, for ``envs`` copies."""

    def __init__(self, envs: int, steps: int, dof: int, actions: int):
        self.steps = steps
        self.joint_pos = np.zeros((envs, steps, dof))
        self.corrections = np.zeros((envs, steps, actions))
        self._observed = np.zeros((envs, dof))

    def observe(self, joint_pos: np.ndarray, first: np.ndarray) -> np.ndarray:
        """(envs, steps x (dof + actions)): the memory this observation carries; ``joint_pos`` (envs, dof) is the
        angles observed now, ``first`` (envs,) bool the copies about to take an episode's first step (their memory
        starts over)."""
        if self.steps == 0:
            return np.zeros((len(joint_pos), 0))
        self.joint_pos[first] = joint_pos[first, None]
        self.corrections[first] = 0.0
        self._observed = joint_pos.copy()
        return np.hstack([self.joint_pos.reshape(len(joint_pos), -1), self.corrections.reshape(len(joint_pos), -1)])

    def push(self, correction: np.ndarray) -> None:
        """After a policy step: remember the angles last observed and the ``correction`` (envs, actions) applied."""
        if self.steps == 0:
            return
        self.joint_pos = np.roll(self.joint_pos, 1, axis=1)
        self.corrections = np.roll(self.corrections, 1, axis=1)
        self.joint_pos[:, 0], self.corrections[:, 0] = self._observed, correction
