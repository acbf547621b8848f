"""JS/WS flooding, boundary location and classification (issue 4).

Independent truths: the exact reach of the hanging robot (legs straight
down, EE at y = -0.564 m: T1a there), a direct bisection of the lowest H_r
eigenvalue along the symmetric opening (TL, spatial only), grid refinement
(a bisected point must not move by more than 0.1 grid step), a sequential
flood (against the tiled parallel one) and an uninterrupted flood (against
an interrupted and resumed one).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from cpr_sim.energy import analyse, build_model, solve_fgsp
from cpr_sim.maps.flood import FloodError, FloodSettings, Grid, StopReason, default_grid, flood, mark_seams
from cpr_sim.maps.files import load_flood, save_flood
from cpr_sim.maps import compute_map, load_map
from cpr_sim.maps.boundaries import find_crossings, region_areas
from cpr_sim.params import load_robot

# The paper's Figs. 6/7 are drawn with its literal Eq. 15 (TL at delta ~ 130 deg on the symmetric opening, in
# the middle of the JS grid); the flood's machinery does not depend on the torsion reading.
ROBOT = load_robot("rfrfr_paper_eq15")
QUIET = FloodSettings(progress=False)
REACH_M = ROBOT.geometry.flexible_length_m + ROBOT.geometry.rigid_base_length_m + ROBOT.geometry.rigid_tip_length_m


@pytest.fixture(scope="module")
def planar():
    return build_model(ROBOT, variant="planar")


@pytest.fixture(scope="module")
def spatial():
    return build_model(ROBOT, variant="spatial")


def bottom_window(n):
    """WS window around the lowest reach (x in [-0.3, 0.3], y in [-0.6, -0.3]), n x ~n/2 nodes."""
    return Grid.uniform("ws", (-0.3, -0.6), (0.3, -0.3), (n, (n + 1) // 2))


# --------------------------------------------------------------------------- bad input
def test_bad_input_fails_before_any_work(planar):
    with pytest.raises(FloodError, match="at least 2"):
        Grid.uniform("ws", (-0.5, -0.5), (0.5, 0.5), 0)
    with pytest.raises(FloodError, match="outside the WS grid"):
        flood(planar, default_grid("ws", 5), seed=(2.0, 0.0), settings=QUIET)
    with pytest.raises(FloodError, match="outside the JS grid"):
        flood(planar, default_grid("js", 5), seed=np.radians([400.0, 0.0]), settings=QUIET)
    # beyond the reach: the IGSP cold start cannot converge
    with pytest.raises(FloodError, match="does not converge"):
        compute_map(planar, default_grid("ws", 41), seed=(0.0, 0.595), settings=QUIET, workers=1)
    with pytest.raises(FloodError, match="space"):
        Grid("xs", np.arange(3.0), np.arange(3.0))


# --------------------------------------------------------------------------- planar WS
@pytest.fixture(scope="module")
def planar_ws(planar):
    return compute_map(planar, default_grid("ws", 25), settings=QUIET, workers=1)


def test_planar_ws_structure(planar_ws):
    """Planar WS (paper Fig. 6a): stable disk bounded by T1a at the reach, small unstable region (3) inside
    T2b near the motor axis, no TL."""
    m = planar_ws
    names = set(m.curves)
    assert "T1a" in names and "T2b" in names and "TL" not in names, names
    t1 = m.curves["T1a"]
    r = np.hypot(t1[:, 0], t1[:, 1])
    # the outer boundary; a few IGSP limits also sit right at the motor axis (inside region (3))
    assert np.all((r > 0.45) | (r < 0.1)) and np.all(r < REACH_M + 1e-6), r
    assert np.sum(r < 0.1) <= 4 and np.sum(r > 0.45) >= 40
    t2 = m.curves["T2b"]
    assert np.all(np.hypot(t2[:, 0], t2[:, 1]) < 0.15)
    areas = m.areas()
    assert areas["stable"] > 0.8 and 0 < areas["unstable"] < 0.05, areas
    a = m.state.arrays
    unstable_r = np.hypot(*np.meshgrid(m.grid.axis0, m.grid.axis1, indexing="ij"))[a["solved"] & ~a["stable"]]
    assert unstable_r.max() < 0.15
    # the two fronts that go round the motor axis meet above it with the motors one turn apart: the same
    # configurations, not a seam; real IGSP multiplicity (seams) only at the axis, inside region (3)
    R = np.hypot(*np.meshgrid(m.grid.axis0, m.grid.axis1, indexing="ij"))
    assert np.all(R[a["seam"] != 0] < 0.15)


def test_t1a_at_the_bottom_is_the_exact_reach(planar_ws):
    """On x = 0 the last IGSP solution below the axis is the straight hanging robot, y = -0.564 m exactly.

    The fold is located by bisection to 1e-3 of the 0.05 m step (5e-5 m); the IGSP near the stretched
    state converges to its 1e-10 tolerance, so 1e-4 m is the stated bound.
    """
    t1 = planar_ws.curves["T1a"]
    on_axis = t1[(np.abs(t1[:, 0]) < 1e-12) & (t1[:, 1] < -0.3)]
    assert len(on_axis) == 1
    assert abs(on_axis[0, 1] + REACH_M) < 1e-4, on_axis[0, 1]


def test_bisected_points_move_less_than_a_tenth_of_a_step_under_refinement(planar):
    """Coarse grid (step h) and a grid refined 2x with the same lines: every coarse boundary point has a
    fine point of the same curve on the same grid line within 0.1 h."""
    coarse = compute_map(planar, bottom_window(7), seed=(0.0, -0.45), settings=QUIET, workers=1)
    fine = compute_map(planar, bottom_window(13), seed=(0.0, -0.45), settings=QUIET, workers=1)
    h = float(np.max(coarse.grid.step))
    pts_c, pts_f = coarse.curves["T1a"], fine.curves["T1a"]
    assert len(pts_c) >= 6 and len(pts_f) >= 2 * len(pts_c) - 2
    checked = 0
    for p in pts_c:
        along = 0 if p[5] != p[7] else 1          # the segment runs along axis `along`
        same_line = np.abs(pts_f[:, 1 - along] - p[1 - along]) < 1e-12
        assert same_line.any(), p
        d = np.min(np.abs(pts_f[same_line, along] - p[along]))
        assert d < 0.1 * h, (p[:2], d, h)
        checked += 1
    assert checked == len(pts_c)


@pytest.mark.parametrize("space", ["ws", "js"])
def test_parallel_flood_equals_sequential(planar, space):
    """The level-synchronous flood gives the same map on 1 and 2 processes, also in the multi-valued JS
    band near q_a1 = q_a2 (same nodes solved, same states, same seams)."""
    g = default_grid(space, 33)
    seq = flood(planar, g, settings=QUIET)
    par = flood(planar, g, settings=QUIET, workers=2)
    for key in ("solved", "stable", "reason", "depth", "tried", "failed"):
        assert np.array_equal(seq[key], par[key]), key
    both = seq["solved"]
    assert np.array_equal(seq.z[both], par.z[both])
    mark_seams(planar, seq)
    mark_seams(planar, par)
    assert np.array_equal(seq["seam"], par["seam"])


def test_interrupted_flood_resumes_to_the_same_map(planar, tmp_path):
    g = default_grid("ws", 17)
    full = flood(planar, g, settings=QUIET)

    class Stop(Exception):
        pass

    def interrupt(state):
        save_flood(tmp_path, state, planar, complete=False)
        raise Stop

    with pytest.raises(Stop):
        flood(planar, g, settings=FloodSettings(progress=False, save_every=40), checkpoint=interrupt)
    partial, meta = load_flood(tmp_path)
    assert not meta["complete"] and 0 < partial.n_solved < full.n_solved
    resumed = flood(planar, g, state=partial, settings=QUIET)
    assert np.array_equal(resumed["solved"], full["solved"])
    assert np.array_equal(resumed["stable"], full["stable"])
    # the predictor's tangents are not saved: the resumed flood recomputes those it needs from z and λ, the
    # same numbers, so every node holds the same state, bit for bit
    solved = full["solved"]
    assert np.array_equal(resumed.z[solved], full.z[solved])


def test_interrupted_js_flood_with_the_predictor_resumes_to_the_same_states(planar, tmp_path):
    """The JS flood starts Newton from tangent extrapolations; a resumed flood has no tangents in memory and
    recomputes them: the states must be the uninterrupted flood's, bit for bit."""
    g = default_grid("js", 25)
    full = flood(planar, g, settings=QUIET)

    class Stop(Exception):
        pass

    def interrupt(state):
        save_flood(tmp_path, state, planar, complete=False)
        raise Stop

    with pytest.raises(Stop):
        flood(planar, g, settings=FloodSettings(progress=False, save_every=60), checkpoint=interrupt)
    partial, _ = load_flood(tmp_path)
    assert partial.tangent is None and 0 < partial.n_solved < full.n_solved
    resumed = flood(planar, g, state=partial, settings=QUIET)
    for key in ("solved", "reason", "iterations", "tried", "failed"):
        assert np.array_equal(resumed[key], full[key]), key
    solved = full["solved"]
    assert np.array_equal(resumed.z[solved], full.z[solved])


