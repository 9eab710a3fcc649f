"""``xfer ingest``: read every episode of an input, validate it, then store the raw motions.

All episodes are read and checked before anything is written: a bad episode stops the ingest with nothing of that
input stored, unless ``skip_bad`` is set, in which case the good episodes are stored and the bad ones reported.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeRemainingColumn

from .card import CARDS_DIR, DatasetCard, load_card
from ..errors import BadInputError, XferError
from . import detect_format, loader_for, pick_card
from .files import check_location
from ..motion import Motion
from ..store import MotionStore

SAMPLE_LOCATION = CARDS_DIR / "saytap_sample" / "utokyo_saytap_converted_externally_to_rlds" / "0.1.0"


class IngestError(XferError):
    """One or more episodes of the input are bad; nothing of the input was stored."""

    def __init__(self, bad: list[BadInputError]):
        self.bad = bad
        lines = "\n".join(f"  {error}" for error in bad)
        super().__init__(f"{len(bad)} bad episode(s), nothing stored (use --skip-bad to store the good ones):\n{lines}")


@dataclass
class IngestReport:
    """What an ingest did: ids stored now, ids the store already had, and the bad episodes skipped."""

    added: list[str] = field(default_factory=list)
    existing: list[str] = field(default_factory=list)
    bad: list[BadInputError] = field(default_factory=list)


def _progress(enabled: bool) -> Progress:
    columns = (TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(), TimeRemainingColumn())
    return Progress(*columns, disable=not enabled, transient=False)


def read_motions(location: str, fmt: str, card: DatasetCard, show_progress: bool) -> tuple[list[Motion], list[BadInputError]]:
    """Every episode of ``location`` as a raw Motion, and the episodes that failed validation."""
    loader = loader_for(fmt)
    motions: list[Motion] = []
    bad: list[BadInputError] = []
    with _progress(show_progress) as progress:
        task = progress.add_task(f"Reading {fmt}", total=loader.count_episodes(location))
        for result in loader.iter_episodes(location, card):
            (bad if isinstance(result, BadInputError) else motions).append(result)
            progress.advance(task)
    return motions, bad


def ingest(
    location: str | None,
    store: MotionStore,
    *,
    fmt: str | None = None,
    dataset: str | None = None,
    skip_bad: bool = False,
    show_progress: bool = False,
) -> IngestReport:
    """Ingest ``location`` (the bundled SayTap sample when None) into ``store``."""
    location = str(location or SAMPLE_LOCATION)
    check_location(location, fmt)
    fmt = fmt or detect_format(location)
    loader_for(fmt)  # an unknown --format fails here, naming the known ones
    card = load_card(dataset) if dataset else pick_card(fmt, location)
    if fmt not in card.formats:
        raise XferError(f"dataset card {card.name} does not describe {fmt} input (it lists {', '.join(card.formats)})")
    motions, bad = read_motions(location, fmt, card, show_progress)
    if bad and (not skip_bad or not motions):
        raise IngestError(bad)
    if not motions:
        raise XferError(f"{location}: no motion episodes in it ({fmt}, dataset card {card.name}); nothing stored")
    report = IngestReport(bad=bad)
    for motion, added in zip(motions, store.add_many(motions)):
        (report.added if added else report.existing).append(motion.motion_id)
    return report
