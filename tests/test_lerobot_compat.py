"""LeRobot's own ``LeRobotDataset`` loads what the toolkit writes: the bundled sample and an export of motions.

LeRobot cannot share this environment (tests/lerobot_check/requirements.txt says why), so `make test` installs it
into ``.venv/lerobot-check`` and it runs here in a subprocess with that folder on its path.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np
import pytest

from robomimic_xfer import lerobot_layout as layout
from robomimic_xfer.export import export_motions
from tests.conftest import LEROBOT_SAMPLE, SAMPLE_LABELS

LEROBOT_CHECK = Path(sys.prefix) / "lerobot-check"
STUBS = Path(__file__).resolve().parent / "lerobot_check" / "stubs"
READ = """
import json, sys
from lerobot.datasets.lerobot_dataset import LeRobotDataset
dataset = LeRobotDataset("local/check", root=sys.argv[1])
rows = [dataset[int(i)] for i in sys.argv[2:]]
print(json.dumps({
    "episodes": dataset.num_episodes, "frames": len(dataset), "fps": dataset.fps,
    "rows": [{key: (value.tolist() if hasattr(value, "tolist") else value) for key, value in row.items()} for row in rows],
}))
"""


def read_with_lerobot(root: Path, *indices: int) -> dict:
    if not (LEROBOT_CHECK / "lerobot").is_dir():
        pytest.skip(f"LeRobot not installed in {LEROBOT_CHECK} (`make test` installs it)")
    with tempfile.TemporaryDirectory() as hf_home:  # its caches, never beside the dataset (the sample is in the repo)
        environment = {**os.environ, "PYTHONPATH": f"{STUBS}{os.pathsep}{LEROBOT_CHECK}", "HF_HUB_OFFLINE": "1",
                       "HF_HOME": hf_home}
        done = subprocess.run([sys.executable, "-c", READ, str(root), *map(str, indices)], capture_output=True,
                              text=True, env=environment, timeout=300)
    assert done.returncode == 0, done.stderr[-3000:]
    return json.loads(done.stdout.strip().splitlines()[-1])


def test_lerobot_loads_the_bundled_sample():
    read = read_with_lerobot(LEROBOT_SAMPLE, 0, 301)
    assert (read["episodes"], read["frames"], read["fps"]) == (len(SAMPLE_LABELS), 300 * len(SAMPLE_LABELS), 50)
    episodes = list(layout.iter_episodes(LEROBOT_SAMPLE, ["observation.state"]))
    np.testing.assert_allclose(read["rows"][1]["observation.state"], episodes[1].columns["observation.state"][1], rtol=1e-6)
    assert read["rows"][1]["task"] == "trot backward slowly" and read["rows"][1]["frame_index"] == 1


def test_lerobot_loads_an_export_of_retargeted_motions(lerobot_retargeted, tmp_path):
    out = tmp_path / "export"
    export_motions(lerobot_retargeted, "solo8", out)
    read = read_with_lerobot(out, 650)
    assert (read["episodes"], read["frames"]) == (len(SAMPLE_LABELS), 300 * len(SAMPLE_LABELS))
    (episode,) = [e for e in layout.iter_episodes(out, ["action", "observation.base_quat"]) if e.task == read["rows"][0]["task"]]
    np.testing.assert_allclose(read["rows"][0]["action"], episode.columns["action"][50])
    np.testing.assert_allclose(read["rows"][0]["observation.base_quat"], episode.columns["observation.base_quat"][50])
