"""Time series in a recording: joint angles, reward terms, tracking, training curves and the metrics document."""

from __future__ import annotations

import numpy as np

from .robot import time_column

TRAINING_TIMELINE = "iteration"


def log_series(rec, path: str, times: np.ndarray, values: np.ndarray) -> None:
    import rerun as rr

    rec.send_columns(path, indexes=[time_column(times)], columns=rr.Scalars.columns(scalars=np.asarray(values, dtype=np.float64)))


def log_joint_curves(rec, times: np.ndarray, joints: list[str], series: dict[str, np.ndarray]) -> None:
    """``/curves/joints/<leg>/<joint>/<name>`` for each named (frames, dof) array, e.g. reference and simulated."""
    for index, joint in enumerate(joints):
        leg = joint.split("_")[0]
        for name, values in series.items():
            log_series(rec, f"curves/joints/{leg}/{joint}/{name}", times, values[:, index])


def log_training_line(rec, line: dict) -> None:
    """One ``metrics.jsonl`` line of ``xfer train`` as scalars ``/training/<key>`` at its iteration."""
    import rerun as rr

    rec.set_time(TRAINING_TIMELINE, sequence=int(line["iteration"]))
    for key, value in line.items():
        if key != "iteration" and isinstance(value, (int, float)) and np.isfinite(value):
            rec.log(f"training/{key}", rr.Scalars(float(value)))


def log_metrics_document(rec, title: str, metrics_by_lane: dict[str, dict]) -> None:
    """The evaluation metrics as a static Markdown table at ``/metrics``: a column per lane (method)."""
    import rerun as rr

    from ..evaluate.metrics import METRICS
    from ..evaluate.report import format_metric

    lanes = list(metrics_by_lane)
    rows = [f"| {metric.key} | " + " | ".join(format_metric(metric.key, metrics_by_lane[lane].get(metric.key)) for lane in lanes)
            + f" | {metric.unit} |" for metric in METRICS]
    header = "| metric | " + " | ".join(lanes) + " | unit |"
    text = "\n".join([f"# {title}", "", header, "|" + "---|" * (len(lanes) + 2), *rows])
    rec.log("metrics", rr.TextDocument(text, media_type="text/markdown"), static=True)