def test_saved_map_is_self_describing_and_reused(planar, tmp_path):
    import json

    g = default_grid("ws", 11)
    m1 = compute_map(planar, g, settings=QUIET, workers=1, out_dir=tmp_path)
    s = json.loads((tmp_path / "summary.json").read_text())
    assert s["model_variant"] == "planar" and s["grid"]["shape"] == [11, 11]
    assert set(s["curves"]) == set(m1.curves) and all(v["points"] == len(m1.curves[k]) for k, v in s["curves"].items())
    meta = json.loads((tmp_path / "flood.json").read_text())
    assert meta["complete"] and meta["versions"]["numpy"] == np.__version__
    assert meta["robot"]["chains"]["connecting_constraints"] == 8
    assert meta["reason_legend"][str(int(StopReason.NO_SOLUTION))] == "no_solution"
    # plain numpy reads it; and a second run reuses it without flooding
    with np.load(tmp_path / "flood.npz") as d:
        assert d["solved"].shape == (11, 11) and d["z"].shape == (11, 11, planar.layout.n_z)
    m2 = compute_map(planar, g, settings=QUIET, workers=1, out_dir=tmp_path)
    assert m2.meta["timings"]["flood"] < 0.5
    assert np.array_equal(load_map(tmp_path).regions, m1.regions)
    from cpr_sim.io import StaleResultError

    with pytest.raises(StaleResultError, match=r"holds results of another grid \(grid: WS 11x11 there, WS 13x13 now\)"
                       r".*--force"):
        compute_map(planar, default_grid("ws", 13), settings=QUIET, workers=1, out_dir=tmp_path)


