"""``xfer export``: the store's motions of one robot, at one stage, as a dataset other tools read.

Formats are a registry (``EXPORT_FORMATS``); today LeRobot (``lerobot_layout``, v3.0 or v2.1), one episode per
motion, its label as the task, with a dataset card inside so that ``xfer ingest`` reads the export back.
"""

from __future__ import annotations

from pathlib import Path

from .canonical import FIELDS, field_columns
from .loaders.card import shipped_card
from .errors import XferError
from .lerobot_fields import card_text, episode, features_for, ordered_fields
from .lerobot_layout import WRITABLE_VERSIONS, check_new_folder, write_dataset
from .loaders.lerobot import CARD_FILE
from .motion import Motion
from .store import MotionStore

EXPORT_FORMATS = ("lerobot",)


def export_motions(store: MotionStore, robot: str, out: Path, *, stage: str = "retargeted", fmt: str = "lerobot",
                   version: str = WRITABLE_VERSIONS[0], motion_ids: list[str] | None = None) -> int:
    """Write the ``stage`` motions of ``robot`` (or just ``motion_ids``) to ``out``; returns how many."""
    if fmt not in EXPORT_FORMATS:
        raise XferError(f"--format {fmt!r}: expected one of {', '.join(EXPORT_FORMATS)}")
    check_new_folder(out, version)
    motions = _motions(store, robot, stage, motion_ids)
    joint_names = motions[0].joint_names
    fps = {motion.fps for motion in motions}
    if len(fps) != 1:
        raise XferError(f"the {stage} motions of {robot} have different frame rates ({', '.join(map(str, sorted(fps)))}); export them apart with --motion")
    fields = ordered_fields(set.intersection(*(_fields(motion) for motion in motions)))
    episodes = [
        episode(motion.label, {field: motion.field(field) for field in fields}, motion.field("joint_pos")) for motion in motions
    ]
    attribution = _attribution(motions)
    card = card_text(
        name=f"xfer_{robot}_{stage}", title=f"{stage.capitalize()} motions of {robot}, exported by robomimic-xfer",
        robot=robot, licence=" AND ".join(sorted({motion.licence for motion in motions})),
        attribution=attribution, fields=fields, joint_names=joint_names, canonical_joints=motions[0].canonical_joints,
    )
    readme = _readme(robot, stage, motions, attribution)
    return write_dataset(out, fps=fps.pop(), robot_type=robot, features=features_for(fields, joint_names), episodes=episodes,
                         version=version, extra_files={CARD_FILE: card, "README.md": readme})


def _motions(store: MotionStore, robot: str, stage: str, motion_ids: list[str] | None) -> list[Motion]:
    rows = store.catalog(robot=robot, stage=stage)
    if rows.empty:
        have = store.catalog(robot=robot)["stage"].unique().tolist()
        raise XferError(f"no {stage} motions of robot {robot!r} in {store.root}" + (f" (it has {', '.join(have)})" if have else ""))
    ids = rows["motion_id"].tolist()
    for motion_id in motion_ids or []:
        if motion_id not in ids:
            raise XferError(f"--motion {motion_id}: not a {stage} motion of {robot} (those are {', '.join(ids)})")
    return [store.load(motion_id) for motion_id in (motion_ids or ids)]


def _fields(motion: Motion) -> set[str]:
    columns = set(motion.frames.columns)
    return {field for field in FIELDS if set(field_columns(field, motion.canonical_joints)) <= columns}


def _attribution(motions: list[Motion]) -> str:
    credits = []
    for source in sorted({motion.source for motion in motions}):
        try:
            credits.append(shipped_card(source).attribution)
        except XferError:
            credits.append(f"source {source}")
    return " | ".join(credits)


def _readme(robot: str, stage: str, motions: list[Motion], attribution: str) -> str:
    lines = [
        f"# {stage.capitalize()} motions of {robot} (robomimic-xfer export)", "",
        "One episode per motion; the task is the motion's label. Features: see meta/info.json and the card",
        f"{CARD_FILE} (which `xfer ingest` reads to bring this dataset back). Licences and credit:", "",
        f"- {attribution}", "", "| episode | motion | label | licence | frames |", "|---|---|---|---|---|",
    ]
    lines += [f"| {i} | {m.motion_id} | {m.label} | {m.licence} | {m.num_frames} |" for i, m in enumerate(motions)]
    return "\n".join(lines) + "\n"
