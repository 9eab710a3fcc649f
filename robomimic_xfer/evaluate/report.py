"""Evaluation results as rich tables for the terminal."""

from __future__ import annotations

from rich.table import Table

from .metrics import METRIC_BY_KEY, METRICS, Metric
from .result import EvalResult


def format_metric(key: str, value) -> str:
    """A metric's value as the tables print it: percentages for fractions, the metric's decimals, - for None."""
    return format_value(METRIC_BY_KEY.get(key), value)


def format_value(metric: Metric | None, value) -> str:
    """``value`` formatted as ``metric`` says (3 decimals without one), - for None."""
    if value is None:
        return "-"
    if metric is None:
        return f"{value:.3f}"
    if metric.percent:
        return f"{100 * value:.{metric.digits}f}"
    return f"{value:.{metric.digits}f}"


def metrics_table(result: EvalResult) -> Table:
    """One evaluation: every metric with its unit."""
    subject = result.run_dir or "open-loop baseline"
    table = Table(title=f"{result.robot} on {result.motion_id}: {subject}, {result.rollouts} rollouts")
    for column in ("metric", "value", "unit"):
        table.add_column(column)
    for metric in METRICS:
        table.add_row(metric.key, format_metric(metric.key, result.metrics.get(metric.key)), metric.unit)
    if result.training is not None:
        table.add_row("training time", f"{result.training.wall_s / 60:.1f}", "min")
        table.add_row("training steps", f"{result.training.env_steps:,}", "policy steps")
        trained = result.training.motion_ids
        if trained and trained != [result.motion_id]:
            seen = "among them" if result.motion_id in trained else "not among them"
            table.add_row("trained on", f"{len(trained)}", f"motions, this one {seen}")
    return table


def open_loop_warning(result: EvalResult) -> str | None:
    """A line saying on which tracking metrics a trained result is worse than its open-loop baseline, or None."""
    if not result.worse_than_open_loop:
        return None
    parts = [f"{METRIC_BY_KEY[key].label} {format_metric(key, result.metrics[key])} against {format_metric(key, result.open_loop[key])}"
             for key in result.worse_than_open_loop]
    return "tracks worse than open loop on the same reference: " + ", ".join(parts)


def robustness_table(result: EvalResult) -> Table:
    """The robustness sweep: per factor value, falls, non-foot contact, contact match and joint RMSE."""
    robustness = result.robustness
    table = Table(title=f"robustness score {100 * robustness.score:.1f} %: the share of {robustness.rollouts} sweep rollouts with no fall and no non-foot contact")
    for column in ("factor", "value", "falls", "non-foot (%)", "contact match (%)", "joint RMSE (rad)"):
        table.add_column(column)
    for name, points in robustness.factors.items():
        for point in points:
            table.add_row(name, f"{point.value:g}", str(point.falls), format_metric("nonfoot_contact_fraction", point.nonfoot_contact_fraction),
                          format_metric("contact_match", point.contact_match), format_metric("joint_rmse_rad", point.joint_rmse_rad))
    return table