# --------------------------------------------------------------------------- spatial: TL
def _tl_by_direct_bisection(model):
    """d where the lowest H_r eigenvalue changes sign on q = (-90 + d, -90 - d) deg."""
    def lam(d, eq):
        e = solve_fgsp(model, np.radians([-90 + d, -90 - d]), initial=eq)
        assert e.success
        return analyse(e).lowest_eigenvalue, e
    eq = None
    for d in range(20, 121, 20):
        _, eq = lam(d, eq)
    lo, hi = 120.0, 140.0
    glo, eq = lam(lo, eq)
    ghi, _ = lam(hi, eq)
    assert glo > 0 > ghi
    while hi - lo > 1e-3:
        mid = 0.5 * (lo + hi)
        g, e = lam(mid, eq)
        if g > 0:
            lo, eq = mid, e
        else:
            hi = mid
    return 0.5 * (lo + hi)


def test_tl_on_the_symmetric_opening_spatial_only(spatial, planar):
    """Spatial JS window around the symmetric opening: the flood's TL points lie on the TL found by a direct
    bisection along the path (d ~ 127-130 deg); the planar model has no crossing there."""
    d_tl = _tl_by_direct_bisection(spatial)
    assert 124.0 < d_tl < 132.0, d_tl
    lo, hi = np.radians([15.0, -245.0]), np.radians([55.0, -205.0])
    g = Grid.uniform("js", lo, hi, 9)                      # 5 deg steps
    seed = np.radians([-90 + 115.0, -90 - 115.0])
    m = compute_map(spatial, g, seed=seed, settings=QUIET, workers=1)
    tl = m.curves["TL"]
    assert len(tl) >= 8
    # the TL curve through the flood's points crosses the symmetric line q1 + q2 = -180 deg at d_tl:
    # interpolate between the two points closest to that line, on either side
    q = np.degrees(tl[:, :2])
    s = q[:, 0] + q[:, 1] + 180.0
    dd = 0.5 * (q[:, 0] - q[:, 1])
    a, b = np.argmin(np.where(s < 0, -s, np.inf)), np.argmin(np.where(s >= 0, s, np.inf))
    d_interp = dd[a] + (dd[b] - dd[a]) * (0 - s[a]) / (s[b] - s[a]) if s[b] != s[a] else dd[a]
    # 0.5 deg: linear interpolation over a 5 deg cell of a smooth curve
    assert abs(d_interp - d_tl) < 0.5, (d_interp, d_tl)
    assert np.all(tl[:, 13] < 1e-3)     # U singular: no q_p in the T2 null vector
    mp = compute_map(planar, g, seed=seed, settings=QUIET, workers=1)
    assert "TL" not in mp.curves and np.all(mp.state["stable"][mp.state["solved"]])


