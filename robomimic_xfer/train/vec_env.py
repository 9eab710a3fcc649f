"""The imitation environment as an rsl-rl-lib ``VecEnv`` (torch tensors, TensorDict observations)."""

from __future__ import annotations

import numpy as np
import torch
from rsl_rl.env import VecEnv
from tensordict import TensorDict

from ..sim.env import ImitationEnv


class RslImitationEnv(VecEnv):
    """Observation groups: ``policy`` (proprioception, eq. 3) and ``privileged`` (what only the critic sees), as
    tensors on ``device`` (where PPO runs)."""

    def __init__(self, env: ImitationEnv, cfg: dict, device: str = "cpu"):
        self.env = env
        self.num_envs = env.num_envs
        self.num_actions = env.num_actions
        self.max_episode_length = env.max_episode_length
        self.device = device
        self.cfg = cfg
        self.episode_length_buf = torch.zeros(self.num_envs, dtype=torch.long, device=device)
        self.stats: dict[str, list[float]] = {}

    def get_observations(self) -> TensorDict:
        actor, privileged = self.env.observations()
        return TensorDict(
            {"policy": self._tensor(actor), "privileged": self._tensor(privileged)}, batch_size=[self.num_envs], device=self.device,
        )

    def _tensor(self, values: np.ndarray, dtype=torch.float32) -> torch.Tensor:
        return torch.as_tensor(values, dtype=dtype, device=self.device)

    def step(self, actions: torch.Tensor):
        rewards, terminated, time_outs, info = self.env.step(actions.detach().cpu().numpy().astype(np.float64))
        self.episode_length_buf = self._tensor(self.env.index, torch.long)
        log = {f"reward/{name}": float(value.mean()) for name, value in info.terms.items()}
        log |= {
            "track/joint_rmse_rad": float(info.joint_error.mean()),
            "track/contact_match": float(info.contact_match.mean()),
            "track/nonfoot_contact": float(info.nonfoot.mean()),
            "track/forward_mps": float(info.base_velocity[:, 0].mean()),
        }
        log |= {f"termination/{cause}": float(value.mean()) for cause, value in info.terminations.items()}
        ended = terminated | time_outs
        if ended.any():
            log["episode/length_s"] = float(info.episode_steps[ended].mean() / self.env.fps)
        library = self.env.library
        if library.motions > 1:  # a generalist: each motion's share of the draws and its running joint RMSE
            sampler = self.env.sampler
            for motion_id, share, error in zip(library.motion_ids, sampler.probabilities, sampler.errors):
                log[f"sampling/{motion_id}"] = float(share)
                log[f"motion_rmse_rad/{motion_id}"] = float(error)
        for key, value in log.items():
            self.stats.setdefault(key, []).append(value)
        extras = {"time_outs": self._tensor(time_outs, torch.bool), "log": {}}
        return self.get_observations(), self._tensor(rewards), self._tensor(ended, torch.bool), extras

    def take_stats(self) -> dict[str, float]:
        """Means of the logged values since the last call."""
        stats = {key: float(np.mean(values)) for key, values in self.stats.items()}
        self.stats = {}
        return stats
