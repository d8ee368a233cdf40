"""Behaviour kept: a fixed set of assemblies gives the transitions stored in tests/golden/traces,
bit for bit (see tests/golden_traces.py for how to rewrite them after a deliberate change)."""

from __future__ import annotations

import pytest

from tests import golden_traces as gt

pytestmark = [pytest.mark.slow, pytest.mark.usefixtures("cloud_tables")]


@pytest.mark.parametrize("case", gt.LATTICE_CASES, ids=lambda c: gt.case_name("lattice", *c))
def test_lattice_world_trace_is_unchanged(case):
    got = gt.normalised(gt.compute("lattice", case))
    want = gt.load("lattice", case)
    assert got["result"] == want["result"]
    assert got["trace"] == want["trace"]


@pytest.mark.parametrize("case", gt.MUJOCO_CASES, ids=lambda c: gt.case_name("mujoco", *c))
def test_mujoco_world_trace_is_unchanged(case):
    got = gt.normalised(gt.compute("mujoco", case))
    want = gt.load("mujoco", case)
    assert got["result"] == want["result"]
    assert got["trace"] == want["trace"]
    assert got["events"] == want["events"]
