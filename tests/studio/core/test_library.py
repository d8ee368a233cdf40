"""The SQLite design library: CRUD, persistence across restarts, concurrent writers."""

from __future__ import annotations

import multiprocessing as mp
import sqlite3
import threading

import pytest

from studio.core.library import Library, LibraryError, NotFound

CELLS = [[0, 0, 0], [1, 0, 0], [2, 0, 0], [3, 0, 0]]


def test_crud_and_restart(tmp_path):
    path = tmp_path / "sub" / "lib.sqlite3"
    lib = Library(path)
    d = lib.save("stool", CELLS, recipe={"version": 1}, places=[{"x": 2, "y": 3, "rot": 0}])
    assert d.id > 0 and d.cells == CELLS and d.recipe == {"version": 1}
    with pytest.raises(LibraryError, match="already exists"):
        lib.save("stool", CELLS)
    lib.save("chair", CELLS[:2])
    assert [x.name for x in lib.list()] == ["chair", "stool"]
    lib.rename(d.id, "tall stool")
    lib.add_gait(d.id, {"robot": "PER", "speed_cm_s": 11.0})
    # a new Library object on the same file (a restart) sees everything
    lib2 = Library(path)
    again = lib2.get(d.id)
    assert again.name == "tall stool"
    assert again.gaits == [{"robot": "PER", "speed_cm_s": 11.0}]
    assert again.places == [{"x": 2, "y": 3, "rot": 0}]
    lib2.delete(d.id)
    with pytest.raises(NotFound):
        lib2.get(d.id)
    with pytest.raises(NotFound):
        lib2.delete(d.id)
    with sqlite3.connect(path) as con:
        assert con.execute("PRAGMA journal_mode").fetchone()[0] == "wal"


def test_bad_input_changes_nothing(tmp_path):
    lib = Library(tmp_path / "lib.sqlite3")
    d = lib.save("a", CELLS)
    for bad in ("", "   ", 3, "x" * 500):
        with pytest.raises(LibraryError):
            lib.save(bad, CELLS)
    with pytest.raises(LibraryError, match=r"cells\[1\]"):
        lib.save("b", [[0, 0, 0], [1, 0]])
    with pytest.raises(LibraryError, match="JSON"):
        lib.save("c", CELLS, recipe={"x": float("nan")})
    with pytest.raises(LibraryError, match="unknown design field"):
        lib.update(d.id, colour="red")
    lib.save("other", CELLS)
    with pytest.raises(LibraryError, match="already exists"):
        lib.rename(d.id, "other")
    assert [x.name for x in lib.list()] == ["a", "other"]
    assert lib.get(d.id).name == "a"


def test_concurrent_threads(tmp_path):
    lib = Library(tmp_path / "lib.sqlite3")
    target = lib.save("shared", CELLS)
    errors: list[BaseException] = []

    def worker(n: int) -> None:
        try:
            for k in range(10):
                lib.save(f"t{n}-{k}", CELLS)
                lib.add_gait(target.id, {"n": n, "k": k})
        except BaseException as exc:  # noqa: BLE001 - collected for the assertion
            errors.append(exc)

    threads = [threading.Thread(target=worker, args=(n,)) for n in range(8)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert not errors
    assert len(lib.list()) == 81
    assert len(lib.get(target.id).gaits) == 80  # no lost update
    assert lib.integrity_ok()


def _proc_worker(path: str, n: int) -> None:
    lib = Library(path)
    shared = lib.find("shared")
    assert shared is not None
    for k in range(10):
        lib.save(f"p{n}-{k}", CELLS)
        lib.add_gait(shared.id, {"n": n, "k": k})


@pytest.mark.slow
def test_concurrent_processes(tmp_path):
    path = str(tmp_path / "lib.sqlite3")
    lib = Library(path)
    shared = lib.save("shared", CELLS)
    ctx = mp.get_context("spawn")
    procs = [ctx.Process(target=_proc_worker, args=(path, n)) for n in range(4)]
    for p in procs:
        p.start()
    for p in procs:
        p.join(120)
        assert p.exitcode == 0
    assert len(lib.list()) == 41
    assert len(lib.get(shared.id).gaits) == 40
    assert lib.integrity_ok()
