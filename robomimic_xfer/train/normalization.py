"""The observation normaliser of a canonical-layout policy: rsl-rl's running mean and std on every input but the
morphology descriptor's, which pass through as they are.

The descriptor is already scaled by fixed constants (``robots/descriptor.py``). A running std over the training
robots is 0 for every feature they share (one robot: all of them), and rsl-rl's ``(x - mean) / (std + 0.01)``
would multiply a held-out robot's difference in such a feature by 100: a policy played on a robot it never saw
would see inputs far outside anything it trained on. So those columns keep mean 0 and std 1 throughout.
"""

from __future__ import annotations

import torch
from rsl_rl.modules.normalization import EmpiricalNormalization


class PassThroughNormalization(EmpiricalNormalization):
    """``EmpiricalNormalization`` with the columns ``start:stop`` of its input left as they are."""

    def __init__(self, source: EmpiricalNormalization, start: int, stop: int):
        super().__init__(source._mean.shape[1:], source.eps, source.until)
        self.start, self.stop = start, stop
        self.load_state_dict(source.state_dict())
        self._pass_through()

    @torch.jit.unused
    def update(self, x: torch.Tensor) -> None:
        super().update(x)
        self._pass_through()

    @torch.jit.unused
    def _pass_through(self) -> None:
        with torch.no_grad():
            self._mean[:, self.start : self.stop] = 0.0
            self._var[:, self.start : self.stop] = 1.0
            self._std[:, self.start : self.stop] = 1.0 - self.eps  # (x - 0) / (1 - eps + eps) = x


def pass_descriptor_through(runner, observation_size: int, descriptor_size: int) -> None:
    """Give the actor's and the critic's normalisers (when the task normalises) a pass-through for the descriptor,
    the last ``descriptor_size`` of the actor's ``observation_size`` inputs (the critic sees them at the same place,
    its privileged inputs after them). Call it after any checkpoint is loaded: it starts from the loaded statistics."""
    if not descriptor_size:
        return
    for model in (runner.alg.actor, runner.alg.critic):
        if isinstance(model.obs_normalizer, EmpiricalNormalization):
            model.obs_normalizer = PassThroughNormalization(model.obs_normalizer, observation_size - descriptor_size, observation_size)
