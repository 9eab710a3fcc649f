"""Environment defaults that keep TensorFlow's start-up notices off the terminal, set before it is imported
(by the RLDS loader, and by rsl-rl-lib's TensorBoard logger, which imports TensorFlow when it is installed)."""

import os


def quiet_tensorflow() -> None:
    os.environ.setdefault("TF_CPP_MIN_LOG_LEVEL", "3")
    os.environ.setdefault("TF_ENABLE_ONEDNN_OPTS", "0")  # silences a start-up notice; we only decode records
