"""The architecture's rules (docs/architecture.md), checked on the source: the dependency
direction between the layers, no module reaching into another package's private names (a
module may use its own package's), and the size rules."""

from __future__ import annotations

import ast
import pathlib

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[1]
FORBIDDEN = {
    "planner": ("mujoco", "viser", "fastapi", "uvicorn", "sim", "studio"),
    "sim": ("studio", "viser", "fastapi"),
}


def _sources(*tops: str) -> list[pathlib.Path]:
    return [p for top in tops for p in sorted((ROOT / top).rglob("*.py"))]


def _module_name(path: pathlib.Path) -> str:
    parts = list(path.relative_to(ROOT).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _imports(tree: ast.AST) -> list[tuple[int, str, list[str]]]:
    """(line, module, names) of every import in ``tree``, nested ones included."""
    out = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            out += [(node.lineno, a.name, []) for a in node.names]
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            out.append((node.lineno, node.module, [a.name for a in node.names]))
    return out


@pytest.mark.parametrize("layer", sorted(FORBIDDEN))
def test_a_layer_never_imports_what_it_must_not(layer):
    bad = []
    for path in _sources(layer):
        for line, module, _ in _imports(ast.parse(path.read_text())):
            if module.split(".")[0] in FORBIDDEN[layer]:
                bad.append(f"{path.relative_to(ROOT)}:{line} imports {module}")
    assert not bad, "\n".join(bad)


def test_no_module_imports_another_packages_private_names():
    bad = []
    for path in _sources("planner", "sim", "studio", "tests", "bench", "scripts"):
        package = _module_name(path).rpartition(".")[0]
        tree = ast.parse(path.read_text())
        for line, module, names in _imports(tree):
            if module.split(".")[0] not in OURS or _package(module) == package:
                continue
            for name in names:
                if _private(name):
                    bad.append(f"{path.relative_to(ROOT)}:{line} imports {module}.{name}")
        aliases = _module_aliases(tree)
        for node in ast.walk(tree):
            if (
                isinstance(node, ast.Attribute)
                and isinstance(node.value, ast.Name)
                and node.value.id in aliases
                and _private(node.attr)
                and aliases[node.value.id].rpartition(".")[0] != package
            ):
                name = f"{aliases[node.value.id]}.{node.attr}"
                bad.append(f"{path.relative_to(ROOT)}:{node.lineno} uses {name}")
    assert not bad, "\n".join(bad)


OURS = ("planner", "sim", "studio")


def _private(name: str) -> bool:
    return name.startswith("_") and not name.startswith("__")


def _package(module: str) -> str:
    """The package a module belongs to (itself when it is a package)."""
    base = ROOT.joinpath(*module.split("."))
    return module if (base / "__init__.py").exists() else module.rpartition(".")[0]


def _module_aliases(tree: ast.Module) -> dict[str, str]:
    """Names bound at module level to one of our modules, and the module each names."""
    out = {}
    for node in tree.body:
        if isinstance(node, ast.Import):
            for a in node.names:
                if a.name.split(".")[0] in OURS:
                    out[a.asname or a.name] = a.name
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            for a in node.names:
                full = f"{node.module}.{a.name}"
                if node.module.split(".")[0] in OURS and _is_module(full):
                    out[a.asname or a.name] = full
    return out


def _is_module(dotted: str) -> bool:
    base = ROOT.joinpath(*dotted.split("."))
    return base.with_suffix(".py").exists() or (base / "__init__.py").exists()


def test_modules_and_functions_keep_to_the_size_rules():
    import importlib.util

    spec = importlib.util.spec_from_file_location(
        "check_sizes", ROOT / "scripts" / "check_sizes.py"
    )
    assert spec is not None and spec.loader is not None
    check_sizes = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(check_sizes)
    found = check_sizes.offenders(ROOT)
    assert not found, "\n".join(found)
