"""Leaderboard tables: the JSON document of a suite's results, the Markdown rendered from it alone (so
``--check`` can tell a stale table), and the check itself."""

from __future__ import annotations

import json
from dataclasses import dataclass, replace
from typing import Callable

import numpy as np

from .. import __version__
from ..evaluate.metrics import METRIC_BY_KEY, Metric
from ..evaluate.report import format_value
from ..evaluate.result import EvalResult
from ..robots.mjcf import MODEL_PHYSICS_HZ
from ..retarget.quality import MISMATCH_FLAGS
from ..atomic import write_text_atomic
from .suite import BUDGET_PER, TRAIN_ON, LoadedSuite, cells

VERSIONED = ("robomimic-xfer", "mujoco", "torch", "rsl-rl-lib", "numpy", "pin", "example-robot-data-loaders")  # what moves the numbers


def installed_versions() -> dict[str, str]:
    """The installed version of each package in ``VERSIONED`` ("missing" when it is not installed)."""
    from importlib.metadata import PackageNotFoundError, version

    found = {}
    for name in VERSIONED:
        try:
            found[name] = version(name)
        except PackageNotFoundError:
            found[name] = "missing"
    return found


def version_differences(document: dict) -> list[str]:
    """Each package whose installed version differs from the one the tables were written with."""
    made_with = document.get("versions") or {}
    installed = installed_versions()
    return [f"{name}: tables made with {made_with.get(name, 'an unrecorded version')}, installed {installed[name]}"
            for name in VERSIONED if made_with.get(name) != installed[name]]


COLUMNS = (
    "nonfoot_contact_fraction", "nonfoot_contact_events", "contact_match", "joint_rmse_rad", "orientation_error_rad",
    "base_lin_vel_error_mps", "foot_slide_mps", "falls", "completed_fraction", "torque_rms_nm", "cost_of_transport",
    "pca_distance", "dtw_joint_rad", "forward_mps",
)
ROBUSTNESS_SCORE = Metric("robustness_score", "robust.", "%", "higher", 1, percent=True)  # result.robustness.score
SIM2SIM_COLUMNS = ("contact_match", "nonfoot_contact_fraction", "joint_rmse_rad", "falls")  # per other engine
SUMMARY_COLUMNS = ("contact_match", "joint_rmse_rad", "dtw_joint_rad", "nonfoot_contact_fraction", "falls", "forward_mps")


@dataclass(frozen=True)
class Column:
    key: str
    metric: Metric  # label, unit, direction and decimals
    value: Callable[[dict], float | int | None]  # a cell entry's value


def table_columns(entries: list[dict]) -> list[Column]:
    """The metrics of ``COLUMNS``; the robustness score when the cells have one; each other engine's
    ``SIM2SIM_COLUMNS`` when the cells were also played there."""
    columns = [Column(key, METRIC_BY_KEY[key], lambda entry, key=key: entry["metrics"][key]) for key in COLUMNS]
    if any(entry.get("robustness_score") is not None for entry in entries):
        columns.append(Column(ROBUSTNESS_SCORE.key, ROBUSTNESS_SCORE, lambda entry: entry.get("robustness_score")))
    for engine in dict.fromkeys(name for entry in entries for name in entry.get("sim2sim") or {}):
        for key in SIM2SIM_COLUMNS:
            metric = METRIC_BY_KEY[key]
            columns.append(Column(f"{engine}:{key}", replace(metric, label=f"{engine} {metric.label}"),
                                  lambda entry, engine=engine, key=key: (entry.get("sim2sim") or {}).get(engine, {}).get(key)))
    return columns


def leaderboard_document(loaded: LoadedSuite, results: list[EvalResult]) -> dict:
    """The suite's results in grid order: per cell what ran, its metrics and its training record."""
    by_key = {result.cell.key: result for result in results}
    order = [cell.key for cell in cells(loaded.suite)]
    missing = [key for key in order if key not in by_key]
    if missing:
        raise ValueError(f"no result for cells {', '.join(missing)}")
    first = by_key[order[0]]
    return {
        "suite": loaded.name,
        "description": loaded.suite.description,
        "suite_digest": loaded.digest,
        "toolkit_version": __version__,
        "budget": loaded.suite.budget.model_dump(),
        "protocol": first.protocol.model_dump(exclude={"threads"}),
        "versions": installed_versions(),
        "cells": [_cell_entry(by_key[key]) for key in order],
    }


