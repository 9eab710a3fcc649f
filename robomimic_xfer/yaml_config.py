"""Read YAML configuration files into pydantic models, with errors that name the file and the key.

Every file is read by ``read_yaml_mapping``: YAML's safe subset, a key given twice in one mapping refused. Every
schema derives from ``StrictModel``, whose values are strict: a boolean is never a number, text never a number or
a boolean (an integer may be a float).
"""

from __future__ import annotations

from collections.abc import Hashable
from pathlib import Path
from typing import TypeVar

import yaml
from pydantic import BaseModel, ConfigDict, Strict, ValidationError

from .errors import XferError

ModelT = TypeVar("ModelT", bound=BaseModel)


class StrictModel(BaseModel):
    """The base of every configuration schema: unknown keys are errors, values are frozen and strict (no boolean
    or text read as a number, no text as a boolean), every number is finite."""

    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False, strict=True)


FROM_LIST = Strict(False)  # on a tuple field (``Annotated[tuple[...], FROM_LIST]``): it takes a YAML list; its items stay strict


class ConfigError(XferError):
    """A configuration file that is missing, not YAML, or does not match its schema."""


def describe_validation_error(path: Path, exc: ValidationError) -> str:
    """One line per problem: ``file: key.sub.key: what was expected``."""
    lines = []
    for error in exc.errors():
        key = ".".join(str(part) for part in error["loc"]) or "(top level)"
        message = error["msg"]
        if error["type"] == "extra_forbidden":
            message = "unknown key"
        lines.append(f"{path}: {key}: {message}")
    return "\n".join(lines)


def load_yaml_model(path: Path, model: type[ModelT]) -> ModelT:
    """Parse ``path`` as YAML and validate it against ``model``."""
    return validate_yaml_content(path, read_yaml_mapping(path), model)


class _DuplicateKey(Exception):
    def __init__(self, key, first: yaml.Mark, second: yaml.Mark):
        super().__init__(f"key {key!r} given twice, on lines {first.line + 1} and {second.line + 1}; expected each key once")


class _UniqueKeyLoader(yaml.SafeLoader):
    """YAML's safe subset, with a key given twice in one mapping refused (PyYAML keeps the last silently)."""

    def construct_mapping(self, node: yaml.MappingNode, deep: bool = False) -> dict:
        seen: dict = {}
        for key_node, _ in node.value:
            if key_node.tag == "tag:yaml.org,2002:merge":  # ``<<: *base`` brings keys that this mapping may override
                continue
            key = self.construct_object(key_node, deep=True)
            if isinstance(key, Hashable) and key in seen:
                raise _DuplicateKey(key, seen[key], key_node.start_mark)
            if isinstance(key, Hashable):
                seen[key] = key_node.start_mark
        return super().construct_mapping(node, deep)


def _safe_unique_load(text: str):
    """``text`` parsed by ``_UniqueKeyLoader`` (YAML's safe subset: what ``yaml.safe_load`` reads, keys once)."""
    loader = _UniqueKeyLoader(text)
    try:
        return loader.get_single_data()
    finally:
        loader.dispose()


def read_yaml_mapping(path: Path) -> dict:
    """The top-level mapping of the YAML file ``path``; an unreadable file, a key given twice or another top level
    is an error naming it."""
    try:
        content = _safe_unique_load(path.read_text())
    except OSError as exc:
        raise ConfigError(f"{path}: cannot read ({exc.strerror or exc})") from exc
    except _DuplicateKey as exc:
        raise ConfigError(f"{path}: {exc}") from exc
    except yaml.YAMLError as exc:
        raise ConfigError(f"{path}: not valid YAML ({exc})") from exc
    if not isinstance(content, dict):
        raise ConfigError(f"{path}: expected a mapping of keys to values at the top level")
    return content


def validate_yaml_content(path: Path, content: dict, model: type[ModelT]) -> ModelT:
    """``content`` (read from ``path``) validated against ``model``; errors name the file and the key."""
    try:
        return model.model_validate(content)
    except ValidationError as exc:
        raise ConfigError(describe_validation_error(path, exc)) from exc


def merged(base: dict, changes: dict) -> dict:
    """``base`` with ``changes`` laid over it: mappings merged key by key, anything else replaced."""
    result = dict(base)
    for key, value in changes.items():
        result[key] = merged(result[key], value) if isinstance(value, dict) and isinstance(result.get(key), dict) else value
    return result


def shipped_names(folder: Path) -> list[str]:
    """The names (file stems) of the YAML files shipped in ``folder``."""
    return sorted(path.stem for path in folder.glob("*.yaml"))


def shipped_or_path(name_or_path: str | Path, folder: Path, kind: str) -> Path:
    """``folder/<name>.yaml`` for a shipped name, else the YAML path given; an unknown name lists the shipped ones."""
    path = Path(name_or_path)
    if path.suffix in (".yaml", ".yml"):
        return path
    path = folder / f"{name_or_path}.yaml"
    if not path.is_file():
        raise ConfigError(f"no {kind} {str(name_or_path)!r}; shipped {kind}s: {', '.join(shipped_names(folder))} (or give a YAML path)")
    return path
