"""Checks the size rules of docs/architecture.md: no module in planner/, sim/, studio/ over
MAX_MODULE lines, no function over MAX_FUNCTION lines. Prints each offender; exit 1 if any."""

from __future__ import annotations

import ast
import pathlib
import sys

MAX_MODULE = 500
MAX_FUNCTION = 80
PACKAGES = ("planner", "sim", "studio")


def offenders(root: pathlib.Path) -> list[str]:
    out = []
    for pkg in PACKAGES:
        for path in sorted((root / pkg).rglob("*.py")):
            text = path.read_text()
            rel = path.relative_to(root)
            n = len(text.splitlines())
            if n > MAX_MODULE:
                out.append(f"{rel}: {n} lines (at most {MAX_MODULE})")
            for node in ast.walk(ast.parse(text)):
                if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                    length = (node.end_lineno or node.lineno) - node.lineno + 1
                    if length > MAX_FUNCTION:
                        out.append(
                            f"{rel}:{node.lineno} {node.name}: {length} lines (at most {MAX_FUNCTION})"
                        )
    return out


def main() -> int:
    found = offenders(pathlib.Path(__file__).resolve().parents[1])
    print("\n".join(found) or "sizes ok")
    return 1 if found else 0


if __name__ == "__main__":
    sys.exit(main())
