"""Build the bundled SayTap sample: a small RLDS directory made from the real SayTap excerpts.

Reads every 300-row CSV window in ``../shared/data/saytap_go1_excerpts`` (real Go1 data from the Open
X-Embodiment SayTap dataset, CC-BY-4.0) and writes each as one episode of an RLDS dataset with the
exact feature spec of ``utokyo_saytap_converted_externally_to_rlds`` 0.1.0, so that ``xfer ingest`` reads the
sample through the same tensorflow-datasets code path as the real bucket.

Usage: ``python datasets/build_saytap_sample.py [--excerpts DIR] [--features FEATURES_JSON] [--out DIR]``
"""

from __future__ import annotations

import argparse
import json
import shutil
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
SHARED = HERE.parent.parent / "shared" / "data"
DATASET_NAME = "utokyo_saytap_converted_externally_to_rlds"
VERSION = "0.1.0"
EPISODES = {  # excerpt file -> the episode's language instruction, in episode order (the first three were the sample's first)
    "trot_forward_slowly.csv": "trot forward slowly",
    "trot_backward_slowly.csv": "trot backward slowly",
    "bound_forward_slowly.csv": "bound forward slowly",
    "pace_forward_slowly.csv": "move forward slowly in pacing gait",
    "pace_backward_slowly.csv": "move backward slowly in pacing gait",
    "pace_backward_fast.csv": "move backward fast in pacing gait",
    "trot_in_place.csv": "trot in place",
    "raise_front_right_leg.csv": "raise your front right leg",
}
JOINT_POS = slice(6, 18)
SHARDS = 2


def episode_from_excerpt(csv_path: Path, instruction: str) -> dict:
    """One RLDS episode: the real 30-column state, every other field filled as the sample README says."""
    state = np.zeros((0, 30), np.float32)
    if csv_path.stat().st_size:
        state = np.loadtxt(csv_path, delimiter=",", dtype=np.float32, ndmin=2)
    n = len(state)
    joint_pos = state[:, JOINT_POS]
    action = np.concatenate([joint_pos[1:], joint_pos[-1:]])  # filled: next recorded joint offsets
    prev_act = np.concatenate([np.zeros((1, 12), np.float32), action[:-1]])
    blank = np.zeros((64, 64, 3), np.uint8)
    steps = []
    for i in range(n):
        steps.append(
            {
                "action": action[i],
                "discount": np.float32(1.0),
                "is_first": i == 0,
                "is_last": i == n - 1,
                "is_terminal": i == n - 1,
                "language_embedding": np.zeros(512, np.float32),
                "language_instruction": instruction,
                "observation": {
                    "state": state[i],
                    "proj_grav_vec": np.array([0.0, 0.0, -1.0], np.float32),
                    "desired_vel": np.zeros(3, np.float32),
                    "prev_act": prev_act[i],
                    "desired_pattern": np.ones((4, 5), bool),
                    "image": blank,
                    "wrist_image": blank,
                },
                "reward": np.float32(0.0),
            }
        )
    return {"steps": steps, "episode_metadata": {"file_path": f"saytap_go1_excerpts/{csv_path.name}"}}


def build(excerpts: Path, features_json: Path, out: Path, episodes: dict[str, str] = EPISODES) -> Path:
    """Write the sample RLDS dataset under ``out`` (one episode per excerpt file) and return its version directory.
    An excerpt in the folder that ``episodes`` does not name is an error, so the sample holds the whole folder."""
    import tensorflow_datasets as tfds

    unnamed = sorted({path.name for path in excerpts.glob("*.csv")} - set(episodes))
    if unnamed:
        raise SystemExit(f"{excerpts}: excerpts without a language instruction in EPISODES: {', '.join(unnamed)}")

    features = tfds.features.FeatureConnector.from_json(json.loads(features_json.read_text()))
    examples = [episode_from_excerpt(excerpts / name, text) for name, text in episodes.items()]

    class UtokyoSaytapConvertedExternallyToRlds(tfds.core.GeneratorBasedBuilder):
        """The SayTap sample, with the real dataset's name, version and features."""

        VERSION = tfds.core.Version(VERSION)

        def _info(self):
            return tfds.core.DatasetInfo(
                builder=self,
                features=features,
                disable_shuffling=True,
                description="Bundled sample of the SayTap dataset (see datasets/saytap_sample/README.md).",
                homepage="https://saytap.github.io",
                license="CC-BY-4.0",
            )

        def _split_generators(self, dl_manager):
            return {"train": self._generate_examples()}

        def _generate_examples(self):
            for index, episode in enumerate(examples):
                yield index, episode

    UtokyoSaytapConvertedExternallyToRlds.name = DATASET_NAME
    staging = out.with_name(out.name + ".building")
    shutil.rmtree(staging, ignore_errors=True)
    builder = UtokyoSaytapConvertedExternallyToRlds(data_dir=str(staging))
    # two shards: each stays under the repository's 5 MB a file (a blank 512-float language embedding per step is most of it)
    builder.download_and_prepare(download_config=tfds.download.DownloadConfig(max_examples_per_split=None, num_shards=SHARDS))
    built = staging / DATASET_NAME / VERSION
    target = out / DATASET_NAME / VERSION
    shutil.rmtree(target, ignore_errors=True)
    target.parent.mkdir(parents=True, exist_ok=True)
    shutil.move(str(built), str(target))
    shutil.rmtree(staging, ignore_errors=True)
    return target


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--excerpts", type=Path, default=SHARED / "saytap_go1_excerpts")
    parser.add_argument("--features", type=Path, default=SHARED / "saytap_oxe_metadata" / "1.0.0" / "features.json")
    parser.add_argument("--out", type=Path, default=HERE / "saytap_sample")
    args = parser.parse_args()
    print(build(args.excerpts, args.features, args.out))


if __name__ == "__main__":
    main()
