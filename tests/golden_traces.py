"""Golden traces: the transitions of a fixed set of assemblies, kept as files so that a change
meant to leave behaviour alone can prove it did.

A case is a stored recipe (so the recipe solver's own changes do not show here), a world, a
strategy and a seed. ``make test`` checks LATTICE_CASES and MUJOCO_CASES (tests/test_golden_traces.py);
EXTENDED_CASES are two more templates whose approach maps cost about 90 s to build in a fresh
cache, so they are checked by hand before a refactor of the assembly path lands:

    python -m tests.golden_traces            # check every case, extended ones included
    python -m tests.golden_traces --write    # rewrite every file (only after a change meant to
                                             # alter behaviour; say so in the commit)
"""

from __future__ import annotations

import json
import pathlib
import sys

GOLDEN = pathlib.Path(__file__).resolve().parent / "golden" / "traces"

LATTICE_CASES = [
    ("cube16", "PER", "reserve", 0),
    ("cube16", "SRZ", "greedy", 1),
    ("cube16", "PAR", "slope", 2),
    ("cube16", "SRS", "step", 0),
    ("chair", "SRZ", "reserve", 3),
]
EXTENDED_CASES = [
    ("stool", "SRS", "reserve", 0),
    ("bench", "PER", "reserve", 1),
]
MUJOCO_CASES = [
    ("cube16", "SRZ", "reserve", 0),
]


def case_name(world: str, template: str, type_name: str, strategy: str, seed: int) -> str:
    return f"{world}-{template}-{type_name}-{strategy}-{seed}"


def _recipe(template: str, type_name: str):
    from planner.io.formats import load_json_file, recipe_from_json, recipe_to_json, save_json_file

    path = GOLDEN / f"recipe-{template}-{type_name}.json"
    if not path.exists():
        from planner.io.templates import load_template
        from planner.recipes.solver import solve_recipe

        name, cells = load_template(template)
        save_json_file(path, recipe_to_json(solve_recipe(cells, type_name, 60.0, name)))
    return recipe_from_json(load_json_file(path))


def _transitions(trace: list) -> list[list]:
    """What the golden files keep of each TransitionRecord: who, what, from where, when."""
    return [
        [t.metamodule, t.kind, t.target, t.start, t.t_start, t.t_end, t.collided] for t in trace
    ]


def lattice_trace(template: str, type_name: str, strategy: str, seed: int) -> dict:
    from planner.worlds.assemble import run_assembly

    r = run_assembly(_recipe(template, type_name), strategy, seed=seed)
    return {
        "result": {k: v for k, v in r.as_json().items() if k != "wall_time_s"},
        "trace": _transitions(r.trace),
    }


def mujoco_trace(template: str, type_name: str, strategy: str, seed: int) -> dict:
    from sim.assembly.world import run_mujoco_assembly

    r = run_mujoco_assembly(_recipe(template, type_name), strategy, seed=seed)
    out = r.as_json()
    for k in ("wall_time_s", "real_time_factor", "physics_wall_s"):
        out.pop(k, None)
    return {
        "result": out,
        "trace": _transitions(r.trace),
        "events": r.events,
    }


def compute(world: str, case: tuple) -> dict:
    return (lattice_trace if world == "lattice" else mujoco_trace)(*case)


def load(world: str, case: tuple) -> dict:
    return json.loads((GOLDEN / f"{case_name(world, *case)}.json").read_text())


def normalised(obj: dict) -> dict:
    """What a trace is once written as JSON and read back (tuples become lists)."""
    return json.loads(json.dumps(obj))


def cases() -> list[tuple[str, tuple]]:
    """Every (world, case), extended ones included."""
    lattice = [("lattice", c) for c in LATTICE_CASES + EXTENDED_CASES]
    return lattice + [("mujoco", c) for c in MUJOCO_CASES]


def differs(world: str, case: tuple) -> list[str]:
    """What of a case's result, trace or events is not as stored (empty when identical)."""
    got, want = normalised(compute(world, case)), load(world, case)
    return [key for key in ("result", "trace", "events") if got.get(key) != want.get(key)]


def main(argv: list[str]) -> int:
    write = "--write" in argv
    bad = 0
    for world, case in cases():
        path = GOLDEN / f"{case_name(world, *case)}.json"
        if write:
            path.write_text(json.dumps(compute(world, case), separators=(",", ":")) + "\n")
            print(path.name, path.stat().st_size, "bytes")
            continue
        diff = differs(world, case)
        bad += bool(diff)
        print(f"{path.name}: {'differs in ' + ', '.join(diff) if diff else 'identical'}")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
