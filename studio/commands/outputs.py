"""Output files and folders of the commands, checked before the work they record starts.

A run of minutes that ends on a traceback because ``-o`` names a missing folder, a folder, or a
read-only place loses the run; these checks say so in one line (UsageError, exit 2) first.
"""

from __future__ import annotations

import os
import pathlib


def _why(path: pathlib.Path) -> str | None:
    """Why a file cannot be written at ``path`` (None: it can, as far as can be told)."""
    if path.is_dir():
        return "it is a folder"
    if path.exists():
        return None if os.access(path, os.W_OK) else "it is not writable"
    parent = path.parent if str(path.parent) else pathlib.Path(".")
    if not parent.is_dir():
        return f"folder {parent} does not exist"
    if not os.access(parent, os.W_OK | os.X_OK):
        return f"folder {parent} is not writable"
    return None


def writable_file(path: str | os.PathLike[str] | None, option: str) -> pathlib.Path | None:
    """``path`` as a Path once a file can be written there (None stays None), else UsageError
    naming ``option``."""
    from studio.cli import UsageError

    if path is None:
        return None
    p = pathlib.Path(path)
    why = _why(p)
    if why is not None:
        raise UsageError(f"{option} {p}: cannot write there: {why}")
    return p


def writable_folder(path: str | os.PathLike[str], option: str) -> pathlib.Path:
    """Folder ``path``, made with its parents if missing, once files can be written in it,
    else UsageError naming ``option``."""
    from studio.cli import UsageError

    p = pathlib.Path(path)
    try:
        p.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise UsageError(f"{option} {p}: cannot create it: {exc.strerror or exc}") from None
    if not os.access(p, os.W_OK | os.X_OK):
        raise UsageError(f"{option} {p}: cannot write there: it is not writable")
    return p


def write_text(path: str | os.PathLike[str], text: str, option: str) -> None:
    """``text`` into ``path``, an OSError (disk full, a folder that went away) a UsageError."""
    from studio.cli import UsageError

    try:
        pathlib.Path(path).write_text(text, encoding="utf-8")
    except OSError as exc:
        raise UsageError(f"{option} {path}: cannot write it: {exc.strerror or exc}") from None
