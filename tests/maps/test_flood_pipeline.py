"""The flood on a worker pool starts the next level's nodes before the level ends (``cpr_sim.maps.flood_pool._Pipeline``).

Independent truth: the sequential flood (one process, level by level). An early result is used only if its
task is bitwise the one the next level builds and its jumps compare the same with both jump limits; these
tests check the map against the sequential one while early starts happen (the profile says how many were
used), with early tasks deliberately built wrong (another limit, a perturbed predictor), and when the flood
is interrupted with a level half merged.
"""

from __future__ import annotations

import dataclasses
import time

import numpy as np
import pytest

import cpr_sim.maps.flood_pool as F
from cpr_sim.energy import build_model
from cpr_sim.maps.flood import FloodSettings, default_grid, flood, flood_pool
from cpr_sim.params import load_robot

ROBOT = load_robot("rfrfr_paper_eq15")
QUIET = FloodSettings(progress=False)


@pytest.fixture(scope="module")
def planar():
    return build_model(ROBOT, variant="planar")


@pytest.fixture(scope="module")
def pool():
    """Two workers that have started (else a small flood runs in this process before they are ready)."""
    p = flood_pool(2)
    t0 = time.monotonic()
    while not p.ready() and time.monotonic() - t0 < 120:
        time.sleep(0.05)
    assert p.ready()
    yield p
    p.close()


def assert_same_map(a, b):
    for key in a.arrays:
        assert np.array_equal(a[key], b[key], equal_nan=a[key].dtype.kind == "f"), key
    assert np.array_equal(a.z, b.z, equal_nan=True)
    assert np.array_equal(a.lam, b.lam, equal_nan=True)


@pytest.fixture(scope="module")
def sequential(planar):
    return {space: flood(planar, default_grid(space, 33), settings=QUIET) for space in ("ws", "js")}


@pytest.mark.parametrize("space", ["ws", "js"])
def test_early_started_levels_give_the_sequential_map(planar, pool, sequential, space):
    par = flood(planar, default_grid(space, 33), settings=QUIET, pool=pool)
    prof = par.meta["flood_profile"]
    assert prof["levels_in_process"] < prof["levels"] and prof["chunks"] > 0
    # most of the next level's nodes start early and hold (measured: > 90 % on these maps)
    assert prof["early_used"] > 0.5 * prof["early_targets"] > 0, prof
    assert_same_map(sequential[space], par)


@pytest.mark.parametrize("member, variant, space, n", [("nb8", "spatial", "js", 31), ("ee_0.35kg", "spatial", "ws", 25),
                                                      ("L_0.65m", "planar", "js", 41)])
def test_early_started_levels_give_the_sequential_map_on_other_robots(pool, member, variant, space, n):
    """Other rod counts, masses and lengths (robot family members) on both model variants."""
    from cpr_sim.validation.robot_family import family_member

    model = build_model(family_member(member), variant=variant)
    g = default_grid(space, n)
    par = flood(model, g, settings=QUIET, pool=pool)
    assert par.meta["flood_profile"]["early_used"] > 0
    assert_same_map(flood(model, g, settings=QUIET), par)


def test_early_results_with_another_jump_limit_are_solved_again(planar, pool, sequential, monkeypatch):
    """Early tasks built and solved with a twentieth of the limit: the jumps that compare differently with the
    true limit must be caught, so some early results are dropped and the map stays the sequential one."""
    real = F._Pipeline._flush

    def with_small_limit(self, final):
        rules = self.rules
        self.rules = dataclasses.replace(rules, limit=0.05 * rules.limit)
        try:
            real(self, final)
        finally:
            self.rules = rules
    monkeypatch.setattr(F._Pipeline, "_flush", with_small_limit)
    par = flood(planar, default_grid("js", 33), settings=QUIET, pool=pool)
    prof = par.meta["flood_profile"]
    assert 0 < prof["early_used"] < prof["early_targets"], prof
    assert_same_map(sequential["js"], par)


