"""Precomputed one-time tables shipped in web_assets/tables/: each type's cloud table and
open-floor step table, so that a fresh install does not spend its first minute building them.

Each file is the table as planner.geometry.clouds and planner.navigation.floor_steps build it,
gzip-compressed (mtime 0, so the same arrays give the same file) under the same name as its disk
cache entry (the kinematics key in the name: a table of other kinematics is never used).
web_assets/tables/manifest.json holds the sha256 of every table's arrays; a shipped table whose
arrays do not hash to it is ignored and the table built as before. `python -m
planner.geometry.shipped [--from-cache]` rebuilds every file and the manifest with the project's
own code (or from the disk cache it filled).
"""

from __future__ import annotations

import gzip
import hashlib
import io
import json
import pathlib
import sys

import numpy as np

SHIPPED_DIR = pathlib.Path(__file__).resolve().parents[2] / "web_assets" / "tables"
MANIFEST = SHIPPED_DIR / "manifest.json"
CLOUD_PARTS = ("indptr", "cells", "self")


def arrays_hash(arrays: dict[str, np.ndarray]) -> str:
    """sha256 over the arrays' names, dtypes, shapes and bytes, in name order."""
    h = hashlib.sha256()
    for name in sorted(arrays):
        a = np.ascontiguousarray(arrays[name])
        h.update(f"{name}:{a.dtype.str}:{a.shape};".encode())
        h.update(a.tobytes())
    return h.hexdigest()


def _manifest() -> dict[str, str]:
    try:
        return json.loads(MANIFEST.read_text())
    except (OSError, ValueError):
        return {}


def _write(name: str, arrays: dict[str, np.ndarray]) -> str:
    buf = io.BytesIO()
    np.savez(buf, **{k: arrays[k] for k in sorted(arrays)})  # type: ignore[arg-type]
    path = SHIPPED_DIR / f"{name}.npz.gz"
    with open(path, "wb") as raw, gzip.GzipFile(fileobj=raw, mode="wb", mtime=0) as f:
        f.write(stable_zip(buf.getvalue()))
    return arrays_hash(arrays)


def stable_zip(blob: bytes) -> bytes:
    """The .npz zip with every member's timestamp set to 1980-01-01 (numpy writes the time)."""
    import zipfile

    src = zipfile.ZipFile(io.BytesIO(blob))
    out = io.BytesIO()
    with zipfile.ZipFile(out, "w", zipfile.ZIP_STORED) as dst:
        for info in sorted(src.infolist(), key=lambda i: i.filename):
            dst.writestr(zipfile.ZipInfo(info.filename, (1980, 1, 1, 0, 0, 0)), src.read(info))
    return out.getvalue()


def load(name: str) -> dict[str, np.ndarray] | None:
    """The shipped table ``name`` (its cache entry's name), checked against the manifest;
    None when there is none or it does not check."""
    want = _manifest().get(name)
    path = SHIPPED_DIR / f"{name}.npz.gz"
    if want is None or not path.exists():
        return None
    try:
        with gzip.open(path, "rb") as f:
            blob = f.read()
        with np.load(io.BytesIO(blob), allow_pickle=False) as z:
            arrays = {k: z[k] for k in z.files}
    except (OSError, ValueError, EOFError):
        return None
    return arrays if arrays_hash(arrays) == want else None


def cloud_parts(name: str) -> dict[int, tuple[np.ndarray, np.ndarray, np.ndarray]] | None:
    """A shipped cloud table as clouds._save takes it: end -> (indptr, cells, self_hit)."""
    arrays = load(name)
    if arrays is None:
        return None
    try:
        return {e: tuple(arrays[f"{p}{e}"] for p in CLOUD_PARTS) for e in (0, 1)}  # type: ignore[misc]
    except KeyError:
        return None


def build_all(from_cache: bool = False) -> dict[str, str]:
    """Every type's cloud and floor step table, built by the project's code (``from_cache``:
    read from the disk cache that code filled, where it holds them), written to SHIPPED_DIR
    with the manifest; name -> hash."""
    from planner.geometry.clouds import build_end, table_path
    from planner.geometry.kinematics import FOOT, HEAD
    from planner.geometry.metamodule import TYPE_NAMES
    from planner.navigation.floor_steps import floor_base, floor_path

    SHIPPED_DIR.mkdir(parents=True, exist_ok=True)
    out: dict[str, str] = {}
    for t in TYPE_NAMES:
        arrays: dict[str, np.ndarray] = {}
        cached = table_path(t)
        for e in (FOOT, HEAD):
            if from_cache and (cached / "done").exists():
                parts = tuple(np.load(cached / f"{p}{e}.npy") for p in CLOUD_PARTS)
            else:
                parts = build_end(t, e)
            for part, a in zip(CLOUD_PARTS, parts, strict=True):
                arrays[f"{part}{e}"] = a
        out[cached.name] = _write(cached.name, arrays)
        floor = pathlib.Path(floor_path(t))
        base = np.load(floor) if from_cache and floor.exists() else floor_base(t)
        out[floor.stem] = _write(floor.stem, {"steps": base})
        print(f"built {t}", flush=True)
    MANIFEST.write_text(json.dumps(out, indent=1, sort_keys=True) + "\n")
    return out


if __name__ == "__main__":
    build_all(from_cache="--from-cache" in sys.argv[1:])
    sys.exit(0)
