"""``ppo.output_init_scale``: a fresh actor's last layer scaled (its bias zeroed) so training starts at the reference."""

from __future__ import annotations

import pytest
import torch
from rsl_rl.models import MLPModel
from tensordict import TensorDict

from robomimic_xfer.sim.task import with_overrides
from robomimic_xfer.train.actor_init import scale_actor_output
from robomimic_xfer.train.runner import TrainRequest, train
from tests.conftest import tiny_task


def _actor() -> MLPModel:
    torch.manual_seed(0)
    obs = TensorDict({"policy": torch.zeros(1, 10)}, batch_size=[1])
    return MLPModel(obs, {"actor": ["policy"]}, "actor", 4, hidden_dims=[16, 16],
                    distribution_cfg={"class_name": "GaussianDistribution", "init_std": 0.25})


def test_a_scale_of_one_keeps_rsl_rl_initialisation_and_a_smaller_one_shrinks_the_mean():
    kept, scaled = _actor(), _actor()
    before = {name: value.clone() for name, value in kept.state_dict().items()}
    scale_actor_output(kept, 1.0)
    assert all(torch.equal(value, before[name]) for name, value in kept.state_dict().items())
    scale_actor_output(scaled, 0.01)
    last = scaled.mlp[-1]
    assert torch.allclose(last.weight, 0.01 * before["mlp.4.weight"]) and not last.bias.any()
    assert torch.equal(scaled.mlp[0].weight, before["mlp.0.weight"])  # the hidden layers as rsl-rl made them
    obs = TensorDict({"policy": torch.randn(64, 10)}, batch_size=[64])
    assert scaled(obs).abs().max() < 0.02 * kept(obs).abs().max()


def _last_layer(run) -> torch.Tensor:
    actor = torch.load(run / "checkpoints" / "model_0.pt", weights_only=True)["actor_state_dict"]
    return actor[max((key for key in actor if key.startswith("mlp.") and key.endswith(".weight")), key=lambda key: int(key.split(".")[1]))]


@pytest.mark.parametrize("scale", [0.0, 1.0])
def test_training_starts_from_the_scaled_actor(solo8_motion, tmp_path, scale):
    store, motion_id = solo8_motion
    task = with_overrides(tiny_task(), {"ppo.iterations": 1, "ppo.learning_rate": 1e-9, "ppo.output_init_scale": scale})
    train(TrainRequest("solo8", [motion_id], task, tmp_path / "run"), store)
    largest = _last_layer(tmp_path / "run").abs().max()
    assert largest < 1e-3 if scale == 0.0 else largest > 1e-2  # one update at a negligible learning rate moves nothing
