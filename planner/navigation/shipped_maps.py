"""The templates' approach maps shipped in web_assets/maps/, so that a fresh install's first
assembly of a template (the studio's first look, the sofa's three covers) does not spend its
first minutes searching them.

One file per metamodule type, ``approach-TYPE.npz.xz``: every map the project's own code
searches for the templates' buildable recipes (planner.worlds.prepare), each under the name of
its disk cache entry (planner.navigation.seeds: a hash of the map's whole key, kinematics and
map constants included, so a map of other kinematics or another search is never used).
The maps are int16 rows (steps: end, rotation, i, j, k, distance; configurations: end, rotation,
i, j, k and the representatives, -1 where a pose has fewer), with each map's first row; xz keeps
876 maps (1.2 million poses) in 2.3 MB, loaded in about 0.2 s. web_assets/maps/manifest.json
holds the sha256 of each file's arrays (planner.geometry.shipped.arrays_hash); a file that does
not hash to it is ignored and its maps searched as before. Only SRZ, the studio's default type,
is shipped (the other types search theirs on first use).

    python -m planner.navigation.shipped_maps [TYPE ...] [--add]

The file also holds the maps of the template reshapes `roombots reshape` and the benchmark run
(planner.worlds.prepare.RESHAPE_PAIRS), so that a fresh install's bench -> sofa plans in
seconds, not in the 37 min its covers' map searches take. ``--add`` keeps the shipped maps and
searches only the missing ones.
"""

from __future__ import annotations

import contextlib
import functools
import io
import json
import lzma
import os
import pathlib
import pickle
import sys
import tempfile
from collections.abc import Iterator
from typing import Any

import numpy as np

from planner.geometry.shipped import arrays_hash, stable_zip

SHIPPED_DIR = pathlib.Path(__file__).resolve().parents[2] / "web_assets" / "maps"
MANIFEST = SHIPPED_DIR / "manifest.json"
SHIPPED_TYPES = ("SRZ",)
WIDTH = 9
"""Columns of a configurations row: the pose (5) and up to 4 representatives."""

Pose = tuple[int, int, tuple[int, int, int]]

_reading = True
"""False while build() searches the maps it ships."""


def shipped_map(type_name: str, name: str) -> tuple[dict[Pose, int], dict[Pose, tuple]] | None:
    """The shipped map ``name`` (its disk cache entry's name) of ``type_name``: (steps,
    configs) as planner.navigation.seeds stores them; None when none is shipped."""
    archive = _archive(type_name) if _reading else None
    if not archive or name not in archive["index"]:
        return None
    k = archive["index"][name]
    at_s, at_c = archive["steps_at"], archive["configs_at"]
    rows_s = archive["steps"][at_s[k] : at_s[k + 1]].tolist()
    rows_c = archive["configs"][at_c[k] : at_c[k + 1]].tolist()
    steps = {(r[0], r[1], (r[2], r[3], r[4])): r[5] for r in rows_s}
    configs = {(r[0], r[1], (r[2], r[3], r[4])): tuple(v for v in r[5:] if v >= 0) for r in rows_c}
    return steps, configs


def shipped_file(type_name: str) -> pathlib.Path:
    """The shipped maps' file of ``type_name`` (it may not exist)."""
    return SHIPPED_DIR / f"approach-{type_name}.npz.xz"


def forget_shipped() -> None:
    """Read the shipped files again on next use (they are read once per process)."""
    _archive.cache_clear()


@contextlib.contextmanager
def searching_anew() -> Iterator[None]:
    """Inside, no shipped map is taken: every map missing from the disk cache is searched."""
    global _reading
    _reading = False
    try:
        yield
    finally:
        _reading = True


