"""Taking a seed and folding into it."""

from __future__ import annotations

from planner.control import pose_config
from planner.navigation.moves import MetamoduleState
from planner.navigation.seeds import fold_plan


def test_a_configuration_on_the_connector_that_cannot_fold_does_not_take_the_seed(
    cube_recipe, at_last_seed
):
    # the sofa (and bench seed 95, shelf seed 27): a metamodule landed on the active seed's
    # connector in a configuration from which the structure blocks every fold of at most two
    # transitions; it took the seed and waited there for 300 s ("cannot fold into seed N:
    # cloud blocked"). Now it does not take it, and does not land there in it again.
    k = len(cube_recipe.seeds) - 1
    seed = cube_recipe.seeds[k]
    probe = at_last_seed(MetamoduleState("SRZ", 0, 0, 0, seed.foot))
    poses = probe.seeds.poses(k)
    stuck = None
    for (end, rot), targets in sorted(poses.items()):
        for config in range(0, 1296, 7):
            state = MetamoduleState("SRZ", config, end, rot, seed.foot)
            cells = state.cells()
            if probe.view.blocked(cells).any():
                continue
            if fold_plan(state, probe.view, targets) is None:
                stuck = state
                break
        if stuck is not None:
            break
    assert stuck is not None
    ctl = at_last_seed(stuck)
    decision, out = ctl.decide(1.0)
    assert ctl.seed is None and not any(type(m).__name__ == "SeedTaken" for m in out)
    assert (k, *pose_config(stuck)) in ctl.knowledge.dead
    # a foldable arrival is taken as before
    good = next(
        MetamoduleState("SRZ", b, end, rot, seed.foot)
        for (end, rot), targets in sorted(poses.items())
        for b in targets
    )
    ctl = at_last_seed(good)
    ctl.decide(1.0)
    assert ctl.seed == k
