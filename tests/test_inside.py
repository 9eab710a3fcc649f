"""A path read from a file stays inside its folder: ``..``, absolute paths and links out are refused, URLs as text."""

from __future__ import annotations

import pytest

from robomimic_xfer.errors import BadInputError
from robomimic_xfer.inside import path_inside


def test_a_path_inside_its_folder_is_returned(tmp_path):
    (tmp_path / "data").mkdir()
    (tmp_path / "data" / "link").symlink_to(tmp_path / "data")
    for relative in ("x.parquet", "data/../y.parquet", "data/link/z.parquet"):
        assert path_inside(tmp_path, tmp_path / relative, "info.json", "data_path", "dataset folder") == tmp_path / relative
    assert path_inside("gs://bucket/ds/0.1.0", "gs://bucket/ds/0.1.0/a/shard-0", "dataset_info.json", "a shard", "RLDS dataset folder")


@pytest.mark.parametrize("relative", ["../x.parquet", "data/../../x.parquet", "/etc/passwd", "out/x.parquet"])
def test_a_path_out_of_its_folder_is_refused_naming_the_file_key_and_path(tmp_path, relative):
    root = tmp_path / "root"
    root.mkdir()
    (root / "out").symlink_to(tmp_path)
    with pytest.raises(BadInputError, match=r"^info.json: data_path 'v' leads outside the dataset folder \(.* is not inside .*root\)$"):
        path_inside(root, root / relative, "info.json", "data_path 'v'", "dataset folder")


@pytest.mark.parametrize("shard", ["gs://bucket/ds/0.1.0/../../other/shard-0", "gs://bucket/ds/0.1.0-evil/shard-0", "gs://other/shard-0"])
def test_a_url_out_of_its_folder_is_refused(shard):
    with pytest.raises(BadInputError, match="leads outside the RLDS dataset folder"):
        path_inside("gs://bucket/ds/0.1.0", shard, "dataset_info.json", "a shard", "RLDS dataset folder")
