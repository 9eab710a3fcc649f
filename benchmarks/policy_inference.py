"""Per-step inference time of an exported policy on this CPU: ``policy.onnx`` under onnxruntime against
``policy.pt`` under TorchScript, one observation at a time as on a robot, side by side in one run.

Trains a 2-iteration Solo8 policy on the bundled sample (the network has the task's full size; training does not
change its cost), then times ``--calls`` single-observation calls of each, after a warm-up, on one thread.

Usage: ``python benchmarks/policy_inference.py [--calls 5000] [--robot solo8]``
"""

from __future__ import annotations

import argparse
import platform
import tempfile
import time
from pathlib import Path

import numpy as np
import onnxruntime
import torch

from robomimic_xfer.loaders.ingest import ingest
from robomimic_xfer.retarget.pipeline import retarget_many
from robomimic_xfer.run_dir import RunDir
from robomimic_xfer.sim.task import load_task
from robomimic_xfer.store import MotionStore
from robomimic_xfer.train.runner import TrainRequest, train


def tiny_run(robot: str, folder: Path) -> RunDir:
    store = MotionStore(folder / "store")
    ingest(None, store)
    raw = store.catalog(stage="raw")
    (motion,) = retarget_many(store, robot, "mask", [raw[raw["label"] == "trot forward slowly"]["motion_id"].iloc[0]])
    task = load_task()
    task = task.model_copy(update={"ppo": task.ppo.model_copy(update={"iterations": 2, "envs": 4, "steps_per_env": 8})})
    train(TrainRequest(robot, [motion.motion_id], task, folder / "run", record=False), store)
    return RunDir(folder / "run")


def time_calls(act, observations: np.ndarray) -> np.ndarray:
    for row in observations[:200]:
        act(row[None])
    times = np.empty(len(observations))
    for i, row in enumerate(observations):
        start = time.perf_counter()
        act(row[None])
        times[i] = time.perf_counter() - start
    return times * 1e6


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--calls", type=int, default=5000)
    parser.add_argument("--robot", default="solo8")
    args = parser.parse_args()
    torch.set_num_threads(1)
    with tempfile.TemporaryDirectory() as folder:
        run = tiny_run(args.robot, Path(folder))
        size = run.read_config()["observation_size"]
        options = onnxruntime.SessionOptions()
        options.intra_op_num_threads = options.inter_op_num_threads = 1
        session = onnxruntime.InferenceSession(str(run.onnx_policy_path), options, providers=["CPUExecutionProvider"])
        module = torch.jit.load(str(run.policy_path)).eval()
        observations = np.random.default_rng(0).normal(size=(args.calls, size)).astype(np.float32)

        def torchscript(obs):
            with torch.inference_mode():
                return module(torch.from_numpy(obs)).numpy()

        timings = {
            "onnxruntime (policy.onnx)": time_calls(lambda obs: session.run(["actions"], {"obs": obs})[0], observations),
            "TorchScript (policy.pt)": time_calls(torchscript, observations),
        }
    print(f"{args.robot}: observation size {size}, {args.calls} single-observation calls each, 1 thread, "
          f"{platform.processor() or platform.machine()}, onnxruntime {onnxruntime.__version__}, torch {torch.__version__}")
    print("| runtime | median (us) | p99 (us) | max (us) |")
    print("|---|---|---|---|")
    for name, values in timings.items():
        print(f"| {name} | {np.median(values):.0f} | {np.percentile(values, 99):.0f} | {values.max():.0f} |")
    onnx, script = (np.median(values) for values in timings.values())
    print(f"TorchScript / onnxruntime median: {script / onnx:.1f}x; the 50 Hz control step allows 20,000 us")


if __name__ == "__main__":
    main()