def _cell_entry(result: EvalResult) -> dict:
    cell = result.cell
    return {
        "key": cell.key, "robot": result.robot, "motion": cell.motion, "motion_id": result.motion_id,
        "method": cell.method["name"], "retarget": cell.method["retarget"], "policy": cell.method["policy"],
        "pca": cell.method["pca"], "train_on": cell.method.get("train_on", "motion"),
        "budget_per": cell.method.get("budget_per", "run"), "seed": cell.seed, "metrics": result.metrics,
        **{key: cell.method[key] for key in ("init_from", "budget") if cell.method.get(key) is not None},
        "training": None if result.training is None else result.training.model_dump(), "replay": result.replay,
        "worse_than_open_loop": result.worse_than_open_loop, "physics_hz": result.physics_hz,
        **({} if result.robustness is None else {"robustness_score": result.robustness.score, "robustness": result.robustness.model_dump()}),
        **({} if result.sim2sim is None else {"sim2sim": result.sim2sim}),
    }


def render_markdown(document: dict) -> str:
    """Per robot: a table over all motions (when there are several), then one per motion; rows are methods
    (means over seeds), columns metrics, the best value of each column in bold."""
    protocol = document["protocol"]
    budget = document["budget"]
    lines = [
        f"# Leaderboard: {document['suite']}",
        "",
        document["description"].strip(),
        "",
        f"Generated by `xfer bench {document['suite']}` (robomimic-xfer {document['toolkit_version']}) from "
        f"`{document['suite']}.json`; do not edit by hand, `xfer bench {document['suite']} --check` fails when this file is stale.",
        f"Training budget per trained cell: {_budget_text(budget)}. "
        f"Evaluation: {len(protocol['seeds']) * len(protocol['gain_scales'])} rollout(s) per cell (seeds {protocol['seeds']} x PD gain "
        f"scales {protocol['gain_scales']}, starting joints perturbed by {protocol['joint_noise_rad']} rad), terminations off. "
        "Metrics are defined in docs/metrics.md; the best value of each column is in bold.",
    ]
    lines += _physics_note(document["cells"])
    lines += _robustness_notes(protocol, document["cells"])
    lines += _training_scope_notes(document["cells"])
    machines = sorted({_machine(entry["training"]) for entry in document["cells"] if entry["training"]})
    if machines:
        lines.append(f"Trained on: {'; '.join(machines)}.")
    if document.get("versions"):
        lines.append("Written with " + ", ".join(f"{name} {number}" for name, number in document["versions"].items()) + ".")
    robots = list(dict.fromkeys(entry["robot"] for entry in document["cells"]))
    if len(robots) > 1:
        lines += ["", "## Summary", "", "Per robot and method: the mean over its motions (and seeds) of the main columns, and the "
                  "motion it matches the reference's contacts worst on.", "", *_summary(document["cells"], robots)]
    for robot in robots:
        entries = [entry for entry in document["cells"] if entry["robot"] == robot]
        motions = list(dict.fromkeys(entry["motion"] for entry in entries))
        lines += ["", f"## {robot}"]
        if len(motions) > 1:
            lines += ["", f"Mean over the {len(motions)} motions.", "", *_table(entries)]
        for motion in motions:
            chosen = [entry for entry in entries if entry["motion"] == motion]
            reference = chosen[0]["metrics"]["reference_forward_mps"]
            ids = ", ".join(f"`{motion_id}`" for motion_id in dict.fromkeys(entry["motion_id"] for entry in chosen))
            replay = chosen[0].get("replay") or {}
            lines += ["", f"### {motion}", "", f"Reference forward speed {reference:.3f} m/s; references {ids}.{_replay_note(replay)}",
                      "", *_table(chosen, replay.get("scaled_forward_mps"))]
    return "\n".join(lines) + "\n"


