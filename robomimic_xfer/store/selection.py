"""Which motions a ``--motions`` spec names: ``all`` (every motion retargeted for a robot by one method), a comma
list of motion ids, or ``label:TEXT`` (those of ``all`` whose label contains TEXT, ignoring case)."""

from __future__ import annotations

import json

from ..errors import XferError
from .motion_store import MotionStore

LABEL_PREFIX = "label:"


def select_motions(store: MotionStore, robot: str, spec: str, method: str) -> list[str]:
    """The motion ids ``spec`` names, in catalog order (a comma list: in its own order, duplicates dropped);
    ``all`` and ``label:`` pick among the motions retargeted for ``robot`` by the retargeting ``method``."""
    spec = spec.strip()
    if spec != "all" and not spec.startswith(LABEL_PREFIX):
        ids = [part.strip() for part in spec.split(",") if part.strip()]
        if not ids:
            raise XferError(f"--motions {spec!r}: expected all, a comma list of motion ids, or label:TEXT")
        return list(dict.fromkeys(store.row(motion_id)["motion_id"] for motion_id in ids))
    rows = store.catalog(stage="retargeted", robot=robot)
    rows = rows[[json.loads(params or "{}").get("method") == method for params in rows["params"]]]
    if spec.startswith(LABEL_PREFIX):
        text = spec[len(LABEL_PREFIX):].strip().lower()
        rows = rows[rows["label"].fillna("").str.lower().str.contains(text, regex=False)]
    if rows.empty:
        raise XferError(f"--motions {spec!r}: no motion retargeted for {robot} by {method} in {store.root} matches "
                        f"(`xfer retarget --robot {robot} --method {method}` makes them)")
    return rows["motion_id"].tolist()
