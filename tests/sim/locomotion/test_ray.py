"""The Fig. 10 campaign on a local Ray cluster (2 CPUs) gives the same results as locally."""

from __future__ import annotations

import pytest
import ray

from sim.locomotion.fig10 import campaign, run_campaign, summarise


@pytest.mark.slow
def test_ray_backend_matches_local(tmp_path):
    specs = campaign(
        runs=1,
        particles=4,
        iterations=2,
        duration=3.0,
        robots=("SRZ",),
        settings=("hybrid-rotation",),
        baselines=("cmaes",),
    )
    local = run_campaign(tmp_path / "local", specs, "local")
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
    try:
        remote = run_campaign(tmp_path / "ray", specs, "ray")
    finally:
        ray.shutdown()
    assert len(remote) == len(local) == 2
    for key, rec in local.items():
        for field in ("joints", "couplings", "u", "validated", "history_cm_s"):
            assert remote[key][field] == rec[field], (key, field)
    cells = [summarise(specs, r)["cells"]["SRZ"] for r in (local, remote)]
    for column in cells[0]:
        assert cells[0][column]["mean_cm_s"] == cells[1][column]["mean_cm_s"]
        assert cells[0][column]["spread_cm_s"] == cells[1][column]["spread_cm_s"]
    assert sorted(p.name for p in (tmp_path / "ray" / "runs").iterdir()) == sorted(
        f"{s.key}.json" for s in specs
    )