def _summary(entries: list[dict], robots: list[str]) -> list[str]:
    """One row per robot and method: ``SUMMARY_COLUMNS`` averaged over the motions, and the worst motion by contact match."""
    columns = [Column(key, METRIC_BY_KEY[key], lambda entry, key=key: entry["metrics"][key]) for key in SUMMARY_COLUMNS]
    match = METRIC_BY_KEY["contact_match"]
    lines = ["| robot | method | " + " | ".join(_header(column.metric) for column in columns) + f" | worst motion ({match.label}) |",
             "|" + "---|" * (len(columns) + 3)]
    for robot in robots:
        ran = [entry for entry in entries if entry["robot"] == robot]
        for method in dict.fromkeys(entry["method"] for entry in ran):
            chosen = [entry for entry in ran if entry["method"] == method]
            row = _mean_row(chosen, columns)
            per_motion = {motion: np.mean([e["metrics"]["contact_match"] for e in chosen if e["motion"] == motion])
                          for motion in dict.fromkeys(entry["motion"] for entry in chosen)}
            worst = min(per_motion, key=per_motion.get)
            lines.append(f"| {robot} | {method} | " + " | ".join(format_value(column.metric, row[column.key]) for column in columns)
                         + f" | {worst} ({format_value(match, per_motion[worst])}) |")
    return lines


def _budget_text(budget: dict) -> str:
    """A ``Budget`` (dumped) in words: its limits, whichever comes first, and its copies."""
    limits = [part for part in (f"{budget['minutes']:g} min" if budget["minutes"] else "",
                                f"{budget['iterations']} iterations" if budget["iterations"] else "") if part]
    return (" or ".join(limits) + (", whichever comes first" if len(limits) > 1 else "")
            + (f", {budget['envs']} copies" if budget["envs"] else ""))


def _budget_phrase(entry: dict) -> str:
    """What each run of a cell's method trains on: the suite's budget as ``budget_per`` shares it, or the method's own."""
    per = entry.get("budget_per", "run")
    if not entry.get("budget"):
        return BUDGET_PER[per]
    return f"its own budget, {_budget_text(entry['budget'])}" + ("" if per == "run" else f", per {per} it trains on")


def _training_scope_notes(entries: list[dict]) -> list[str]:
    """One line per method whose policies train on more than the motion they are evaluated on (``TRAIN_ON``), one
    per method whose runs fine-tune another's (``init_from``), and one per other method with a budget of its own."""
    methods = {entry["method"]: entry for entry in entries}
    notes = [f"Rows `{method}`: {TRAIN_ON[entry.get('train_on', 'motion')]}, on {_budget_phrase(entry)}."
             for method, entry in methods.items() if entry.get("train_on", "motion") != "motion"]
    notes += [f"Rows `{method}`: each run starts from the weights of `{entry['init_from']}`'s policy for the same robot, motion "
              f"and seed (fine-tuned; a fresh optimiser at the source's learning rate){', for ' + _budget_text(entry['budget']) if entry.get('budget') else ''}."
              for method, entry in methods.items() if entry.get("init_from")]
    notes += [f"Rows `{method}`: trained on {_budget_phrase(entry)}." for method, entry in methods.items()
              if entry.get("budget") and not entry.get("init_from") and entry.get("train_on", "motion") == "motion"]
    return notes


def _physics_note(entries: list[dict]) -> list[str]:
    """The physics rates the trained cells trained at (``control.physics_hz``) and the one every cell is evaluated at."""
    def rates(values) -> str:  # cells written before the key trained and were evaluated at the models' 1 kHz
        return " / ".join(f"{value:g}" for value in sorted(set(values)))

    trained = [entry["training"].get("physics_hz", MODEL_PHYSICS_HZ) for entry in entries if entry["training"]]
    evaluated = rates(entry.get("physics_hz", MODEL_PHYSICS_HZ) for entry in entries)
    return [f"Physics: {f'trained at {rates(trained)} Hz (`control.physics_hz`), ' if trained else ''}evaluated at {evaluated} Hz."]


