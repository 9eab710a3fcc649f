"""The imitation environment (a fleet of one robot or several) as an rsl-rl-lib ``VecEnv`` (torch tensors,
TensorDict observations), and the per-step training statistics ``metrics.jsonl`` logs."""

from __future__ import annotations

import numpy as np
import torch
from rsl_rl.env import VecEnv
from tensordict import TensorDict

from ..sim.env import StepInfo
from ..sim.fleet import FleetEnv


class RslImitationEnv(VecEnv):
    """Observation groups: ``policy`` (proprioception, eq. 3) and ``privileged`` (what only the critic sees), as
    tensors on ``device`` (where PPO runs)."""

    def __init__(self, env: FleetEnv, cfg: dict, device: str = "cpu"):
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
        rewards, terminated, time_outs, infos = self.env.step(actions.detach().cpu().numpy().astype(np.float64))
        self.episode_length_buf = self._tensor(self.env.index, torch.long)
        for key, value in self._log(infos, terminated | time_outs).items():
            self.stats.setdefault(key, []).append(value)
        extras = {"time_outs": self._tensor(time_outs, torch.bool), "log": {}}
        return self.get_observations(), self._tensor(rewards), self._tensor(terminated | time_outs, torch.bool), extras

    def _log(self, infos: list[StepInfo], ended: np.ndarray) -> dict[str, float]:
        """One step's statistics over every copy; with several robots, each robot's copies and tracking too; with several
        motions of a robot, each motion's share of that robot's draws and its running joint RMSE."""
        def joined(field) -> np.ndarray:
            return np.concatenate([field(info) for info in infos])

        log = {f"reward/{name}": float(joined(lambda info: info.terms[name]).mean()) for name in infos[0].terms}
        log |= {
            "track/joint_rmse_rad": float(joined(lambda info: info.joint_error).mean()),
            "track/contact_match": float(joined(lambda info: info.contact_match).mean()),
            "track/nonfoot_contact": float(joined(lambda info: info.nonfoot).mean()),
            "track/forward_mps": float(joined(lambda info: info.base_velocity[:, 0]).mean()),
        }
        log |= {f"termination/{cause}": float(joined(lambda info: info.terminations[cause]).mean()) for cause in infos[0].terminations}
        if ended.any():
            log["episode/length_s"] = float(joined(lambda info: info.episode_steps)[ended].mean() / self.env.fps)
        for robot, member, info in zip(self.env.robots, self.env.members, infos):
            if len(infos) > 1:
                log[f"copies/{robot}"] = float(member.num_envs)
                log[f"robot_rmse_rad/{robot}"] = float(info.joint_error.mean())
                log[f"robot_contact_match/{robot}"] = float(info.contact_match.mean())
            if member.library.motions > 1:
                for motion_id, share, error in zip(member.library.motion_ids, member.sampler.probabilities, member.sampler.errors):
                    log[f"sampling/{motion_id}"] = float(share)
                    log[f"motion_rmse_rad/{motion_id}"] = float(error)
        return log

    def take_stats(self) -> dict[str, float]:
        """Means of the logged values since the last call."""
        stats = {key: float(np.mean(values)) for key, values in self.stats.items()}
        self.stats = {}
        return stats
