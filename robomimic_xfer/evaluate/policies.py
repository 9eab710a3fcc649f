"""The exported policy files a run can be evaluated from (``POLICY_FORMATS``), each loaded as a numpy function.

Both files hold the same actor (``train/export.py``); evaluating either gives the same figures. Each records
``POLICY_INFO``, the robot and sizes it was exported for; a file that is not a policy, or is another run's (another
robot, or other observation and action sizes), is refused naming the file and what differs.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

import numpy as np

from ..errors import XferError
from ..run_dir import RunDir
from .recording import Policy

POLICY_INFO = "xfer.json"  # the policy's info in both files: a TorchScript extra file, an ONNX metadata key
POLICY_INFO_KEYS = ("robot", "observation_size", "action_size")


def policy_info(run: RunDir) -> dict:
    """What ``run``'s policy files record about themselves: the robot, the observation size and the action size."""
    config = run.read_config()
    missing = [key for key in POLICY_INFO_KEYS if key not in config]
    if missing:
        raise XferError(f"{run.config_path}: missing {', '.join(missing)}")
    return {key: config[key] for key in POLICY_INFO_KEYS}


def load_torchscript(path: Path) -> tuple[Policy, bytes | None]:
    import torch

    extra = {POLICY_INFO: ""}
    module = torch.jit.load(str(path), _extra_files=extra)
    module.eval()

    def act(observations: np.ndarray) -> np.ndarray:
        with torch.inference_mode():
            return module(torch.as_tensor(observations, dtype=torch.float32)).numpy().astype(np.float64)

    return act, extra[POLICY_INFO] or None


def load_onnx(path: Path) -> tuple[Policy, str | None]:
    try:
        import onnxruntime
    except ImportError:
        raise XferError("--policy onnx needs onnxruntime: pip install onnxruntime") from None
    session = onnxruntime.InferenceSession(str(path), providers=["CPUExecutionProvider"])

    def act(observations: np.ndarray) -> np.ndarray:
        return session.run(["actions"], {"obs": np.asarray(observations, dtype=np.float32)})[0].astype(np.float64)

    return act, session.get_modelmeta().custom_metadata_map.get(POLICY_INFO)


@dataclass(frozen=True)
class PolicyFormat:
    file: Callable[[RunDir], Path]
    load: Callable[[Path], tuple[Policy, str | bytes | None]]  # the policy and its POLICY_INFO JSON (None: not recorded)


POLICY_FORMATS = {
    "torchscript": PolicyFormat(lambda run: run.policy_path, load_torchscript),
    "onnx": PolicyFormat(lambda run: run.onnx_policy_path, load_onnx),
}


def load_run_policy(run: RunDir, fmt: str = "torchscript") -> Policy:
    """The run's exported policy in format ``fmt`` (a key of ``POLICY_FORMATS``), checked to be the run's own: its
    recorded robot and sizes, and one step from the run's observation size to its action size."""
    if fmt not in POLICY_FORMATS:
        raise XferError(f"--policy {fmt!r}: expected one of {', '.join(POLICY_FORMATS)}")
    path = POLICY_FORMATS[fmt].file(run)
    if not path.is_file():
        raise XferError(f"{path}: no exported policy (training exports {path.name} when it ends; resume it to finish)")
    try:
        act, recorded = POLICY_FORMATS[fmt].load(path)
    except XferError:
        raise
    except Exception as exc:  # torch and onnxruntime raise zip, protobuf and runtime errors alike for files they cannot read
        message = str(exc).splitlines()[0] if str(exc) else ""
        raise XferError(f"{path}: not a policy exported by `xfer train` ({type(exc).__name__}: {message})") from exc
    _check_fits(path, act, recorded, policy_info(run))
    return act


def _check_fits(path: Path, act: Policy, recorded: str | bytes | None, wanted: dict) -> None:
    """Refuse another run's policy: by the info it records, and (for a file exported before policies recorded it)
    by one step on the run's observation size, which must give the run's action size."""
    try:
        info = json.loads(recorded) if recorded else None
    except ValueError:  # not JSON, or not UTF-8: as if not recorded
        info = None
    if isinstance(info, dict) and info != wanted:
        raise XferError(f"{path}: exported for robot {info.get('robot')!r} ({_sizes(info)}), but this run trains robot "
                        f"{wanted['robot']!r} ({_sizes(wanted)}): the policy of another run")
    try:
        actions = act(np.zeros((1, wanted["observation_size"])))
    except Exception as exc:  # a network of another input width: torch and onnxruntime raise their own errors
        raise XferError(f"{path}: does not take the {wanted['observation_size']} observation values of this run's task: "
                        f"the policy of another robot or task") from exc
    if actions.shape != (1, wanted["action_size"]):
        raise XferError(f"{path}: maps one observation to actions of shape {tuple(actions.shape)}, but robot "
                        f"{wanted['robot']!r} has {wanted['action_size']} actions: the policy of another robot")


def _sizes(info: dict) -> str:
    return f"{info.get('observation_size')} observation values, {info.get('action_size')} actions"
