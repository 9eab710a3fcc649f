"""The exported policy: rsl-rl's deterministic actor, observation normalisation included, as TorchScript and ONNX.

The ONNX graph has one input ``obs`` (batch, observation size, float32) and one output ``actions`` (batch,
action size); the batch size is free. Both files are written atomically, and both carry ``POLICY_INFO``: the robot
and the sizes they were exported for (``evaluate/policies.py`` owns it and checks it when it loads them).
"""

from __future__ import annotations

import json
import logging
import warnings
from pathlib import Path

import torch

from ..atomic import atomic_path
from ..evaluate.policies import POLICY_INFO, policy_info
from ..run_dir import RunDir

ONNX_OPSET = 18


def export_torchscript(policy, path: Path, info: dict) -> None:
    with atomic_path(path) as temporary:
        torch.jit.script(policy.as_jit().to("cpu")).save(str(temporary), _extra_files={POLICY_INFO: json.dumps(info)})


def export_onnx(policy, path: Path, info: dict) -> None:
    import onnx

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
            graph = onnx.load(str(temporary))
            onnx.helper.set_model_props(graph, {POLICY_INFO: json.dumps(info)})
            onnx.save(graph, str(temporary))
    finally:
        exporter_log.setLevel(level)


def export_policy(policy, run: RunDir) -> Path:
    """The run's ``policy.pt`` and ``policy.onnx``; returns the TorchScript path."""
    info = policy_info(run)
    export_torchscript(policy, run.policy_path, info)
    export_onnx(policy, run.onnx_policy_path, info)
    return run.policy_path