@functools.cache
def _archive(type_name: str) -> dict[str, Any]:
    path = shipped_file(type_name)
    try:
        want = json.loads(MANIFEST.read_text()).get(path.name)
        blob = lzma.decompress(path.read_bytes())
        with np.load(io.BytesIO(blob), allow_pickle=False) as z:
            arrays = {k: z[k] for k in z.files}
    except (OSError, ValueError, EOFError, lzma.LZMAError):
        return {}
    if want is None or arrays_hash(arrays) != want:
        return {}
    names = arrays.pop("names").tolist()
    return {**arrays, "index": {n: k for k, n in enumerate(names)}}


def _arrays(maps: dict[str, tuple[dict, dict]]) -> dict[str, np.ndarray]:
    names = sorted(maps)
    steps, configs = [], []
    for n in names:
        s, c = maps[n]
        steps.append(np.array(sorted([e, r, *p, d] for (e, r, p), d in s.items()), np.int64))
        rows = sorted([e, r, *p, *v] for (e, r, p), v in c.items())
        configs.append(np.array([row + [-1] * (WIDTH - len(row)) for row in rows], np.int64))
    for rows in (steps, configs):
        if any(len(a) and np.abs(a).max() > np.iinfo(np.int16).max for a in rows):
            raise ValueError("a map value does not fit the shipped file's int16 rows")
    return {
        "names": np.array(names),
        "steps": np.concatenate([a.reshape(-1, 6) for a in steps]).astype(np.int16),
        "configs": np.concatenate([a.reshape(-1, WIDTH) for a in configs]).astype(np.int16),
        "steps_at": np.cumsum([0] + [len(a) for a in steps]),
        "configs_at": np.cumsum([0] + [len(a) for a in configs]),
    }


def build(type_name: str, anew: bool = True) -> int:
    """Search every map of the templates' buildable recipes and of their shipped reshapes
    (planner.worlds.prepare.RESHAPE_PAIRS) into an empty cache and write them as the shipped
    file of ``type_name``; the number of maps. ``anew``: no shipped map is read (every map
    searched); False: the shipped ones are taken and only the others searched (the same maps,
    sooner, as long as the shipped file is current: test_shipped_maps checks it is)."""
    from planner.worlds.prepare import prepare, prepare_reshapes

    def say(name: str, done: int, total: int, seconds: float) -> None:
        print(f"  {name} ({done}/{total}): {seconds:.0f} s", flush=True)

    old = os.environ.get("ROOMBOTS_CACHE")
    with tempfile.TemporaryDirectory(prefix="roombots-maps-") as tmp:
        os.environ["ROOMBOTS_CACHE"] = tmp
        try:
            with searching_anew() if anew else contextlib.nullcontext():
                prepare(type_name, progress=say)
                prepare_reshapes(type_name, progress=say, workers=2)
        finally:
            if old is None:
                os.environ.pop("ROOMBOTS_CACHE", None)
            else:
                os.environ["ROOMBOTS_CACHE"] = old
        maps = {}
        for pkl in sorted((pathlib.Path(tmp) / "approach").glob("*.pkl")):
            with open(pkl, "rb") as f:
                maps[pkl.stem] = pickle.load(f)
    arrays = _arrays(maps)
    buf = io.BytesIO()
    np.savez(buf, **arrays)  # type: ignore[arg-type]
    SHIPPED_DIR.mkdir(parents=True, exist_ok=True)
    path = shipped_file(type_name)
    path.write_bytes(lzma.compress(stable_zip(buf.getvalue()), preset=9 | lzma.PRESET_EXTREME))
    manifest = json.loads(MANIFEST.read_text()) if MANIFEST.exists() else {}
    manifest[path.name] = arrays_hash(arrays)
    MANIFEST.write_text(json.dumps(manifest, indent=1, sort_keys=True) + "\n")
    forget_shipped()
    return len(maps)


def main(argv: list[str] | None = None) -> int:
    args = list(sys.argv[1:] if argv is None else argv)
    anew = "--add" not in args
    for type_name in [a for a in args if a != "--add"] or SHIPPED_TYPES:
        print(f"{type_name}: {build(type_name, anew)} maps", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