def _robustness_notes(protocol: dict, entries: list[dict]) -> list[str]:
    """What the robustness and other-engine columns are, when the cells have them."""
    notes = []
    if protocol.get("sweep"):
        sweep = "; ".join(f"{name} {', '.join(f'{value:g}' for value in values)}" for name, values in protocol["sweep"].items())
        notes.append(f"Robustness (`robust.`): the share of sweep rollouts with no fall and no non-foot contact, each factor "
                     f"alone at each value ({sweep}) x seeds {protocol['seeds']}, gain scale 1 (docs/metrics.md).")
    engines = list(dict.fromkeys(name for entry in entries for name in entry.get("sim2sim") or {}))
    if engines:
        notes.append(f"Sim-to-sim ({', '.join(f'`{name} ...`' for name in engines)} columns): the same policy, reference and PD played "
                     f"open in {', '.join(engines)} from the same URDF, under the protocol's nominal rollouts (docs/metrics.md).")
    return notes


def _replay_note(replay: dict | None) -> str:
    """The source replay's fidelity (simulated against recorded forward velocity and, where recorded, the gyro's
    rates), and its flags when it fails."""
    if not replay or "forward_correlation" not in replay:
        return ""
    note = (f" Source replay: forward velocity {replay['simulated_forward_mps']:+.3f} m/s simulated against "
            f"{replay['recorded_forward_mps']:+.3f} recorded, correlation {replay['forward_correlation']:.2f}.")
    if "roll_rate_correlation" in replay:
        note += (f" Roll, pitch and yaw rates against the recorded gyro: correlation {replay['roll_rate_correlation']:.2f}, "
                 f"{replay['pitch_rate_correlation']:.2f}, {replay['yaw_rate_correlation']:.2f}.")
    elif "pitch_rate_correlation" in replay:  # a result written before roll and yaw were compared
        note += f" Pitch rate against the recorded gyro: correlation {replay['pitch_rate_correlation']:.2f}."
    if replay.get("assisted"):
        note += (f" The replay fell open loop and was assisted (a base torque damping its rates toward the recorded gyro, "
                 f"RMS {replay['assist_torque_ratio']:.2f} of the robot's weight x standing height): its gyro correlations "
                 f"are partly the assist's doing, its velocity and contacts the gait's.")
    if "scaled_forward_mps" in replay:
        note += f" Scaled by leg length to this robot, the recorded speed is {replay['scaled_forward_mps']:+.3f} m/s."
    mismatches = [flag for flag in replay.get("flags", []) if flag in MISMATCH_FLAGS]
    if mismatches:
        note += f" **Flagged: the replay does not follow its record ({', '.join(mismatches)}), so its reference is less trustworthy.**"
    return note


def _machine(training: dict) -> str:
    machine = training["machine"]
    return f"{machine.get('platform', '?')} ({machine.get('processor', '?')}), {machine.get('threads', '?')} thread(s) per cell"


def _table(entries: list[dict], scaled_speed: float | None = None) -> list[str]:
    """The rows of ``entries``' methods; with ``scaled_speed`` (one motion's leg-length-scaled recorded speed) the
    rows whose forward speed is off it by more than ``SPEED_TOLERANCE`` are marked."""
    methods = list(dict.fromkeys(entry["method"] for entry in entries))
    columns = table_columns(entries)
    rows = {method: _mean_row([entry for entry in entries if entry["method"] == method], columns) for method in methods}
    headers = ["method", *(_header(column.metric) for column in columns), "train (min)", "policy steps"]
    cells_text = {method: [format_value(column.metric, rows[method][column.key]) for column in columns] for method in methods}
    for index, column in enumerate(columns):
        better = column.metric.better
        values = {method: float(cells_text[method][index]) for method in methods if cells_text[method][index] != "-"}
        if better is None or len(values) < 2:
            continue
        best = min(values.values()) if better == "lower" else max(values.values())
        for method, value in values.items():
            if value == best:
                cells_text[method][index] = f"**{cells_text[method][index]}**"
    lines = ["| " + " | ".join(headers) + " |", "|" + "---|" * len(headers)]
    flagged = {method: _worse_motions([entry for entry in entries if entry["method"] == method]) for method in methods}
    off_speed = {method: _off_speed(rows[method]["forward_mps"], scaled_speed) for method in methods}
    for method in methods:
        training = rows[method]["_training"]
        extra = ["-", "-"] if training is None else [f"{training[0] / 60:.1f}", f"{training[1]:,.0f}"]
        label = " ".join([method] + [WORSE_MARK] * bool(flagged[method]) + [SPEED_MARK] * off_speed[method])
        lines.append("| " + " | ".join([label, *cells_text[method], *extra]) + " |")
    notes = [f"{WORSE_MARK} {method} tracks worse than open loop on the same reference: {'; '.join(flagged[method])}."
             for method in methods if flagged[method]]
    notes += [f"{SPEED_MARK} {method} moves at {rows[method]['forward_mps']:+.3f} m/s, more than {SPEED_TOLERANCE:.0%} off the "
              f"leg-length-scaled recorded speed ({scaled_speed:+.3f} m/s)."
              for method in methods if off_speed[method]]
    return lines + (["", *notes] if notes else [])


