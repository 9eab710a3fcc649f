"""The ``xfer`` command line: parse, call the library, print. Every verb is documented in docs/cli.md."""

from __future__ import annotations

import sys
import traceback
from pathlib import Path
from typing import Annotated, Optional

import typer
from rich.console import Console
from rich.markup import escape
from rich.table import Table

from . import __version__
from .canonical import STAGES
from .bench.executors import EXECUTORS, executor_named
from .errors import XferError
from .evaluate.engines import DEFAULT_ENGINE, ENGINES
from .evaluate.policies import POLICY_FORMATS
from .evaluate.protocol import DEFAULT_PROTOCOL_NAME, shipped_protocols
from .export import EXPORT_FORMATS
from .lerobot_layout import WRITABLE_VERSIONS, check_new_folder
from .loaders import LOADERS
from .retarget.methods import RETARGET_METHODS, methods_help
from .sim.backends import BACKENDS, Simulation, backend_help
from .sim.task import DEFAULT_TASK_NAME, shipped_tasks
from .store import DEFAULT_STORE, STORE_ENV, MotionStore
from .store.selection import select_motions

app = typer.Typer(
    name="xfer",
    help="robomimic-xfer: robot-to-robot transfer of quadruped locomotion, from real Open-X motion data.",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
)
out = Console(width=None if sys.stdout.isatty() else 160)
err = Console(stderr=True)

DeviceOption = Annotated[Optional[str], typer.Option(help="With --backend warp: the Warp device (default the first CUDA GPU; cpu runs Warp on the CPU, slowly).", show_default=False)]
StoreOption = Annotated[
    Path,
    typer.Option("--store", envvar=STORE_ENV, help=f"Motion store folder (default ./{DEFAULT_STORE}, or ${STORE_ENV})."),
]


def _version(value: bool) -> None:
    if value:
        out.print(f"robomimic-xfer {__version__}")
        raise typer.Exit()


@app.callback()
def _root(
    version: Annotated[
        bool, typer.Option("--version", callback=_version, is_eager=True, help="Print the version and exit.")
    ] = False,
) -> None:
    """robomimic-xfer: robot-to-robot transfer of quadruped locomotion, from real Open-X motion data."""


@app.command()
def ingest(
    source: Annotated[
        Optional[str],
        typer.Option(
            "--from",
            help="RLDS directory or gs:// URL, a SayTap CSV file or folder, or DeepMimic JSON clips. "
            "Default: the bundled SayTap sample.",
            show_default=False,
        ),
    ] = None,
    fmt: Annotated[
        Optional[str],
        typer.Option("--format", help=f"{', '.join(LOADERS)}. Default: detected from the path.", show_default=False),
    ] = None,
    dataset: Annotated[
        Optional[str],
        typer.Option("--dataset", help="Dataset card name (datasets/<name>.yaml) or path. Default: picked from the input.", show_default=False),
    ] = None,
    skip_bad: Annotated[
        bool, typer.Option("--skip-bad", help="Store the good episodes and report the bad ones instead of storing nothing.")
    ] = False,
    store: StoreOption = Path(DEFAULT_STORE),
) -> None:
    """Ingest motion episodes into the store as raw motions (idempotent: stored motions are skipped)."""
    from .loaders.ingest import ingest as run_ingest

    motion_store = MotionStore(store)  # ingest makes the store
    report = run_ingest(source, motion_store, fmt=fmt, dataset=dataset, skip_bad=skip_bad, show_progress=err.is_terminal)
    for error in report.bad:
        err.print(f"[yellow]skipped[/yellow] {error}", highlight=False, soft_wrap=True)
    out.print(
        f"{len(report.added)} motion(s) added, {len(report.existing)} already stored, "
        f"{len(report.bad)} bad episode(s) skipped; store: {motion_store.root}",
        highlight=False,
        soft_wrap=True,
    )


