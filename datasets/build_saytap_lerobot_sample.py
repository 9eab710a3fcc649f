"""Build the bundled SayTap sample in LeRobot layout (v3.0) from the bundled RLDS sample.

The Hugging Face Hub publishes SayTap as the LeRobot dataset ``lerobot/utokyo_saytap``: ``observation.state`` is
the same 30 recorded values as RLDS ``steps/observation/state``, ``action`` the 12 action values, and each
episode's task its language instruction. This script writes every episode of the bundled RLDS sample that way
(without the camera images, which the sample fills with blanks), so ``xfer ingest`` of either copy stores the
same motions.

Usage: ``python datasets/build_saytap_lerobot_sample.py [--rlds DIR] [--out DIR]``
"""

from __future__ import annotations

import argparse
import shutil
from pathlib import Path

import numpy as np

from robomimic_xfer import lerobot_layout as layout

HERE = Path(__file__).resolve().parent
RLDS_SAMPLE = HERE / "saytap_sample" / "utokyo_saytap_converted_externally_to_rlds" / "0.1.0"
OUT = HERE / "saytap_sample" / "lerobot" / "utokyo_saytap"
FEATURES = {
    "observation.state": layout.Feature("float32", 30),
    "action": layout.Feature("float32", 12),
}
README = """# Bundled sample: SayTap (Open X-Embodiment) Go1 episodes, in LeRobot layout (v3.0)

The episodes of `../../utokyo_saytap_converted_externally_to_rlds` (see `../../README.md` for what is real
and what is filled), written by `datasets/build_saytap_lerobot_sample.py` as the Hugging Face Hub's
`lerobot/utokyo_saytap` lays them out: `observation.state` (30 recorded values), `action` (12), the language
instruction as each episode's task; no camera images.

Attribution: Y. Tang, W. Yu, J. Tan, H. Zen, A. Faust, T. Harada, "SayTap: Language to Quadrupedal Locomotion",
arXiv 2306.07580, 2023, <https://saytap.github.io>. Licensed CC-BY-4.0 (`../../LICENSE`).
"""


def rlds_episodes(location: Path) -> list[layout.Episode]:
    """The RLDS sample's episodes: state, action and instruction, as recorded (float32)."""
    import tensorflow_datasets as tfds

    from robomimic_xfer.quiet_tensorflow import quiet_tensorflow

    quiet_tensorflow()
    episodes = []
    for record in tfds.builder_from_directory(str(location)).as_dataset(split="train"):
        steps = list(record["steps"].as_numpy_iterator())
        state = np.stack([step["observation"]["state"] for step in steps])
        action = np.stack([step["action"] for step in steps])
        task = steps[0]["language_instruction"].decode()
        episodes.append(layout.Episode(task=task, columns={"observation.state": state, "action": action}))
    return episodes


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--rlds", type=Path, default=RLDS_SAMPLE)
    parser.add_argument("--out", type=Path, default=OUT)
    args = parser.parse_args()
    fresh = args.out.with_name(args.out.name + ".new")  # written beside the old sample, which it then replaces
    shutil.rmtree(fresh, ignore_errors=True)
    count = layout.write_dataset(fresh, fps=50, robot_type="unitree_go1", features=FEATURES,
                                 episodes=rlds_episodes(args.rlds), extra_files={"README.md": README})
    shutil.rmtree(args.out, ignore_errors=True)
    fresh.rename(args.out)
    print(f"{args.out}: {count} episodes")


if __name__ == "__main__":
    main()
