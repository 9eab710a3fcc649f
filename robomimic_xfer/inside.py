"""The one rule for a path read from a file (a catalog row, a dataset's metadata, a shard list): it must stay inside
the folder it belongs to. Every such path goes through ``path_inside`` before it is opened."""

from __future__ import annotations

import os
import posixpath
import re
from pathlib import Path
from typing import TypeVar

from .errors import BadInputError

PathT = TypeVar("PathT", str, Path)

URL = re.compile(r"^[A-Za-z][A-Za-z0-9+.-]*://")  # a scheme such as gs:// or https://


def path_inside(root: str | Path, path: PathT, where: str, what: str, folder: str) -> PathT:
    """``path`` (made from ``what``, a value read from the file ``where`` names) if it resolves inside ``root``, the
    ``folder`` it belongs to (``"dataset folder"``, ``"store"``); else a BadInputError. Local paths are resolved, links
    included; URLs (``gs://``) are normalised as text."""
    if URL.match(os.fspath(root)):
        base, target = posixpath.normpath(os.fspath(root)), posixpath.normpath(os.fspath(path))
        inside = target == base or target.startswith(base.rstrip("/") + "/")
    else:
        inside = Path(path).resolve().is_relative_to(Path(root).resolve())
    if not inside:
        raise BadInputError(where, f"{what} leads outside the {folder} ({path} is not inside {root})")
    return path