def test_spatial_ws_tl_bounds_an_unstable_region_near_the_axis(spatial):
    """Spatial WS (paper Fig. 7a) on a coarse grid: TL between the stable outer ring and the unstable region
    (4) around the motor axis; same T1a as the planar model."""
    m = compute_map(spatial, default_grid("ws", 17), settings=QUIET, workers=1)
    assert {"T1a", "TL"} <= set(m.curves)
    tl = m.curves["TL"]
    r_tl = np.hypot(tl[:, 0], tl[:, 1])
    t1 = m.curves["T1a"]
    assert np.median(r_tl) < np.median(np.hypot(t1[:, 0], t1[:, 1])) - 0.05
    a = m.state.arrays
    R = np.hypot(*np.meshgrid(m.grid.axis0, m.grid.axis1, indexing="ij"))
    assert not a["stable"][R < 0.2].any() and a["solved"][R < 0.2].all()
    areas = region_areas(m.state)
    assert areas["unstable"] > 0.2
    assert all(c.kind != "type1" for c in find_crossings(m.state))


# --------------------------------------------------------------------------- planar JS: the T2a folds
@pytest.fixture(scope="module")
def planar_js_cusp(planar):
    """JS window around the hanging pose, q_a1, q_a2 in [-140, -40] deg (2.56 deg steps): it holds the cusp
    where the T2a folds of the opened configurations meet the stretched line q_a1 = q_a2."""
    g = Grid.uniform("js", np.radians([-140.0, -140.0]), np.radians([-40.0, -40.0]), 40)
    return compute_map(planar, g, seed=np.radians([-70.0, -110.0]), settings=QUIET, workers=1)


