"""Finding and reading the input files of file-based formats (one episode per file)."""

from __future__ import annotations

from pathlib import Path

from ..errors import BadInputError
from ..inside import URL


def check_location(location: str, fmt: str | None) -> None:
    """Refuse a URL as an input (``--from``): inputs are local paths, but for RLDS datasets on ``gs://``."""
    if URL.match(location) and not (location.startswith("gs://") and fmt in (None, "rlds")):
        raise BadInputError(location, "URLs are not supported: give a local path (only RLDS datasets are also read from gs://)")


def input_files(location: str, suffixes: tuple[str, ...]) -> list[Path]:
    """``location`` itself if it is a file, else the files in it with one of ``suffixes``, sorted."""
    path = Path(location)
    if not path.exists():
        raise BadInputError(str(path), "no such file or directory")
    if path.is_file():
        return [path]
    files = sorted(p for p in path.iterdir() if p.is_file() and p.suffix.lower() in suffixes)
    if not files:
        raise BadInputError(str(path), f"no {' or '.join(suffixes)} files in this directory")
    return files


def read_text(path: Path) -> str:
    """The file's text, or a BadInputError that says why it can't be read."""
    try:
        return path.read_text()
    except UnicodeDecodeError as exc:
        raise BadInputError(str(path), f"not a text file ({exc.reason} at byte {exc.start})") from exc
    except OSError as exc:
        raise BadInputError(str(path), f"cannot be read ({exc.strerror or exc})") from exc


def label_from_filename(path: Path) -> str:
    """``trot_forward_slowly.csv`` -> ``trot forward slowly``."""
    return path.stem.replace("_", " ").strip()