WORSE_MARK = "†"  # marks a trained row that tracks worse than the open-loop playback of its reference
SPEED_MARK = "‡"  # marks a row whose forward speed is off the leg-length-scaled recorded speed
SPEED_TOLERANCE = 0.3  # relative: the faithful-transfer goal (docs/leaderboards.md)


def _off_speed(speed: float | None, scaled_speed: float | None) -> bool:
    if speed is None or not scaled_speed:
        return False
    return abs(speed - scaled_speed) > SPEED_TOLERANCE * abs(scaled_speed)


def _worse_motions(entries: list[dict]) -> list[str]:
    """For trained entries: each motion (and seed) whose evaluation tracked worse than its open-loop baseline,
    with the metrics it was worse on."""
    found = []
    for entry in entries:
        if entry.get("worse_than_open_loop"):
            seed = f", seed {entry['seed']}" if entry["seed"] is not None else ""
            found.append(f"{entry['motion']}{seed}: {', '.join(METRIC_BY_KEY[key].label for key in entry['worse_than_open_loop'])}")
    return found


def _header(metric: Metric) -> str:
    return f"{metric.label} ({metric.unit})" if metric.unit else metric.label


def _mean_row(entries: list[dict], columns: list[Column]) -> dict:
    """Means over the entries (seeds, motions) of every column; None when any entry has None."""
    row = {}
    for column in columns:
        values = [column.value(entry) for entry in entries]
        row[column.key] = None if any(value is None for value in values) else float(np.mean(values))
    trained = [entry["training"] for entry in entries if entry["training"]]
    row["_training"] = None if not trained else (np.mean([t["wall_s"] for t in trained]), np.mean([t["env_steps"] for t in trained]))
    return row


def write_tables(loaded: LoadedSuite, document: dict) -> None:
    write_text_atomic(json.dumps(document, indent=2, allow_nan=False) + "\n", loaded.json_path)
    write_text_atomic(render_markdown(document), loaded.markdown_path)


def check_tables(loaded: LoadedSuite) -> list[str]:
    """What is stale: the JSON against the suite YAML, the Markdown against the JSON; empty when all is current."""
    try:
        document = json.loads(loaded.json_path.read_text())
    except FileNotFoundError:
        return [f"{loaded.json_path}: missing; run `xfer bench {loaded.name}`"]
    except json.JSONDecodeError as exc:
        return [f"{loaded.json_path}: not valid JSON ({exc})"]
    problems = []
    if document.get("suite_digest") != loaded.digest:
        problems.append(f"{loaded.json_path}: made from another version of {loaded.path}; rerun `xfer bench {loaded.name}`")
    expected = render_markdown(document)
    if not loaded.markdown_path.is_file():
        problems.append(f"{loaded.markdown_path}: missing; `xfer bench {loaded.name}` writes it")
    elif loaded.markdown_path.read_text() != expected:
        problems.append(f"{loaded.markdown_path}: stale against {loaded.json_path.name}; rerun `xfer bench {loaded.name}` (finished cells are reused)")
    return problems