@app.command()
def motions(
    robot: Annotated[Optional[str], typer.Option(help="Only motions of this robot.", show_default=False)] = None,
    stage: Annotated[
        Optional[str], typer.Option(help=f"Only motions of this stage ({', '.join(STAGES)}).", show_default=False)
    ] = None,
    source: Annotated[Optional[str], typer.Option(help="Only motions from this dataset card.", show_default=False)] = None,
    as_json: Annotated[bool, typer.Option("--json", help="Print the catalog rows as JSON lines instead of a table.")] = False,
    store: StoreOption = Path(DEFAULT_STORE),
) -> None:
    """List the store's motions."""
    if stage is not None and stage not in STAGES:
        raise XferError(f"--stage {stage!r}: expected one of {', '.join(STAGES)}")
    rows = MotionStore.existing(store).catalog(robot=robot, stage=stage, source=source)
    rows = rows.assign(_stage=rows["stage"].map(STAGES.index)).sort_values(["_stage", "robot", "motion_id"], kind="stable")
    if as_json:
        for line in rows.drop(columns=["joint_names", "canonical_joints", "_stage"]).to_json(orient="records", lines=True).splitlines():
            out.print(line, highlight=False, soft_wrap=True)
        return
    table = Table(title=f"{len(rows)} motion(s) in {store}")
    table.add_column("id", no_wrap=True)
    for column in ("robot", "stage", "frames", "fps", "seconds", "label", "source", "licence"):
        table.add_column(column, overflow="fold")
    for row in rows.itertuples():
        table.add_row(
            row.motion_id, row.robot, row.stage, str(row.num_frames), f"{row.fps:.4g}", f"{row.duration_s:.1f}",
            row.label, row.source, row.licence,
        )
    out.print(table)


MotionOption = Annotated[
    Optional[list[str]],
    typer.Option("--motion", help="A motion id (repeatable). Default: every motion not yet done.", show_default=False),
]


@app.command()
def export(
    out_dir: Annotated[Path, typer.Argument(metavar="OUT_DIR", help="A new (missing or empty) folder for the dataset.", show_default=False)],
    robot: Annotated[str, typer.Option(help="Export this robot's motions.", show_default=False)],
    stage: Annotated[str, typer.Option(help=f"Which motions: {', '.join(STAGES)}.")] = "retargeted",
    fmt: Annotated[str, typer.Option("--format", help=f"{', '.join(EXPORT_FORMATS)}.")] = EXPORT_FORMATS[0],
    version: Annotated[str, typer.Option(help=f"LeRobot layout version: {', '.join(WRITABLE_VERSIONS)}.")] = WRITABLE_VERSIONS[0],
    motion: Annotated[
        Optional[list[str]], typer.Option("--motion", help="A motion id (repeatable). Default: all of them.", show_default=False)
    ] = None,
    store: StoreOption = Path(DEFAULT_STORE),
) -> None:
    """Export a robot's motions as a LeRobot dataset (one episode per motion; `xfer ingest` reads it back)."""
    from .export import export_motions

    if stage not in STAGES:
        raise XferError(f"--stage {stage!r}: expected one of {', '.join(STAGES)}")
    with err.status(f"exporting the {stage} motions of {robot}"):
        count = export_motions(MotionStore.existing(store), robot, out_dir, stage=stage, fmt=fmt, version=version, motion_ids=motion)
    out.print(f"wrote {count} episode(s) to {out_dir} ({fmt} {version})", highlight=False, soft_wrap=True)


@app.command()
def process(motion: MotionOption = None, store: StoreOption = Path(DEFAULT_STORE)) -> None:
    """Replay raw motions open loop on their own robot in MuJoCo to recover base pose and foot contacts."""
    from .retarget.pipeline import process_many
    from .retarget.report import process_table

    results = process_many(MotionStore.existing(store), motion)
    out.print(process_table(results) if results else "nothing to process: every raw motion with a robot YAML is processed")


@app.command()
def retarget(
    robot: Annotated[str, typer.Option("--robot", help="Target robot: a shipped robot's name or a robot YAML path.", show_default=False)],
    motion: MotionOption = None,
    method: Annotated[str, typer.Option(help=methods_help() + ".")] = "mask",
    own_knees: Annotated[
        bool, typer.Option("--own-knees", help="mask only: mirror the legs whose knees bend the other way on the target.")
    ] = False,
    store: StoreOption = Path(DEFAULT_STORE),
) -> None:
    """Retarget raw or processed motions to another robot (raw ones are processed first) and report their quality."""
    from .retarget.pipeline import retarget_many
    from .retarget.report import retarget_table

    results = retarget_many(MotionStore.existing(store), robot, method, motion, own_knees)
    out.print(retarget_table(results) if results else f"nothing to retarget: every motion is already retargeted for {robot} ({method})")


PRESETS = {"quick": 100}  # preset name -> PPO iterations


