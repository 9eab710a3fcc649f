"""robomimic-xfer: robot-to-robot transfer of quadruped locomotion."""

from importlib.metadata import PackageNotFoundError, version

try:
    __version__ = version("robomimic-xfer")
except PackageNotFoundError:  # running from a source tree that was never installed
    __version__ = "0.0.0+unknown"
