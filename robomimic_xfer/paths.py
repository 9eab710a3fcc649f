"""Where the toolkit keeps what it can rebuild (compiled MuJoCo models, viewer URDFs, MuJoCo's log): the cache."""

from __future__ import annotations

import os
from pathlib import Path

CACHE_ENV = "XFER_CACHE"


def cache_dir() -> Path:
    """``$XFER_CACHE``, else ``$XDG_CACHE_HOME/robomimic-xfer``, else ``~/.cache/robomimic-xfer``."""
    if os.environ.get(CACHE_ENV):
        return Path(os.environ[CACHE_ENV])
    return Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "robomimic-xfer"