@app.command()
def train(
    robot: Annotated[Optional[str], typer.Option("--robot", help="Target robot: a shipped robot's name or a robot YAML path.", show_default=False)] = None,
    robots: Annotated[
        Optional[str], typer.Option("--robots", metavar="R1,R2,...", help="Train one policy for several robots instead (names or robot YAML paths): each gets an equal share of --envs, its own references of --motion/--motions, and the task's observation.layout becomes canonical (docs/train.md, \"One policy, many robots\").", show_default=False)
    ] = None,
    motion: Annotated[
        Optional[str], typer.Option("--motion", help="Motion id: retargeted for --robot, or raw/processed (retargeted first).", show_default=False)
    ] = None,
    motions: Annotated[
        Optional[str], typer.Option("--motions", metavar="all|ID,ID,...|label:TEXT", help="Train one policy on several motions (a generalist): every motion retargeted for --robot by --method, a comma list of motion ids, or those of all whose label contains TEXT.", show_default=False)
    ] = None,
    method: Annotated[str, typer.Option(help=f"Retargeting method when a motion is not retargeted yet: {' or '.join(RETARGET_METHODS)}.")] = "mask",
    task: Annotated[Optional[str], typer.Option(metavar="NAME|YAML", help=f"A shipped task ({', '.join(shipped_tasks())}; default {DEFAULT_TASK_NAME}) or a task YAML path (docs/train.md).", show_default=False)] = None,
    iterations: Annotated[Optional[int], typer.Option(min=1, help="PPO iterations (default: the task's, unless --minutes is given; the paper used 4000).", show_default=False)] = None,
    preset: Annotated[Optional[str], typer.Option(help="quick: 100 iterations, about a minute here.", show_default=False)] = None,
    minutes: Annotated[Optional[float], typer.Option(min=0.01, help="Train for this much wall time; with --iterations (or --preset) too, stop at whichever comes first.", show_default=False)] = None,
    envs: Annotated[Optional[int], typer.Option(min=1, help="Parallel copies of the robot (default: the task's).", show_default=False)] = None,
    seed: Annotated[int, typer.Option(help="Random seed.")] = 0,
    pca: Annotated[bool, typer.Option("--pca", help="Add the PCA motion reward.")] = False,
    resume: Annotated[Optional[Path], typer.Option(help="Run directory (its latest checkpoint) or checkpoint to continue from; the run goes on in its own folder unless --run-dir names a new one.", show_default=False)] = None,
    init_from: Annotated[Optional[Path], typer.Option(help="Fine-tune: a new run that starts from this run directory's latest checkpoint (or this checkpoint), its actor and critic weights only (a fresh optimiser at the learning rate the run had come to, iteration 0); any robot and motions whose observation and action sizes are the trained run's.", show_default=False)] = None,
    run_dir: Annotated[Optional[Path], typer.Option(help="Where to write the run: a new or empty folder (default runs/<robot>-<motion>-<time>).", show_default=False)] = None,
    force: Annotated[bool, typer.Option("--force", help="If --run-dir has content, move it aside (to <folder>.old-<time>) instead of refusing.")] = False,
    checkpoint_minutes: Annotated[float, typer.Option(min=0.1, help="Also checkpoint whenever this many minutes passed since the last checkpoint.")] = 5.0,
    record: Annotated[bool, typer.Option("--record/--no-record", help="Log the training curves live to RUN_DIR/training.rrd (Rerun).")] = True,
    backend: Annotated[Optional[str], typer.Option(help=f"Simulation backend (default: the task's, mujoco): {backend_help()}.", show_default=False)] = None,
    device: DeviceOption = None,
    store: StoreOption = Path(DEFAULT_STORE),
) -> None:
    """Train a residual imitation policy with PPO on a retargeted motion (--motion) or one policy on several
    (--motions); checkpoints, metrics, policy.pt and policy.onnx in a run directory."""
    import time as clock

    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

    from .robots import load_morphology
    from .run_dir import resume_point
    from .sim.task import load_task
    from .train.runner import UNBOUNDED_ITERATIONS, TrainRequest, train as run_training, with_budget

    if preset is not None and preset not in PRESETS:
        raise XferError(f"--preset {preset!r}: expected one of {', '.join(PRESETS)}")
    if (motion is None) == (motions is None):
        raise XferError("give --motion ID (one motion) or --motions all|ID,ID,...|label:TEXT (one policy on several)")
    if (robot is None) == (robots is None):
        raise XferError("give --robot ROBOT (a policy for one robot) or --robots R1,R2,... (one policy for several)")
    targets = [robot] if robot is not None else [part.strip() for part in robots.split(",") if part.strip()]
    if not targets:
        raise XferError(f"--robots {robots!r}: expected a comma list of robot names or robot YAML paths")
    config, budget_s = with_budget(load_task(task), iterations or PRESETS.get(preset or ""), minutes, envs)
    ppo = config.ppo
    config = config.model_copy(update={"pca": config.pca.model_copy(update={"enabled": pca or config.pca.enabled})})
    if robots is not None:
        config = config.model_copy(update={"observation": config.observation.model_copy(update={"layout": "canonical"})})
    if backend is not None or device is not None:
        config = _simulation(backend, device, config.backend).applied_to(config)
    motion_store = MotionStore.existing(store)
    names = [load_morphology(each).robot for each in targets]
    if len(set(names)) < len(names):
        raise XferError(f"--robots {robots}: a robot given twice ({', '.join(names)})")
    trained = [(each, _motions_for(motion_store, each, name, motion, motions, method)) for each, name in zip(targets, names)]
    count = sum(len(ids) for _, ids in trained)
    label = trained[0][1][0] if count == 1 else f"{count}-motions"
    resumed_run = resume_point(resume).run if resume is not None else None
    folder = run_dir or (resumed_run.path if resumed_run else Path("runs") / f"{'+'.join(names)}-{label}-{clock.strftime('%Y%m%d-%H%M%S')}")
    (first, first_ids), *more = trained
    request = TrainRequest(first, first_ids, config, folder, seed, resume, init_from, budget_s, record, checkpoint_minutes=checkpoint_minutes,
                           force=force, more_robots=dict(more))
    target = ", ".join(names)
    columns = (TextColumn("training {task.description}"), BarColumn(), MofNCompleteColumn(), TimeElapsedColumn(),
               TextColumn("{task.fields[status]}"))
    with Progress(*columns, disable=not err.is_terminal, console=err) as bar:
        job = bar.add_task(target, total=None if ppo.iterations == UNBOUNDED_ITERATIONS else ppo.iterations, status="")

        def report(done: int, total: int, line: dict) -> None:
            status = (f"joint RMSE {line['track/joint_rmse_rad']:.3f} rad, contact match {line['track/contact_match']:.2f}, "
                      f"non-foot {line['track/nonfoot_contact']:.3f}")
            if budget_s is not None:
                status += f", {line['elapsed_s'] / 60:.1f} of {budget_s / 60:g} min"
            bar.update(job, completed=done, status=status)

        policy = run_training(request, motion_store, report)
    out.print(f"trained {target} on {', '.join(request.all_motion_ids)}: run {folder}, policy {policy}", highlight=False, soft_wrap=True)


