"""The exported policy: rsl-rl's deterministic actor, observation normalisation included, as TorchScript and ONNX.

The ONNX graph has one input ``obs`` (batch, observation size, float32) and one output ``actions`` (batch,
action size); the batch size is free. Both files are written atomically.
"""

from __future__ import annotations

import logging
import warnings
from pathlib import Path

import torch

from ..atomic import atomic_path
from ..run_dir import RunDir

ONNX_OPSET = 18


def export_torchscript(policy, path: Path) -> None:
    with atomic_path(path) as temporary:
        torch.jit.script(policy.as_jit().to("cpu")).save(str(temporary))


def export_onnx(policy, path: Path) -> None:
    model = policy.as_onnx().to("cpu").eval()
    example = torch.zeros(2, model.input_size)
    exporter_log = logging.getLogger("torch.onnx")
    level = exporter_log.level
    exporter_log.setLevel(logging.ERROR)  # the exporter logs every operator library it does not find
    try:
        with atomic_path(path) as temporary, warnings.catch_warnings():
            warnings.simplefilter("ignore")
            torch.onnx.export(model, (example,), str(temporary), dynamo=True, opset_version=ONNX_OPSET, verbose=False,
                              input_names=["obs"], output_names=["actions"], external_data=False,
                              dynamic_shapes=({0: torch.export.Dim("batch")},))
    finally:
        exporter_log.setLevel(level)


def export_policy(policy, run: RunDir) -> Path:
    """The run's ``policy.pt`` and ``policy.onnx``; returns the TorchScript path."""
    export_torchscript(policy, run.policy_path)
    export_onnx(policy, run.onnx_policy_path)
    return run.policy_path
