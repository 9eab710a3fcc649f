"""MuJoCo's warnings (an unstable simulation, a full contact buffer) go to the toolkit's cache folder and to Python's
``warnings``, not to a ``MUJOCO_LOG.TXT`` in whatever folder the command ran in."""

from __future__ import annotations

import time
import warnings
from pathlib import Path

from ..paths import cache_dir

LOG_NAME = "mujoco.log"
_installed = False


def log_path() -> Path:
    return cache_dir() / LOG_NAME


def _on_warning(message: str) -> None:
    path = log_path()
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        with path.open("a") as handle:
            handle.write(f"{time.strftime('%Y-%m-%d %H:%M:%S')} WARNING: {message}\n")
    except OSError:
        pass  # a log that cannot be written must not stop a simulation
    warnings.warn(f"MuJoCo: {message} (logged to {path})", RuntimeWarning, stacklevel=2)


def route_mujoco_warnings() -> None:
    """Install the handler once per process (every simulation model goes through ``load_sim_model``)."""
    global _installed
    if not _installed:
        import mujoco

        mujoco.set_mju_user_warning(_on_warning)
        _installed = True