def _motions_for(store: MotionStore, robot: str, name: str, motion: str | None, motions: str | None, method: str) -> list[str]:
    """The ids of ``--motion`` or ``--motions`` retargeted for ``robot`` (a name or YAML path; ``name``: its name),
    retargeted now by ``method`` where not yet."""
    if motion is not None:
        return [_retargeted(store, robot, motion, method)]
    return [_retargeted(store, robot, each, method) for each in select_motions(store, name, motions, method)]


def _simulation(backend: str | None, device: str | None, default: str) -> Simulation:
    """``--backend`` (else ``default``) and ``--device``, checked: an unknown backend, a missing extra or an absent
    device is an error before any work starts."""
    from .sim.backends import check_backend

    chosen = backend or default
    if chosen not in BACKENDS:
        raise XferError(f"--backend {chosen!r}: expected one of {', '.join(BACKENDS)}")
    check_backend(chosen, device)
    return Simulation(chosen, device)


def _check_output_file(path: Path | None, option: str) -> None:
    """Refuse an output path that cannot become a file, before any work is done."""
    if path is None:
        return
    if path.is_dir():
        raise XferError(f"{option} {path}: a folder; give a file name")
    blocking = next((parent for parent in path.parents if parent.exists()), None)
    if blocking is not None and not blocking.is_dir():
        raise XferError(f"{option} {path}: {blocking} is a file, not a folder")


def _retargeted(store: MotionStore, robot: str, motion: str, method: str) -> str:
    """The id of ``motion`` retargeted for ``robot``: itself when it already is, else retargeted now by ``method``."""
    from .retarget.pipeline import retarget_many

    row = store.row(motion)
    if row["stage"] == "retargeted":
        return row["motion_id"]
    (retargeted,) = retarget_many(store, robot, method, [motion])
    return retargeted.motion_id


