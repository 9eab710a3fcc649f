"""``xfer train``'s live Rerun recording: every iteration's metrics line as scalars on the ``iteration`` timeline.

Optional and cheap (a few hundred scalars per iteration into a file sink); if Rerun cannot be used, training goes
on without it and says so once.
"""

from __future__ import annotations

import warnings
from datetime import timedelta
from pathlib import Path

from .curves import log_training_line

FLUSH_SECONDS = 10.0


class TrainingRecording:
    """Writes ``path`` as training runs (None: records nothing); ``previous`` lines (a resumed run's history)
    are logged first."""

    def __init__(self, path: Path | None, previous: list[dict] = ()):
        self.rec = None
        if path is None:
            return
        try:
            import rerun as rr

            from .blueprint import default_blueprint

            # a chunk per flush and entity: flushing every 10 s rather than every 0.2 s keeps the file about
            # 20 times smaller (an iteration takes about half a second), at 10 s of latency for a live look
            batching = rr.ChunkBatcherConfig.DEFAULT()
            batching.flush_tick = timedelta(seconds=FLUSH_SECONDS)
            rec = rr.RecordingStream("robomimic-xfer-training", batcher_config=batching)
            rec.set_log_time_enabled(False)
            rec.save(path, default_blueprint=default_blueprint(training_only=True))
        except Exception as exc:  # noqa: BLE001 - a recording must never stop training
            warnings.warn(f"no Rerun recording of this training ({exc})", RuntimeWarning, stacklevel=2)
            return
        self.rec = rec
        for line in previous:
            self.log(line)

    def log(self, line: dict) -> None:
        if self.rec is not None:
            log_training_line(self.rec, line)

    def close(self) -> None:
        if self.rec is not None:
            self.rec.flush()
            self.rec.disconnect()
