"""The docs say what the code does: every CLI option, catalog column and card key is documented."""

from __future__ import annotations

from pathlib import Path

import pytest
import typer.main

from robomimic_xfer.cli import app
from robomimic_xfer.dataset_card import DatasetCard, JointMapping, RldsKeys
from robomimic_xfer.store.catalog import CATALOG_SCHEMA

DOCS = Path(__file__).resolve().parents[1] / "docs"
COMMANDS = typer.main.get_command(app).commands


@pytest.mark.parametrize("verb", sorted(COMMANDS))
def test_every_option_of_every_verb_is_in_the_cli_reference(verb):
    text = (DOCS / "cli.md").read_text()
    assert f"## `xfer {verb}`" in text
    section = text.split(f"## `xfer {verb}`", 1)[1].split("\n## ", 1)[0]
    options = [opt for param in COMMANDS[verb].params for opt in param.opts if opt.startswith("--")]
    assert options and all(f"`{option}" in section for option in options), options


def test_every_catalog_column_is_in_the_store_doc():
    text = (DOCS / "store.md").read_text()
    missing = [name for name in CATALOG_SCHEMA.names if f"| `{name}` |" not in text]
    assert not missing


def test_every_dataset_card_key_is_in_the_datasets_doc():
    text = (DOCS / "datasets.md").read_text()
    keys = [*DatasetCard.model_fields, *JointMapping.model_fields, *RldsKeys.model_fields]
    assert not [key for key in keys if f"`{key}`" not in text]
