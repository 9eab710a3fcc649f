"""The actor's initial output: how far from the reference a fresh residual policy starts (``ppo.output_init_scale``)."""

from __future__ import annotations

import torch


def scale_actor_output(actor, scale: float) -> None:
    """Multiply the weights of the actor's last layer by ``scale`` and zero its bias, unless ``scale`` is 1 (rsl-rl's
    own initialisation, kept as it is). At 0.01 a fresh policy's corrections start about a hundred times smaller, so
    training starts from the open-loop playback of the reference instead of random offsets of about 0.08 rad RMS."""
    if scale == 1.0:
        return
    last = actor.mlp[-1]
    if not isinstance(last, torch.nn.Linear):
        raise TypeError(f"the actor's last layer is a {type(last).__name__}, not the Linear its mean comes from")
    with torch.no_grad():
        last.weight.mul_(scale)
        last.bias.zero_()
