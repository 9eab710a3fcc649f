"""The exported policy files a run can be evaluated from (``POLICY_FORMATS``), each loaded as a numpy function.

Both files hold the same actor (``train/export.py``); evaluating either gives the same figures.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Callable

import numpy as np

from ..errors import XferError
from ..run_dir import RunDir
from .recording import Policy


def load_torchscript(path: Path) -> Policy:
    import torch

    module = torch.jit.load(str(path))
    module.eval()

    def act(observations: np.ndarray) -> np.ndarray:
        with torch.inference_mode():
            return module(torch.as_tensor(observations, dtype=torch.float32)).numpy().astype(np.float64)

    return act


def load_onnx(path: Path) -> Policy:
    try:
        import onnxruntime
    except ImportError:
        raise XferError("--policy onnx needs onnxruntime: pip install onnxruntime") from None
    session = onnxruntime.InferenceSession(str(path), providers=["CPUExecutionProvider"])

    def act(observations: np.ndarray) -> np.ndarray:
        return session.run(["actions"], {"obs": np.asarray(observations, dtype=np.float32)})[0].astype(np.float64)

    return act


@dataclass(frozen=True)
class PolicyFormat:
    file: Callable[[RunDir], Path]
    load: Callable[[Path], Policy]


POLICY_FORMATS = {
    "torchscript": PolicyFormat(lambda run: run.policy_path, load_torchscript),
    "onnx": PolicyFormat(lambda run: run.onnx_policy_path, load_onnx),
}


def load_run_policy(run: RunDir, fmt: str = "torchscript") -> Policy:
    """The run's exported policy in format ``fmt`` (a key of ``POLICY_FORMATS``)."""
    if fmt not in POLICY_FORMATS:
        raise XferError(f"--policy {fmt!r}: expected one of {', '.join(POLICY_FORMATS)}")
    path = POLICY_FORMATS[fmt].file(run)
    if not path.is_file():
        raise XferError(f"{path}: no exported policy (training exports {path.name} when it ends; resume it to finish)")
    return POLICY_FORMATS[fmt].load(path)