@app.command("eval")
def eval_(
    run_dir: Annotated[Optional[Path], typer.Argument(metavar="RUN_DIR", help="A run directory of `xfer train` to evaluate.", show_default=False)] = None,
    baseline: Annotated[Optional[str], typer.Option(help="Evaluate a baseline instead of a run: open-loop.", show_default=False)] = None,
    robot: Annotated[Optional[str], typer.Option(help="With --baseline: the target robot. With RUN_DIR: play the run's policy on this robot instead of its own, zero-shot (a run trained with observation.layout canonical, or a robot with the run robot's joints; --motion then names a motion for this robot, retargeted first if it is not).", show_default=False)] = None,
    motion: Annotated[Optional[str], typer.Option(help="With --baseline: the motion id (retargeted first if it is not). With RUN_DIR: the retargeted motion to play (default: the one it trained on; a run on several motions needs it).", show_default=False)] = None,
    method: Annotated[str, typer.Option(help=f"With --baseline or --robot, when --motion is not retargeted yet: {' or '.join(RETARGET_METHODS)}.")] = "mask",
    protocol: Annotated[Optional[str], typer.Option(metavar="NAME|YAML", help=f"A shipped protocol ({', '.join(shipped_protocols())}; default {DEFAULT_PROTOCOL_NAME}; robustness adds a sweep over friction, payload, latency, motor strength and pushes) or a protocol YAML path (docs/metrics.md).", show_default=False)] = None,
    engine: Annotated[str, typer.Option(help="The simulator that plays the rollouts: " + "; ".join(f"{e.name} ({e.summary})" for e in ENGINES.values()) + ".")] = DEFAULT_ENGINE,
    output: Annotated[Optional[Path], typer.Option("--out", help="Result JSON (default RUN_DIR/eval.json, or runs/eval/<motion>-open-loop.json).", show_default=False)] = None,
    policy: Annotated[str, typer.Option("--policy", help=f"Which exported policy file of RUN_DIR to run: {', '.join(POLICY_FORMATS)}.")] = "torchscript",
    export_rollouts: Annotated[Optional[Path], typer.Option("--export-rollouts", help="Also write the rollouts to this new folder as a LeRobot dataset.", show_default=False)] = None,
    backend: Annotated[Optional[str], typer.Option(help=f"With --engine mujoco, the simulation backend (default: the run's, or mujoco): {backend_help()}.", show_default=False)] = None,
    device: DeviceOption = None,
    store: StoreOption = Path(DEFAULT_STORE),
) -> None:
    """Score a trained run, or the open-loop baseline, on its reference under the fixed protocol; write a JSON result."""
    from .evaluate import evaluate_open_loop, evaluate_run, load_protocol
    from .evaluate.report import metrics_table, open_loop_warning, robustness_table
    from .evaluate.result import result_file_name

    _check_output_file(output, "--out")
    if export_rollouts is not None:
        check_new_folder(export_rollouts)
    settings = load_protocol(protocol)
    simulation = None if backend is None and device is None else _simulation(backend, device, "mujoco")
    motion_store = MotionStore.existing(store)
    if (run_dir is None) == (baseline is None):
        raise XferError("give either RUN_DIR or --baseline open-loop (with --robot and --motion)")
    if baseline is not None:
        if baseline != "open-loop":
            raise XferError(f"--baseline {baseline!r}: expected open-loop")
        if robot is None or motion is None:
            raise XferError("--baseline open-loop needs --robot and --motion")
        motion_id = _retargeted(motion_store, robot, motion, method)
        with err.status(f"evaluating the open-loop baseline on {motion_id} ({settings.rollouts} rollouts)"):
            result = evaluate_open_loop(motion_store, robot, motion_id, settings, rollouts_out=export_rollouts, engine=engine,
                                        simulation=simulation)
        output = output or Path("runs") / "eval" / result_file_name(f"{motion_id}-open-loop", protocol, engine)
    else:
        if robot is not None and motion is not None:
            motion = _retargeted(motion_store, robot, motion, method)
        with err.status(f"evaluating {run_dir}{f' on {motion}' if motion else ''} ({settings.rollouts} rollouts)"):
            result = evaluate_run(run_dir, motion_store, settings, policy, rollouts_out=export_rollouts, motion_id=motion, engine=engine,
                                  simulation=simulation, robot=robot)
        output = output or run_dir / result_file_name("eval" if motion is None else f"eval-{result.motion_id}", protocol, engine)
    result.write(output)
    out.print(metrics_table(result))
    if result.robustness is not None:
        out.print(robustness_table(result))
    warning = open_loop_warning(result)
    if warning:
        out.print(f"[bold yellow]warning:[/] {warning}", highlight=False, soft_wrap=True)
    out.print(f"wrote {output}" + (f" and the rollouts to {export_rollouts} (LeRobot)" if export_rollouts else ""), highlight=False, soft_wrap=True)


