"""Opening a recording: the Rerun viewer when a display is there, a web viewer on request, else how to open it.

Everything goes through the ``rerun`` command that ships in the rerun-sdk wheel, as a separate process, so a
missing display or viewer never breaks the command that wrote the recording.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path


def rerun_command() -> list[str]:
    return [sys.executable, "-m", "rerun"]


def display_available() -> bool:
    """A desktop session the native viewer can open a window in."""
    if sys.platform in ("darwin", "win32"):
        return True
    return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))


def how_to_open(path: Path) -> str:
    return (f"open it with `rerun {path}` (the viewer ships with rerun-sdk: `.venv/bin/rerun`), "
            f"or `rerun --serve-web {path}` and a browser")


def open_viewer(path: Path) -> bool:
    """Start the native viewer on ``path`` in the background; False when it could not start."""
    try:
        subprocess.Popen([*rerun_command(), str(path)], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
    except OSError:
        return False
    return True


LOCAL_ADDRESSES = ("127.0.0.1", "localhost", "::1")


def serve_web(path: Path, bind: str = "127.0.0.1") -> int:
    """Serve ``path`` to a browser until interrupted (blocks), listening on ``bind`` only (the web viewer's page
    and its data server both); the viewer prints its address."""
    try:
        return subprocess.call([*rerun_command(), "--serve-web", "--bind", bind, str(path)])
    except KeyboardInterrupt:
        return 0
