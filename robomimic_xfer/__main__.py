"""``python -m robomimic_xfer`` runs the ``xfer`` command line."""

from .cli import main

main()