def test_js_folds_are_found_across_sheet_seams_and_lie_on_the_traced_t2a(planar, planar_js_cusp):
    """Near q_a1 = q_a2 the FGSP has two stable sheets (opened and sagging) joined through the hanging pose;
    the flood reaches the band below the T2a fold on the sagging sheet, so the fold shows only as a seam
    between solved nodes. Every T2a point located there must lie on the fold traced independently by the
    validation protocol (march in delta at fixed sigma + bisection to 1e-6 rad).

    Tolerance 0.02 deg: the traced delta_f(sigma) is interpolated linearly between sigma = 10 deg samples
    (second differences ~0.03 deg, so <= 0.004 deg interpolation error), the flood's points are bisected to
    1e-3 of a 2.56 deg step (0.003 deg); measured: <= 0.005 deg."""
    from cpr_sim.energy.curves import trace_curves

    m = planar_js_cusp
    a = m.state.arrays
    # seam bits are symmetric: bit k at (i, j) <=> the opposite bit at the neighbour
    n0, n1 = m.grid.shape
    for i, j in zip(*np.nonzero(a["seam"])):
        for k, (di, dj) in enumerate(((1, 0), (-1, 0), (0, 1), (0, -1))):
            if (a["seam"][i, j] >> k) & 1:
                back = {0: 1, 1: 0, 2: 3, 3: 2}[k]
                assert (a["seam"][i + di, j + dj] >> back) & 1
    assert int((a["seam"] != 0).sum()) > 0
    t2a = m.curves["T2a"]
    q = np.degrees(t2a[:, :2])
    sigma, delta = 0.5 * (q[:, 0] + q[:, 1]), 0.5 * (q[:, 0] - q[:, 1])
    opened = (delta > 0.3) & (np.abs(sigma + 90.0) > 12.0)     # the opened sheet's folds, off the cusp tip
    assert np.sum(opened & (sigma < -90)) >= 4 and np.sum(opened & (sigma > -90)) >= 4, (sigma, delta)
    traced = trace_curves(ROBOT, "planar", np.arange(-130.0, -49.0, 10.0))["T2a"]
    ts = np.array([p.sigma_deg for p in traced])
    td = np.array([p.delta_deg for p in traced])
    for s, d in zip(sigma[opened], delta[opened]):
        if ts[0] <= s <= ts[-1]:
            assert abs(d - np.interp(s, ts, td)) < 0.02, (s, d, np.interp(s, ts, td))
    # the EE there is nearly stretched: T2a, not T2b
    assert np.all(np.hypot(t2a[opened, 2], t2a[opened, 3]) > 0.5 * planar.reach_m)


def test_region_2_lies_between_t1a_and_t2a_on_a_magnified_window(planar):
    """Paper Fig. 6(b), magnified: closing the clamps at sigma = -150 deg the opened branch crosses T1a, stays
    stable in the thin region (2) and ends at the fold T2a (no solution beyond on this branch).

    The window's T2a points lie on the fold traced by the protocol (march + bisection to 1e-6 rad) at three
    sigmas across the window (0.02 deg: linear interpolation over 2.5 deg of sigma); every region-(2) node
    lies between T2a and T1a; region (2) is between 0.3 and 1.5 deg wide in delta (measured 0.71 deg)."""
    from cpr_sim.energy.curves import trace_curves
    from cpr_sim.maps.zoom import compute_t2a_window, region2_nodes, region2_width_deg

    m = compute_t2a_window(planar, -150.0, half_size_deg=2.5, n=31, settings=QUIET, workers=1)
    assert {"T1a", "T2a"} <= set(m.curves)
    traced = trace_curves(ROBOT, "planar", [-152.5, -150.0, -147.5], model=planar)["T2a"]
    ts, td = np.array([p.sigma_deg for p in traced]), np.array([p.delta_deg for p in traced])

    def sd(pts):
        q = np.degrees(pts[:, :2])
        return 0.5 * (q[:, 0] + q[:, 1]), 0.5 * (q[:, 0] - q[:, 1])

    s2, d2 = sd(m.curves["T2a"])
    inside = (s2 >= ts[0]) & (s2 <= ts[-1])
    assert inside.sum() >= 10
    assert np.max(np.abs(d2[inside] - np.interp(s2[inside], ts, td))) < 0.02
    s1, d1 = sd(m.curves["T1a"])
    in1 = (s1 >= ts[0]) & (s1 <= ts[-1])
    assert in1.sum() >= 10 and np.all(d1[in1] > np.interp(s1[in1], ts, td))     # T1a on the opened side of T2a
    r1, r2 = region2_nodes(m)
    assert r1.sum() > 50 and r2.sum() > 10
    g = m.grid
    Q = np.degrees(np.stack(np.meshgrid(g.axis0, g.axis1, indexing="ij"), axis=-1))
    sig, dlt = 0.5 * (Q[..., 0] + Q[..., 1]), 0.5 * (Q[..., 0] - Q[..., 1])
    order = np.argsort(s1)
    fold = np.interp(sig, ts, td)
    t1 = np.interp(sig, s1[order], d1[order])
    both_known = (sig >= max(ts[0], s1.min())) & (sig <= min(ts[-1], s1.max()))
    sel = r2 & both_known
    assert sel.sum() > 5
    assert np.all(dlt[sel] > fold[sel] - 1e-9) and np.all(dlt[sel] < t1[sel] + 0.05)
    # beyond the fold (smaller delta) the opened branch has no solution
    assert not m.state["solved"][both_known & (dlt < fold - 0.2)].any()
    assert 0.3 < region2_width_deg(m) < 1.5