@app.command()
def bench(
    suite: Annotated[str, typer.Argument(metavar="SUITE", help="A shipped suite (leaderboards/<name>.yaml) or a suite YAML path.", show_default=False)],
    jobs: Annotated[Optional[int], typer.Option(min=1, help="Cells run at once (default: one per CPU core, each on the remaining threads).", show_default=False)] = None,
    folder: Annotated[Optional[Path], typer.Option("--out", help="Bench folder: the suite's store and cells (default runs/bench/<suite>).", show_default=False)] = None,
    executor: Annotated[str, typer.Option(help=" or ".join(f"{e.name} ({e.summary})" for e in EXECUTORS.values()) + ".")] = "local",
    address: Annotated[Optional[str], typer.Option(help="With --executor ray: the cluster address (default: start a local Ray).", show_default=False)] = None,
    check: Annotated[bool, typer.Option("--check", help="Run nothing; exit 1 if the suite's tables are stale.")] = False,
    render: Annotated[bool, typer.Option("--render", help="Run nothing; rewrite the Markdown table from the suite's JSON.")] = False,
) -> None:
    """Run a benchmark suite's grid (robots x motions x methods x seeds), skipping finished cells, and write
    leaderboards/<suite>.md and .json."""
    import json

    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

    from .bench.leaderboard import check_tables, render_markdown, version_differences
    from .bench.runner import BenchProgress, run_suite
    from .bench.suite import load_suite
    from .atomic import write_text_atomic

    loaded = load_suite(suite)
    if check:
        problems = check_tables(loaded)
        for problem in problems:
            err.print(f"[red]stale:[/red] {problem}", highlight=False, soft_wrap=True)
        if problems:
            raise typer.Exit(1)
        out.print(f"{loaded.markdown_path} and {loaded.json_path.name} are current", highlight=False, soft_wrap=True)
        for difference in version_differences(json.loads(loaded.json_path.read_text())):
            err.print(f"[yellow]note:[/yellow] {difference} (numbers may differ when rerun)", highlight=False, soft_wrap=True)
        return
    folder = folder or Path("runs") / "bench" / loaded.name
    loaded = loaded.writable(folder)
    if render:
        if not loaded.json_path.is_file():
            raise XferError(f"{loaded.json_path}: no results to render yet; run `xfer bench {loaded.name}` first")
        write_text_atomic(render_markdown(json.loads(loaded.json_path.read_text())), loaded.markdown_path)
        out.print(f"wrote {loaded.markdown_path}", highlight=False, soft_wrap=True)
        return
    executor_named(executor)  # an unknown name fails before anything runs
    columns = (TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(), TimeElapsedColumn())
    with Progress(*columns, disable=not err.is_terminal, console=err) as bar:
        job = bar.add_task(f"bench {loaded.name}", total=None)

        def planned(total: int, done: int, borrowed: int) -> None:
            bar.update(job, total=total, completed=done)
            copied = f" ({borrowed} copied from other suites' bench folders beside {folder})" if borrowed else ""
            err.print(f"{loaded.name}: {total} cells, {done} already done{copied}, running {total - done}", highlight=False)

        def finished(cell, result) -> None:
            bar.advance(job)
            metrics = result.metrics
            err.print(f"done {cell.key}: non-foot {100 * metrics['nonfoot_contact_fraction']:.1f} %, contact match "
                      f"{100 * metrics['contact_match']:.1f} %, joint RMSE {metrics['joint_rmse_rad']:.3f} rad", highlight=False)

        def failed(cell, exc: BaseException) -> None:
            bar.advance(job)
            err.print(f"[red]failed[/red] {cell.key}: {exc}", highlight=False, soft_wrap=True)

        run_suite(loaded, folder, jobs, executor, address, BenchProgress(planned, finished, failed))
    out.print(f"wrote {loaded.markdown_path} and {loaded.json_path}", highlight=False, soft_wrap=True)


