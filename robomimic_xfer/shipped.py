"""Where the shipped data is: robots, dataset cards with the bundled sample, and benchmark suites.

A source checkout keeps them at its top level (``robots/``, ``datasets/``, ``leaderboards/``); a wheel carries the
same folders inside the package (``robomimic_xfer/_shipped/<name>/``, copied by ``setup.py`` at build time) and
they are found through ``importlib.resources``. An installed copy is read-only: what the toolkit writes goes
elsewhere (leaderboard tables of shipped suites to the bench folder, docs/leaderboards.md).
"""

from __future__ import annotations

from functools import cache
from importlib.resources import files
from pathlib import Path

from .errors import XferError

SHIPPED = ("robots", "datasets", "leaderboards")
PACKAGED = "_shipped"  # the folder inside the package that a wheel carries them in


@cache
def shipped_dir(name: str) -> Path:
    """The folder of shipped ``name`` (one of ``SHIPPED``): the packaged copy in a wheel, else the checkout's."""
    if name not in SHIPPED:
        raise ValueError(f"{name!r}: expected one of {', '.join(SHIPPED)}")
    packaged = Path(str(files("robomimic_xfer") / PACKAGED / name))
    if packaged.is_dir():
        return packaged
    checkout = Path(__file__).resolve().parent.parent / name
    if checkout.is_dir():
        return checkout
    raise XferError(f"the shipped {name}/ folder is missing: neither {packaged} (a wheel) nor {checkout} (a checkout); reinstall robomimic-xfer")


def installed_copy() -> bool:
    """True when the shipped data comes from an installed wheel (so it must not be written to)."""
    return shipped_dir("robots").parent.name == PACKAGED
