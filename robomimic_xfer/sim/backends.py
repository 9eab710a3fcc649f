"""The simulation backends an environment steps its copies on (``--backend`` of ``xfer train``, ``xfer eval`` and
bench suites), by name.

``mujoco`` is MuJoCo's C engine in CPU threads (``batch.BatchSim``). ``warp`` is MuJoCo Warp (``warp_batch``), every
copy on one device, the first CUDA GPU unless ``--device`` names another (``cpu`` runs Warp's CPU device: correct
but slow, what the tests use); it needs the optional extra ``gpu``. Both step the same model, PD and contact rule.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Callable

from ..errors import XferError
from ..extras import require_extra

if TYPE_CHECKING:  # the registry itself imports no simulator, so schemas can name its backends cheaply
    from ..robots.mjcf import SimModel
    from .batch import BatchSim

DEFAULT_BACKEND = "mujoco"
WARP_EXTRA = "gpu"  # pip install 'robomimic-xfer[gpu]': mujoco-warp and warp-lang


def _cpu_device(device: str | None) -> None:
    if device not in (None, "cpu"):
        raise XferError(f"device {device!r}: the mujoco backend runs on the CPU; --device is for --backend warp")


def import_warp():
    """``warp``, quiet: no start-up banner or kernel-compile lines on the toolkit's output."""
    import warp as wp

    wp.config.log_level = wp.LOG_WARNING
    return wp


def _warp_device(device: str | None) -> str:
    require_extra("backend 'warp'", ("warp",), WARP_EXTRA)
    wp = import_warp()  # quiet before mujoco_warp starts Warp
    require_extra("backend 'warp'", ("mujoco_warp",), WARP_EXTRA)
    if device is None:
        if wp.get_cuda_device_count() == 0:
            raise XferError("backend 'warp' found no CUDA device (no GPU or no NVIDIA driver here); pass --device cpu to run "
                            "MuJoCo Warp on the CPU (slow: for checking, not training), or use --backend mujoco")
        return "cuda:0"
    try:
        return str(wp.get_device(device))
    except (RuntimeError, ValueError) as exc:
        names = ", ".join(str(d) for d in wp.get_devices())
        raise XferError(f"device {device!r} is not a Warp device here; available: {names}") from exc


def _mujoco_batch(sim: SimModel, envs: int, threads: int, device: str | None) -> BatchSim:
    from .batch import BatchSim

    return BatchSim(sim, threads)


def _warp_batch(sim: SimModel, envs: int, threads: int, device: str | None) -> BatchSim:
    from .warp_batch import WarpBatchSim

    return WarpBatchSim(sim, envs, device)


@dataclass(frozen=True)
class Backend:
    name: str
    summary: str
    resolve: Callable[[str | None], str | None]  # the device asked for -> the one used; an XferError if unusable or not installed
    build: Callable[["SimModel", int, int, str | None], "BatchSim"]  # (sim, envs, threads, device) -> the batch


BACKENDS = {
    "mujoco": Backend("mujoco", "MuJoCo's C engine, the copies stepped in CPU threads", _cpu_device, _mujoco_batch),
    "warp": Backend("warp", "MuJoCo Warp, every copy on one device (default the first CUDA GPU; --device cpu for tests)",
                    _warp_device, _warp_batch),
}


@dataclass(frozen=True)
class Simulation:
    """A backend and device chosen for one command (``--backend``, ``--device``), over what a task says."""

    backend: str = DEFAULT_BACKEND
    device: str | None = None

    def applied_to(self, task):
        """``task`` (a ``TaskConfig``) simulated on this backend and device."""
        return task.model_copy(update={"backend": self.backend, "device": self.device})


def backend_help() -> str:
    """One line per backend, for CLI help."""
    return "; ".join(f"{backend.name}: {backend.summary}" for backend in BACKENDS.values())


def check_backend(name: str, device: str | None = None) -> str | None:
    """Validate a backend and device before any work starts; returns the device the backend will use (None for
    ``mujoco``). An ``XferError`` names what is wrong: an unknown backend, a missing extra, no CUDA device."""
    backend = BACKENDS.get(name)
    if backend is None:
        raise XferError(f"unknown backend {name!r}; expected one of {', '.join(BACKENDS)}")
    return backend.resolve(device)


def make_batch(sim: SimModel, envs: int, threads: int, backend: str = DEFAULT_BACKEND, device: str | None = None) -> BatchSim:
    """The batched simulation of ``envs`` copies of ``sim`` on ``backend``."""
    return BACKENDS[backend].build(sim, envs, threads, check_backend(backend, device))