def test_js_fold_points_move_less_than_a_tenth_of_a_step_under_refinement(planar):
    """The refinement check of the WS's T1a, on the JS's T2a and T1a: a 5 deg window across the fold at
    sigma = -150 deg with 11 and with 21 nodes per axis (the coarse lines are fine lines)."""
    from cpr_sim.maps.zoom import compute_t2a_window

    coarse = compute_t2a_window(planar, -150.0, half_size_deg=2.5, n=11, settings=QUIET, workers=1)
    fine = compute_t2a_window(planar, -150.0, half_size_deg=2.5, n=21, settings=QUIET, workers=1)
    h = float(np.max(coarse.grid.step))
    for name in ("T2a", "T1a"):
        pts_c, pts_f = coarse.curves[name], fine.curves[name]
        assert len(pts_c) >= 5, name
        for p in pts_c:
            along = 0 if p[5] != p[7] else 1
            same_line = np.abs(pts_f[:, 1 - along] - p[1 - along]) < 1e-12
            assert same_line.any(), (name, p[:2])
            d = np.min(np.abs(pts_f[same_line, along] - p[along]))
            assert d < 0.1 * h, (name, np.degrees(p[:2]), np.degrees(d), np.degrees(h))


def test_interrupted_map_run_resumes_from_its_checkpoint(planar, tmp_path, monkeypatch):
    """compute_map (what `cpr-sim workspace` runs) killed mid-flood: the next run on the same folder continues
    from the saved checkpoint and ends with the map of an uninterrupted run."""
    import cpr_sim.maps.pipeline as W

    g = default_grid("ws", 21)
    full = compute_map(planar, g, settings=QUIET, workers=1)
    monkeypatch.setattr(W, "CHECKPOINT_INTERVAL_S", 0.0)
    real_save = W.save_flood
    calls = {"partial": 0}

    def save_then_die(out, state, model, *, complete, extra=None):
        real_save(out, state, model, complete=complete, extra=extra)
        if not complete:
            calls["partial"] += 1
            if calls["partial"] == 2:
                raise KeyboardInterrupt
    monkeypatch.setattr(W, "save_flood", save_then_die)
    with pytest.raises(KeyboardInterrupt):
        compute_map(planar, g, settings=FloodSettings(progress=False, save_every=60), workers=1, out_dir=tmp_path)
    partial, meta = load_flood(tmp_path)
    assert not meta["complete"] and 0 < partial.n_solved < full.state.n_solved
    monkeypatch.setattr(W, "save_flood", real_save)
    resumed = compute_map(planar, g, settings=QUIET, workers=1, out_dir=tmp_path)
    assert np.array_equal(resumed.state["solved"], full.state["solved"])
    assert np.array_equal(resumed.state["stable"], full.state["stable"])
    assert set(resumed.curves) == set(full.curves)