@app.command()
def view(
    motion_id_or_run_dir: Annotated[list[str], typer.Argument(metavar="MOTION_ID_OR_RUN_DIR...", help="A retargeted motion id, a run directory of `xfer train`, several run directories of one robot and reference (compared side by side with the open-loop playback), or a bench motion folder (cells/<robot>/<motion>: its trained cells compared).", show_default=False)],
    motion: Annotated[Optional[str], typer.Option(help="With run directories: the retargeted motion to play them on (default: the one each trained on; a run on several motions needs it).", show_default=False)] = None,
    save: Annotated[Optional[Path], typer.Option(help="Write the recording here and do not open a viewer.", show_default=False)] = None,
    serve_web: Annotated[bool, typer.Option("--serve-web", help="Serve the recording to a browser (blocks until Ctrl-C).")] = False,
    bind: Annotated[str, typer.Option(help="With --serve-web: the address to listen on; 0.0.0.0 (or ::) serves every network interface.")] = "127.0.0.1",
    store: StoreOption = Path(DEFAULT_STORE),
) -> None:
    """Record source, retargeted reference and simulated robot side by side (Rerun .rrd), or several methods in lanes,
    and open the viewer when a display is available; otherwise print how to open the recording."""
    from .bench.cell import method_of_run, motion_cells
    from .run_dir import RunDir
    from .viz.recording import record_comparison, record_motion, record_run
    from .viz.viewer import LOCAL_ADDRESSES, display_available, how_to_open, open_viewer, serve_web as serve

    _check_output_file(save, "--save")
    motion_store = MotionStore.existing(store)
    targets = motion_id_or_run_dir
    runs = None
    if len(targets) > 1:
        missing = [target for target in targets if not RunDir(Path(target)).is_run()]
        if missing:
            raise XferError(f"{', '.join(missing)}: not run directories; several targets must all be runs of `xfer train`")
        runs = [(method_of_run(Path(target)) or Path(target).name, Path(target)) for target in targets]
    elif Path(targets[0]).is_dir() and not RunDir(Path(targets[0])).is_run():
        runs, other, played = motion_cells(Path(targets[0]))
        if not runs:
            raise XferError(f"{targets[0]}: neither a run directory nor a bench motion folder with trained cells")
        for name in other:
            err.print(f"left out {name}: it played another reference", highlight=False)
        motion = motion or played
    target = targets[0]
    motion = motion and motion_store.row(motion)["motion_id"]
    with err.status(f"recording {', '.join(targets)}"):
        if runs is not None:
            motion_id = motion or RunDir(runs[0][1]).read_config()["motion_ids"][0]
            path = record_comparison(motion_store, runs, save or Path("runs") / "view" / f"compare-{motion_id}.rrd", motion)
        elif Path(target).is_dir():
            path = record_run(motion_store, Path(target), save or Path(target) / ("view.rrd" if motion is None else f"view-{motion}.rrd"), motion)
        else:
            path = record_motion(motion_store, target, save or Path("runs") / "view" / f"{motion_store.row(target)['motion_id']}.rrd")
    out.print(f"wrote {path} ({path.stat().st_size / 1e6:.1f} MB)", highlight=False, soft_wrap=True)
    if serve_web:
        if bind in LOCAL_ADDRESSES:
            reach = "this machine only; --bind 0.0.0.0 to serve other machines too"
        else:
            reach = ("every machine that can reach it: warning, the page (port 9090) and the recording's data (port 9876) "
                     "have no password, anyone who connects can read the recording")
        err.print(f"serving {path} on {bind} ({reach}); the viewer prints its address", highlight=False, soft_wrap=True)
        raise typer.Exit(serve(path, bind))
    if save is None and display_available() and open_viewer(path):
        out.print("opened the Rerun viewer", highlight=False)
        return
    out.print(how_to_open(path), highlight=False, soft_wrap=True)


store_app = typer.Typer(help="The motion store: check it, and rebuild its catalog from the motion files.", no_args_is_help=True)
app.add_typer(store_app, name="store")


def _store_folder(store: Path) -> MotionStore:
    """A store folder for check and repair: one with a catalog, an info.json or motion files, whatever their state."""
    motion_store = MotionStore(store)
    if not any((motion_store.root / name).exists() for name in ("catalog.parquet", "info.json", "motions")):
        raise XferError(f"--store {motion_store.root}: no motion store there (no catalog.parquet, info.json or motions/)")
    return motion_store


