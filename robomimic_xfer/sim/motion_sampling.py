"""Which motion of the library each new episode plays: the registry of motion samplers (task key
``motion_sampling.kind``).

``uniform`` draws every motion equally often; ``tracking_error`` draws a motion in proportion to its running mean
joint RMSE (so the motions tracked worst get the most practice), with ``uniform_share`` of the draws kept uniform
so that no motion is forgotten once it is tracked well. The same samplers split a run's copies between its robots
(task key ``motion_sampling.robots``, ``sim/fleet.py``), on each robot's running error.
"""

from __future__ import annotations

import numpy as np

MOTION_SAMPLERS = {
    "uniform": "every motion equally often",
    "tracking_error": "in proportion to each motion's running mean joint RMSE",
}
INITIAL_ERROR_RAD = 0.1  # the running error of a motion before it was tracked at all (every motion starts equal)


def sampling_shares(kind: str, errors: np.ndarray, uniform_share: float) -> np.ndarray:
    """Each of ``errors``' share of the draws under sampler ``kind`` (they sum to 1)."""
    uniform = np.full(len(errors), 1.0 / len(errors))
    if kind == "uniform":
        return uniform
    return uniform_share * uniform + (1.0 - uniform_share) * errors / errors.sum()


class MotionSampler:
    def __init__(self, motions: int, kind: str, uniform_share: float, smoothing: float, rng: np.random.Generator):
        if kind not in MOTION_SAMPLERS:
            raise ValueError(f"motion sampler {kind!r}: expected one of {', '.join(MOTION_SAMPLERS)}")
        self.kind, self.uniform_share, self.smoothing, self.rng = kind, uniform_share, smoothing, rng
        self.errors = np.full(motions, INITIAL_ERROR_RAD)

    @property
    def probabilities(self) -> np.ndarray:
        return sampling_shares(self.kind, self.errors, self.uniform_share)

    def sample(self, count: int) -> np.ndarray:
        """``count`` motion indices drawn from ``probabilities``."""
        if len(self.errors) == 1:
            return np.zeros(count, dtype=np.int64)
        return self.rng.choice(len(self.errors), size=count, p=self.probabilities)

    def observe(self, motions: np.ndarray, joint_error: np.ndarray) -> None:
        """Fold one policy step's per-copy joint RMSE (rad) into each tracked motion's running mean (an exponential
        average with weight ``smoothing`` per step on the motion's mean over its copies)."""
        counts = np.bincount(motions, minlength=len(self.errors))
        tracked = counts > 0
        means = np.bincount(motions, weights=joint_error, minlength=len(self.errors))[tracked] / counts[tracked]
        self.errors[tracked] += self.smoothing * (means - self.errors[tracked])