def test_default_js_maps_have_the_papers_curves(planar, spatial):
    """Paper Figs. 6(b), 7(b) on coarse default JS grids: the planar JS is bounded by T2a (nearly stretched
    configurations, EE beyond 0.45 m) with T1a beside it and T2b at the folded ends (EE at the motor axis),
    all stable, no TL; the spatial JS has the same curves plus TL (U singular) around an unstable region."""
    mp = compute_map(planar, default_grid("js", 41), settings=QUIET, workers=1)
    assert {"T1a", "T2a", "T2b"} <= set(mp.curves) and "TL" not in mp.curves
    assert mp.areas()["unstable"] == 0.0
    r = {k: np.hypot(v[:, 2], v[:, 3]) for k, v in mp.curves.items()}
    # nearest points 0.442 m (T1a) / 0.446 m (T2a) at (δ, σ) ≈ (±69°, 69°); 0.451 / 0.453 m before the outer
    # tip body's 4 g were added to the EE
    assert np.all(r["T2a"] > 0.44) and np.all(r["T1a"] > 0.44) and np.all(r["T2b"] < 0.1)
    ms = compute_map(spatial, default_grid("js", 31), settings=QUIET, workers=1)
    assert {"T1a", "T2a", "T2b", "TL"} <= set(ms.curves)
    assert np.all(ms.curves["TL"][:, 13] < 1e-3)            # no q_p in the T2 null vector: U singular
    areas = ms.areas()
    assert areas["unstable"] > 0.3 * (areas["stable"] + areas["unstable"])


def test_ctrl_c_mid_level_saves_and_resumes_to_the_same_map(planar, tmp_path, monkeypatch):
    """Ctrl-C while a level is being solved, before the first scheduled checkpoint: the flood saves what the
    finished levels and nodes hold (the unfinished claims stay untried), and the next run completes it to
    the map of an uninterrupted run."""
    import cpr_sim.maps.flood_levels as F

    g = default_grid("ws", 21)
    full = compute_map(planar, g, settings=QUIET, workers=1)
    real = F._solve_target
    calls = {"n": 0}

    def interrupt_later(*args, **kw):
        calls["n"] += 1
        if calls["n"] == 150:
            raise KeyboardInterrupt
        return real(*args, **kw)
    monkeypatch.setattr(F, "_solve_target", interrupt_later)
    with pytest.raises(KeyboardInterrupt):
        compute_map(planar, g, settings=QUIET, workers=1, out_dir=tmp_path)
    partial, meta = load_flood(tmp_path)
    assert not meta["complete"] and 100 < partial.n_solved < full.state.n_solved
    monkeypatch.setattr(F, "_solve_target", real)
    resumed = compute_map(planar, g, settings=QUIET, workers=1, out_dir=tmp_path)
    for key in ("solved", "stable", "reason"):
        assert np.array_equal(resumed.state[key], full.state[key]), key


def test_a_worker_killed_mid_flood_saves_and_resumes_to_the_same_map(planar):
    """A worker process killed (SIGKILL: what an out-of-memory kill does) while the flood runs: the flood stops
    with a one-line WorkerDied, its checkpoint holds what the finished levels hold (the unfinished claims stay
    untried), and a flood continued from that state on a new pool ends with the uninterrupted map."""
    import os
    import signal
    import time

    from cpr_sim.maps.flood import flood_pool
    from cpr_sim.parallel import WorkerDied

    g = default_grid("ws", 21)
    full = flood(planar, g, settings=QUIET)
    saved = []
    killed = []

    def kill_a_worker(info):
        if info["chunks"] and not killed:       # a level the pool solved: kill one of its processes now
            pid = pool.pids()[0]
            os.kill(pid, signal.SIGKILL)
            killed.append(pid)

    def keep(state):
        saved.append((state, state.meta.pop("interrupted", False)))

    pool = flood_pool(2)
    t0 = time.monotonic()
    while not pool.ready() and time.monotonic() - t0 < 120:   # else this small flood runs here, not in the pool
        time.sleep(0.05)
    try:
        with pytest.raises(WorkerDied) as err:
            flood(planar, g, settings=QUIET, pool=pool, on_level=kill_a_worker, checkpoint=keep)
    finally:
        pool.terminate()
    assert killed and "\n" not in str(err.value) and "rerun" in str(err.value)
    state, interrupted = saved[-1]
    assert interrupted, "the flood did not save its state when the worker died"
    assert 0 < state.n_solved < full.n_solved
    resumed = flood(planar, g, state=state, settings=QUIET, workers=2)
    for key in ("solved", "stable", "reason", "depth"):
        assert np.array_equal(resumed[key], full[key]), key
    assert np.array_equal(resumed.z[full["solved"]], full.z[full["solved"]])