@store_app.command("check")
def store_check(store: StoreOption = Path(DEFAULT_STORE)) -> None:
    """Compare the catalog with the motion files; exit 1 when anything is wrong (read-only)."""
    from .store.integrity import check_store

    motion_store = _store_folder(store)
    report = check_store(motion_store)
    for problem in report.problems:
        out.print(f"[yellow]problem[/yellow] {problem}", highlight=False, soft_wrap=True)
    if report.problems:
        out.print(f"{len(report.problems)} problem(s) in {motion_store.root}: `xfer store repair --store {motion_store.root}` fixes them")
        raise typer.Exit(1)
    out.print(f"store {motion_store.root}: {report.motions} motion(s), catalog and motion files agree")


@store_app.command("repair")
def store_repair(store: StoreOption = Path(DEFAULT_STORE)) -> None:
    """Rebuild the catalog from the motion files (the old catalog is kept aside, no motion file is deleted)."""
    from .store.integrity import repair_store

    motion_store = _store_folder(store)
    report = repair_store(motion_store)
    lines = [f"catalog rebuilt: {report.motions} motion(s) in {motion_store.catalog_path}"]
    if report.old_catalog:
        lines.append(f"the previous catalog is kept as {report.old_catalog}")
    lines += [f"dropped (its motion file is missing): {motion_id}" for motion_id in report.dropped]
    lines += [f"dropped (its path led outside the store): {motion_id}" for motion_id in report.escaping]
    lines += [f"listed again: {path}" for path in report.added]
    lines += [f"left out (unreadable, kept on disk): {path}" for path in report.unreadable]
    lines += [f"removed temporary file: {path}" for path in report.removed_temporary]
    for line in lines:
        out.print(line, highlight=False, soft_wrap=True)


robots_app = typer.Typer(help="Robots from YAML: list, show and check the robot descriptions.", no_args_is_help=True)
app.add_typer(robots_app, name="robots")
RobotArgument = Annotated[str, typer.Argument(help="A shipped robot's name (see `xfer robots list`) or a robot YAML path.")]


@robots_app.command("list")
def robots_list() -> None:
    """List the shipped robots."""
    from .robots import list_robots, load_robot_spec

    table = Table(title="shipped robots (robots/*.yaml)")
    for column in ("name", "URDF / MJCF", "description"):
        table.add_column(column)
    for name in list_robots():
        config = load_robot_spec(name).config
        table.add_row(name, config.urdf or config.mjcf, config.description)
    out.print(table)


@robots_app.command("show")
def robots_show(robot: RobotArgument) -> None:
    """Print a robot's morphology descriptor: legs, joints and their roles, segment lengths, limits, stance."""
    from .robots import load_morphology
    from .robots.report import joints_table, legs_table, summary_table

    morphology = load_morphology(robot)
    for table in (summary_table(morphology), legs_table(morphology), joints_table(morphology)):
        out.print(table)


@robots_app.command("check")
def robots_check(
    robot: RobotArgument,
    seconds: Annotated[float, typer.Option(min=0.1, help="How long to hold the standing pose, simulated seconds.")] = 2.0,
) -> None:
    """Load a robot, derive its morphology, build its MuJoCo model and stand it under PD; exit 1 if it fails."""
    from .robots import load_sim_model
    from .robots.report import check_problems, check_table, collision_table
    from .robots.stand import stand

    sim = load_sim_model(robot)
    report = stand(sim, seconds)
    out.print(collision_table(sim))
    out.print(check_table(sim, report))
    if check_problems(report):
        raise typer.Exit(1)


def main() -> None:
    """Console entry point: run the app and turn toolkit errors into a message and exit status 1; anything else is a
    bug, shown with its traceback and how to report it (exit status 2)."""
    try:
        app()
    except XferError as exc:
        err.print(f"[red]error:[/red] {escape(str(exc))}", highlight=False, soft_wrap=True)
        sys.exit(1)
    except OSError as exc:  # the machine's, not the toolkit's: a full disk, a permission, a file gone meanwhile
        where = f"{exc.filename}: " if exc.filename else ""
        err.print(f"[red]error:[/red] {escape(f'{where}{exc.strerror or exc}')}", highlight=False, soft_wrap=True)
        sys.exit(1)
    except Exception:  # noqa: BLE001 - every foreseen failure is an XferError; this is the report path for the rest
        traceback.print_exc()
        err.print(f"[red]This is a bug in robomimic-xfer {__version__}.[/red] Please report it with the command you ran "
                  "and the traceback above.", highlight=False, soft_wrap=True)
        sys.exit(2)
