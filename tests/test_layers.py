"""The import graph: every module imports only from layers below its own, functions' deferred imports included."""

from __future__ import annotations

import ast
from pathlib import Path

PACKAGE = Path(__file__).resolve().parents[1] / "robomimic_xfer"
# lowest first; a top-level module or subpackage of robomimic_xfer may import only from layers before its own
LAYERS = [
    {"__init__", "errors"},
    {"inside", "strict_numbers", "atomic"},
    {"canonical", "quaternion", "yaml_config", "shipped", "paths", "quiet_tensorflow", "lerobot_layout", "extras"},
    {"motion", "run_dir", "lerobot_fields"},
    {"store"},
    {"loaders"},
    {"export", "robots"},
    {"sim"},
    {"retarget"},
    {"evaluate"},
    {"viz"},
    {"train"},
    {"bench"},
    {"cli"},
    {"__main__"},
]
LAYER = {name: index for index, names in enumerate(LAYERS) for name in names}


def top_level(parts: list[str]) -> str:
    return parts[1] if len(parts) > 1 else "__init__"


def imports_between_top_levels() -> set[tuple[str, str]]:
    edges = set()
    for path in PACKAGE.rglob("*.py"):
        module = list(path.with_suffix("").relative_to(PACKAGE.parent).parts)
        package = module[:-1]  # the package a relative import starts from (an __init__'s own package too)
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ImportFrom) and node.level:
                target = package[: len(package) - node.level + 1] + (node.module.split(".") if node.module else [])
            elif isinstance(node, (ast.Import, ast.ImportFrom)):
                names = [node.module] if isinstance(node, ast.ImportFrom) else [alias.name for alias in node.names]
                target = next((name.split(".") for name in names if name and name.split(".")[0] == "robomimic_xfer"), None)
                if target is None:
                    continue
            else:
                continue
            source, imported = top_level(module), top_level(target)
            if source != imported:
                edges.add((source, imported))
    return edges


def test_every_module_has_a_layer():
    names = {path.stem if path.parent == PACKAGE else path.relative_to(PACKAGE).parts[0] for path in PACKAGE.rglob("*.py")}
    assert names - set(LAYER) == set()


def test_no_module_imports_from_its_own_layer_or_above():
    edges = imports_between_top_levels()
    assert ("bench", "train") in edges and ("cli", "bench") in edges  # the graph is read at all
    upward = sorted(f"{source} imports {imported}" for source, imported in edges if LAYER[imported] >= LAYER[source])
    assert upward == []
