"""Evaluation results as rich tables for the terminal."""

from __future__ import annotations

from rich.table import Table

from .metrics import METRIC_BY_KEY, METRICS


def format_metric(key: str, value) -> str:
    """A metric's value as the tables print it: percentages for fractions, the metric's decimals, - for None."""
    if value is None:
        return "-"
    metric = METRIC_BY_KEY.get(key)
    if metric is None:
        return f"{value:.3f}"
    if metric.percent:
        return f"{100 * value:.{metric.digits}f}"
    return f"{value:.{metric.digits}f}"


def metrics_table(result: dict) -> Table:
    """One evaluation: every metric with its unit."""
    subject = result["run_dir"] or "open-loop baseline"
    table = Table(title=f"{result['robot']} on {result['motion_id']}: {subject}, {len(result['protocol']['seeds']) * len(result['protocol']['gain_scales'])} rollouts")
    for column in ("metric", "value", "unit"):
        table.add_column(column)
    for metric in METRICS:
        table.add_row(metric.key, format_metric(metric.key, result["metrics"].get(metric.key)), metric.unit)
    if result.get("training"):
        training = result["training"]
        table.add_row("training time", f"{training['wall_s'] / 60:.1f}", "min")
        table.add_row("training steps", f"{training['env_steps']:,}", "policy steps")
    return table


def open_loop_warning(result: dict) -> str | None:
    """A line saying on which tracking metrics a trained result is worse than its open-loop baseline, or None."""
    worse = result.get("worse_than_open_loop")
    if not worse:
        return None
    baseline = result["open_loop"]
    parts = [f"{METRIC_BY_KEY[key].label} {format_metric(key, result['metrics'][key])} against {format_metric(key, baseline[key])}"
             for key in worse]
    return "tracks worse than open loop on the same reference: " + ", ".join(parts)
