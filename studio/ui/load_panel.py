"""The Recipe tab's load test (docs/loadtest.md): "Load test" colours each metamodule by its worst
load ratio and draws the deflected shape exaggerated; when the recipe fails, "Find a strong
recipe" runs the strong search (sim.assembly.strong) and "Use the strong recipe" takes it.

Both jobs run off the callback thread, one at a time (JobGate), with a progress bar."""

from __future__ import annotations

import threading
import time
from typing import Any

import viser

from planner.recipes.solver import Recipe
from sim.assembly.loads import BUILTIN_LOADS, builtin_load
from sim.assembly.loadtest import LoadResult, load_test
from sim.assembly.stands import recipe_states
from sim.assembly.strong import Candidate, StrongResult, strong_recipe
from studio.core.load_view import cell_colours, deflected_cells, legend_markdown, verdict_markdown
from studio.core.session import DesignSession
from studio.ui.job_gate import JobGate
from studio.ui.scene import DesignScene

STRONG_TIME_S = 300.0
STRONG_CANDIDATES = 24
EXPECTED_S_PER_METAMODULE = 0.25
"""For the progress bar of one load test (a chair's 10 metamodules: about 2.5 s here)."""


class LoadPanel:
    """The load test controls under the recipe; ``on_design_change`` is a session listener."""

    def __init__(self, gui: viser.GuiApi, session: DesignSession, scene: DesignScene) -> None:
        self.session = session
        self.scene = scene
        gui.add_markdown("**Will it hold?** The finished piece in MuJoCo under a load.")
        self.load = gui.add_dropdown("Load", BUILTIN_LOADS, initial_value="person")
        self.button = gui.add_button("Load test")
        self.strong_button = gui.add_button("Find a strong recipe", visible=False)
        self.use_button = gui.add_button("Use the strong recipe", visible=False)
        self.progress = gui.add_progress_bar(0.0, visible=False)
        self.legend = gui.add_markdown("")
        self.message = gui.add_markdown("")
        self.gate = JobGate([self.button, self.strong_button, self.use_button])
        self.result: LoadResult | None = None
        self.strong: StrongResult | None = None
        self._tested: Recipe | None = None
        self.button.on_click(lambda _: self.start_test())
        self.strong_button.on_click(lambda _: self.start_strong())
        self.use_button.on_click(lambda _: self.use_strong())

    def start_test(self) -> None:
        """The Load test button: one job at a time (a double click starts one)."""
        self.gate.start(self._start_test)

    def start_strong(self) -> None:
        self.gate.start(self._start_strong)

    def say(self, text: str) -> None:
        self.message.content = text

    def _recipe(self) -> Recipe | None:
        with self.session.lock:
            outcome = self.session.current_outcome()
            return outcome.recipe if outcome is not None and outcome.ok else None

    # ------------------------------------------------------------------ load test

    def _start_test(self) -> bool:
        recipe = self._recipe()
        if recipe is None:
            self.say("No recipe to test: the design has no valid recipe yet.")
            return False
        self.strong_button.visible = False
        self.use_button.visible = False
        self._show_progress(0.0)
        self.say(
            f"Load test of {len(recipe.seeds)} metamodules under the {self.load.value} load ..."
        )
        threading.Thread(target=self._test, args=(recipe, self.load.value), daemon=True).start()
        return True

    def _test(self, recipe: Recipe, load: str) -> None:
        try:
            res = self._timed(
                lambda: load_test(recipe_states(recipe), builtin_load(load, recipe.cells)),
                EXPECTED_S_PER_METAMODULE * len(recipe.seeds) + 1.0,
            )
            if self._recipe() is not recipe:
                self.say("The design changed during the load test: press Load test again.")
                return
            self.show_result(recipe, res)
        except Exception as exc:  # a load the shape has no place for: said, not raised
            self.say(f"**Load test failed:** {exc}")
        finally:
            self.progress.visible = False
            self.gate.release()

    def _timed(self, work, expected_s: float) -> Any:
        """Run ``work`` in this thread's helper while the bar counts toward ``expected_s``."""
        box: dict[str, Any] = {}

        def run() -> None:
            try:
                box["value"] = work()
            except Exception as exc:
                box["error"] = exc

        t = threading.Thread(target=run, daemon=True)
        t0 = time.perf_counter()
        t.start()
        while t.is_alive():
            t.join(0.25)
            self._show_progress(min(95.0, 100.0 * (time.perf_counter() - t0) / expected_s))
        if "error" in box:
            raise box["error"]
        return box["value"]

    def _show_progress(self, value: float) -> None:
        self.progress.value = round(value, 1)
        self.progress.visible = True

    def show_result(self, recipe: Recipe, res: LoadResult) -> None:
        """Colour the design by load, draw it deflected, say the verdict; offer the strong
        search when it fails."""
        self.result, self._tested = res, recipe
        cells, colours = cell_colours([s.cells for s in recipe.seeds], res)
        moved, centres, k = deflected_cells(res)
        self.scene.show_loads(cells, colours)
        self.scene.show_deflected(moved, centres)
        self.legend.content = legend_markdown()
        self.say(verdict_markdown(res, len(recipe.seeds), k))
        self.strong_button.visible = res.verdict != "holds"

    # ------------------------------------------------------------------ strong recipe

    def _start_strong(self) -> bool:
        recipe = self._recipe()
        if recipe is None:
            return False
        self._show_progress(0.0)
        self.say(f"Looking for a recipe that holds the {self.load.value} load ...")
        args = (recipe, self.load.value)
        threading.Thread(target=self._search, args=args, daemon=True).start()
        return True

    def _search(self, recipe: Recipe, load: str) -> None:
        def step(k: int, cand: Candidate) -> None:
            self._show_progress(100.0 * k / STRONG_CANDIDATES)
            r = cand.result
            self.say(
                f"Cover {k}: {r.verdict} (torque x{r.max_torque_ratio:.2f}, "
                f"connector x{r.max_connector_ratio:.2f}) ..."
            )

        try:
            found = strong_recipe(
                recipe.cells,
                recipe.type_name,
                load,
                time_limit_s=STRONG_TIME_S,
                max_candidates=STRONG_CANDIDATES,
                name=recipe.name,
                progress=step,
            )
            self.strong = found
            if found.recipe is not None and found.result is not None:
                r = found.result
                self.say(
                    f"**A strong recipe holds** (cover {len(found.tried)}): torque "
                    f"x{r.max_torque_ratio:.2f}, connector x{r.max_connector_ratio:.2f}, "
                    f"{r.max_deflection_mm:.1f} mm. Press **Use the strong recipe**."
                )
                self.use_button.visible = True
            else:
                best = found.result
                why = (
                    "every cover was tested"
                    if found.exhausted
                    else f"{len(found.tried)} covers tested"
                )
                worst = (
                    ""
                    if best is None
                    else (
                        f" The least overloaded: torque x{best.max_torque_ratio:.2f}, connector "
                        f"x{best.max_connector_ratio:.2f}."
                    )
                )
                self.say(
                    f"**No recipe found that holds** ({why}).{worst} Weakest cells: "
                    + " ".join(str(list(c)) for c in found.weakest_cells[:8])
                )
        except Exception as exc:
            self.say(f"**Strong search failed:** {exc}")
        finally:
            self.progress.visible = False
            self.gate.release()

    def use_strong(self) -> None:
        """Take the strong recipe as the design's, and show its load test."""
        found = self.strong
        if found is None or found.recipe is None or found.result is None:
            return
        if not self.gate.claim():
            return
        try:
            self.session.load_recipe(found.recipe)
            self.show_result(found.recipe, found.result)
            self.use_button.visible = False
        finally:
            self.gate.release()

    def on_design_change(self, scene: bool) -> None:
        """A changed design loses the load view and its verdict (the session redraws the seed
        colours)."""
        if self._tested is not None and self._recipe() is not self._tested:
            self._tested = None
            self.result = None
            self.legend.content = ""
            self.message.content = ""
            self.strong_button.visible = False
            self.use_button.visible = False
