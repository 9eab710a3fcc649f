"""Optional dependency extras (``pip install 'robomimic-xfer[extra]'``): checked where a feature first needs them."""

from __future__ import annotations

import importlib

from .errors import XferError


def require_extra(what: str, modules: tuple[str, ...], extra: str | None) -> None:
    """Import ``modules``; an ``XferError`` naming ``what`` needs them and the extra that installs them."""
    for module in modules:
        try:
            importlib.import_module(module)
        except ImportError as exc:
            raise XferError(f"{what} needs {module}, which is not installed: pip install 'robomimic-xfer[{extra}]' ({exc})") from exc