def test_early_tasks_that_differ_from_the_level_built_are_never_used(planar, pool, sequential, monkeypatch):
    """Every early task's predictor moved by one unit in the last place: no early result may be used."""
    real = F._Pipeline._flush
    real_build = F._build_tasks

    def perturbed(*args, **kw):
        t = real_build(*args, **kw)
        return t._replace(pred_z=np.nextafter(t.pred_z, np.inf), cand_z=t.cand_z.copy())

    def early_with_perturbed_tasks(self, final):
        monkeypatch.setattr(F, "_build_tasks", perturbed)
        try:
            real(self, final)
        finally:
            monkeypatch.setattr(F, "_build_tasks", real_build)
    monkeypatch.setattr(F._Pipeline, "_flush", early_with_perturbed_tasks)
    par = flood(planar, default_grid("js", 33), settings=QUIET, pool=pool)
    prof = par.meta["flood_profile"]
    assert prof["early_targets"] > 0 and prof["early_used"] == 0, prof
    assert_same_map(sequential["js"], par)


def test_interrupt_with_a_level_half_merged_rolls_it_back_and_resumes_to_the_same_map(planar, pool, sequential,
                                                                                       monkeypatch):
    real = F._Pipeline._merge_arrived
    calls = {"n": 0}

    def interrupt_later(self, arrived, merged, *args):
        calls["n"] += 1
        if calls["n"] >= 60 and merged.any():        # a part of a level whose other parts are merged already
            raise KeyboardInterrupt
        real(self, arrived, merged, *args)

    saved = []

    def keep(state):
        saved.append((state, state.meta.pop("interrupted", False)))
    monkeypatch.setattr(F._Pipeline, "_merge_arrived", interrupt_later)
    with pytest.raises(KeyboardInterrupt):
        flood(planar, default_grid("js", 33), settings=QUIET, pool=pool, checkpoint=keep)
    state, interrupted = saved[-1]
    assert interrupted and 0 < state.n_solved < sequential["js"].n_solved
    # the checkpoint is a level boundary: every solved node's neighbours were claimed by whole levels, so
    # the depths of solved nodes are those of the sequential flood
    done = state["solved"]
    assert np.array_equal(state["depth"][done], sequential["js"]["depth"][done])
    monkeypatch.setattr(F._Pipeline, "_merge_arrived", real)
    resumed = flood(planar, default_grid("js", 33), state=state, settings=QUIET, pool=pool)
    for key in ("solved", "stable", "reason", "depth", "tried", "failed"):
        assert np.array_equal(resumed[key], sequential["js"][key]), key
    solved = sequential["js"]["solved"]
    assert np.array_equal(resumed.z[solved], sequential["js"].z[solved])


def test_an_error_with_a_level_half_merged_leaves_the_state_at_a_level_boundary(planar, pool, sequential,
                                                                                monkeypatch):
    """Any other error (here one raised while a level's parts are merged) saves nothing, but the state in
    memory is rolled back to the last whole level, so continuing it gives the sequential map."""
    real = F._Pipeline._merge_arrived
    calls = {"n": 0}

    def fail_later(self, arrived, merged, *args):
        calls["n"] += 1
        if calls["n"] >= 60 and merged.any():
            raise RuntimeError("a failure in the middle of a level")
        real(self, arrived, merged, *args)

    seen = []
    monkeypatch.setattr(F._Pipeline, "_merge_arrived", fail_later)
    with pytest.raises(RuntimeError, match="middle of a level"):
        flood(planar, default_grid("js", 33), settings=FloodSettings(progress=False, save_every=1), pool=pool,
              checkpoint=seen.append)
    state = seen[-1]                       # the flood's own state object, as the error left it
    assert 0 < state.n_solved < sequential["js"].n_solved
    monkeypatch.setattr(F._Pipeline, "_merge_arrived", real)
    resumed = flood(planar, default_grid("js", 33), state=state, settings=QUIET, pool=pool)
    for key in ("solved", "stable", "reason", "depth", "tried", "failed"):
        assert np.array_equal(resumed[key], sequential["js"][key]), key
