"""Flood cost per node and parallel scaling on the 200 x 200 spatial JS map, old and new code in one run.

The map is ``cpr-sim workspace --space js --model spatial --grid 200`` (flood, seam check, boundaries).
Each case runs in a subprocess with ``PYTHONPATH`` set to the code under test, so the current tree and an
older one (``--old``, e.g. a ``git worktree add /work/wt_flood_old beabfe7``) are measured side by side, in
alternating order, round after round:

* ``node`` — the map on one process: the flood's seconds per attempted node against one warm spatial FGSP
  from a neighbour one grid step away plus ``measures()`` (the same operation timed alone). The reference is
  timed inside the flood (every 2000 nodes, from the flood's checkpoint hook; that time is subtracted), so
  both see the same machine load. Then the seam check and the boundaries on one process.
* ``map2`` — ``compute_map`` on two processes (flood, seam check, boundaries as timed by it).
* ``dask2`` (current tree only) — the same on a local Dask cluster of two one-thread worker processes
  (started before the timing, as a user's running cluster would be).
* ``ceiling`` (current tree, every round) — ``bench_cores.py``'s batch of warm solves alone and in two processes
  at once: what two processes give on the machine in that round, the most a 2-process flood can reach.
* ``levels`` (current tree, once) — two processes again, with the flood's level profile and the size and
  pickling time of what the levels send and receive (measured around ``WorkerPool.submit`` and
  ``WorkerPool.map``: not a timing run), and how many nodes started before their level.

Prints medians and the ratios (per-node flood cost / reference; 1-process / 2-process time for the flood
and the boundaries, also per round; 1-process / Dask time), the share of the 2-process floods' time their
processes spent solving nodes (measured within one run, so it does not move with the machine's speed), with
the core count, the load average before and after every
case and the share of the cores other processes took while it ran (the machine's busy time from
``/proc/stat`` less the CPU time of the case's processes, which run in a session of their own): on a machine shared with other jobs a 2-process speed-up measured while others run understates
what two free cores give, so the ratios of the round the others disturbed least are printed too, and
``--quiet`` waits for a quiet moment before each case.

    python benchmarks/bench_flooding.py [--old /work/wt_flood_old] [--rounds 3] [--quiet 0.1] [--out benchmarks/flooding.json]
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve()
GRID = 200


# --------------------------------------------------------------------------- cases (run in a subprocess)
def _model():
    from cpr_sim.energy import build_model
    from cpr_sim.params import load_robot

    return build_model(load_robot(), variant="spatial")


def _reference(model, grid):
    """A callable timing (warm FGSP one grid step from its neighbour, measures()) once each, and its inputs."""
    from dataclasses import replace

    import numpy as np

    from cpr_sim.energy import solve_fgsp
    from cpr_sim.energy.stability import measures
    from cpr_sim.maps.flood import FloodSettings

    h = grid.step
    q0 = np.radians([-70.0, -150.0])        # inside the JS, away from T1 and TL
    base = solve_fgsp(model, q0)
    s = replace(FloodSettings().solver, max_step_rad=float(np.max(h)) * 1.001)   # as the flood's node solves
    q1 = q0 + np.array([h[0], 0.0])
    near = solve_fgsp(model, q1, initial=base, settings=s)
    assert near.success

    def once():
        t = time.perf_counter()
        solve_fgsp(model, q1, initial=base, settings=s)
        t1 = time.perf_counter()
        measures(near)
        return t1 - t, time.perf_counter() - t1

    for _ in range(20):
        once()
    return once, near.iterations


def case_node() -> dict:
    import numpy as np

    from cpr_sim.maps.boundaries import find_crossings
    from cpr_sim.maps.flood import FloodSettings, default_grid, flood, mark_seams
    from cpr_sim.maps.parallel import parallel_locate

    model = _model()
    grid = default_grid("js", GRID)
    once, iters = _reference(model, grid)
    solve_t, meas_t, spent = [], [], [0.0]

    def sample(_state=None, n=25):
        t = time.perf_counter()
        for _ in range(n):
            a, b = once()
            solve_t.append(a)
            meas_t.append(b)
        spent[0] += time.perf_counter() - t

    sample(n=100)
    spent[0] = 0.0
    t0 = time.perf_counter()
    state = flood(model, grid, settings=FloodSettings(progress=False, save_every=2000), workers=1, checkpoint=sample)
    flood_s = time.perf_counter() - t0 - spent[0]
    sample(n=100)
    t1 = time.perf_counter()
    mark_seams(model, state)
    seams_s = time.perf_counter() - t1
    t2 = time.perf_counter()
    crossings = find_crossings(state)
    pts = parallel_locate(model, state, crossings, workers=1, progress=False)
    bnd_s = time.perf_counter() - t2
    ref = statistics.median(solve_t) + statistics.median(meas_t)
    it = state.arrays["iterations"][state.arrays["solved"]]
    return {"flood_s": flood_s, "seam_check_s": seams_s, "boundaries_s": bnd_s, "attempted": state.n_attempted,
            "solved": state.n_solved, "crossings": len(crossings), "points": len(pts),
            "per_node_ms": 1e3 * flood_s / state.n_attempted, "warm_solve_ms": 1e3 * statistics.median(solve_t),
            "measures_ms": 1e3 * statistics.median(meas_t), "reference_ms": 1e3 * ref,
            "reference_samples": len(solve_t), "reference_iterations": int(iters),
            "per_node_over_reference": flood_s / state.n_attempted / ref,
            "newton_iterations_histogram": np.bincount(it[it >= 0]).tolist(),
            "flood_profile": state.meta.get("flood_profile")}


def _map(workers: int | None, scheduler=None) -> dict:
    from cpr_sim.maps.flood import FloodSettings, default_grid
    from cpr_sim.maps.pipeline import compute_map

    model = _model()
    kw = {} if scheduler is None else {"scheduler": scheduler}
    t = time.perf_counter()
    m = compute_map(model, default_grid("js", GRID), workers=workers or 1, settings=FloodSettings(progress=False),
                    **kw)
    total = time.perf_counter() - t
    tm = m.meta["timings"]
    return {"flood_s": tm["flood"], "seam_check_s": tm.get("seam_check"), "boundaries_s": tm.get("boundaries"),
            "total_s": total, "attempted": m.state.n_attempted, "solved": m.state.n_solved,
            "crossings": tm.get("crossings"), "curves": {k: len(v) for k, v in m.curves.items()},
            "flood_profile": m.state.meta.get("flood_profile")}


def case_map2() -> dict:
    return _map(2)


def case_dask2() -> dict:
    from dask.distributed import Client, LocalCluster

    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster, \
            Client(cluster) as client:
        client.wait_for_workers(2)
        return _map(2, scheduler=client)


def case_levels() -> dict:
    """Two processes with the size and pickling time of every level's chunks and results recorded."""
    import pickle

    from cpr_sim.parallel import WorkerPool

    real = WorkerPool.map
    sent = {"calls": 0, "chunks": 0, "task_bytes": 0, "result_bytes": 0, "pickle_s": 0.0, "unpickle_s": 0.0}

    def measured(self, fn, items, **kw):
        items = list(items)
        t = time.perf_counter()
        blobs = [pickle.dumps(it, protocol=pickle.HIGHEST_PROTOCOL) for it in items]
        sent["pickle_s"] += time.perf_counter() - t
        t = time.perf_counter()
        for b in blobs:
            pickle.loads(b)
        sent["unpickle_s"] += time.perf_counter() - t
        out = real(self, fn, items, **kw)
        t = time.perf_counter()
        rb = [pickle.dumps(r, protocol=pickle.HIGHEST_PROTOCOL) for r in out]
        for b in rb:
            pickle.loads(b)
        sent["pickle_s"] += time.perf_counter() - t
        sent["calls"] += 1
        sent["chunks"] += len(items)
        sent["task_bytes"] += sum(map(len, blobs))
        sent["result_bytes"] += sum(map(len, rb))
        return out

    real_submit = WorkerPool.submit

    def measured_submit(self, fn, *args):      # the flood's chunks (its _Pipeline submits them one by one)
        t = time.perf_counter()
        blob = pickle.dumps(args, protocol=pickle.HIGHEST_PROTOCOL)
        sent["pickle_s"] += time.perf_counter() - t
        t = time.perf_counter()
        pickle.loads(blob)
        sent["unpickle_s"] += time.perf_counter() - t
        sent["chunks"] += 1
        sent["task_bytes"] += len(blob)
        fut = real_submit(self, fn, *args)

        def back(f):
            if f.cancelled() or f.exception() is not None:
                return
            t = time.perf_counter()
            rb = pickle.dumps(f.result(), protocol=pickle.HIGHEST_PROTOCOL)
            pickle.loads(rb)
            sent["pickle_s"] += time.perf_counter() - t
            sent["result_bytes"] += len(rb)
        fut.add_done_callback(back)
        return fut

    WorkerPool.map = measured
    WorkerPool.submit = measured_submit
    out = _map(2)
    out["ipc"] = sent
    return out


def case_ceiling(n: int = 3000) -> dict:
    """What two processes give on this machine right now (``bench_cores.py``'s batch of warm solves, alone and two
    at once): the most a 2-process flood could reach in the same round."""
    sys.path.insert(0, str(HERE.parent))
    import bench_cores

    alone, together = bench_cores.alone_and_together(n)
    return {"alone_s": alone, "together_s": together, "ceiling": 2.0 * alone / max(together), "solves": n}


CASES = {"node": case_node, "map2": case_map2, "dask2": case_dask2, "levels": case_levels, "ceiling": case_ceiling}


# --------------------------------------------------------------------------- driver
def _load() -> list[float]:
    return [round(v, 2) for v in os.getloadavg()]


def _machine_busy_seconds() -> float:
    """Busy CPU seconds of the whole machine since boot (Linux ``/proc/stat``)."""
    with open("/proc/stat") as f:
        v = [int(x) for x in f.readline().split()[1:]]
    return (sum(v) - v[3] - v[4]) / os.sysconf("SC_CLK_TCK")


def _session_cpu(sid: int, seen: dict[int, float]) -> None:
    """Record the CPU seconds so far of every process in session ``sid`` (the case and the workers it started,
    also those forked by a fork server) in ``seen`` (pid -> seconds)."""
    hz = os.sysconf("SC_CLK_TCK")
    for d in os.listdir("/proc"):
        if not d.isdigit():
            continue
        try:
            with open(f"/proc/{d}/stat") as f:
                fields = f.read().rsplit(")", 1)[1].split()
        except OSError:
            continue
        if int(fields[3]) == sid:              # field 6 of stat: the session id
            seen[int(d)] = (int(fields[11]) + int(fields[12])) / hz      # utime + stime


def _busy_fraction(seconds: float) -> float:
    """Share of the machine's cores busy over the next ``seconds`` (nothing of ours runs meanwhile)."""
    a = _machine_busy_seconds()
    time.sleep(seconds)
    return (_machine_busy_seconds() - a) / (seconds * os.cpu_count())


def _wait_quiet(threshold: float, max_wait_s: float) -> float:
    """Wait (up to ``max_wait_s``) for a 5-s window in which other processes keep less than ``threshold`` of the
    cores busy; returns the last window's busy share."""
    t0 = time.perf_counter()
    busy = _busy_fraction(5.0)
    while busy > threshold and time.perf_counter() - t0 < max_wait_s:
        busy = _busy_fraction(5.0)
    return busy


def _run(case: str, tree: Path, timeout_s: float, quiet: float | None, quiet_wait_s: float) -> dict:
    env = {**os.environ, "PYTHONPATH": str(tree)}
    idle_share = _wait_quiet(quiet, quiet_wait_s) if quiet is not None else None
    before = _load()
    busy0 = _machine_busy_seconds()
    t = time.perf_counter()
    # its own session, so that the CPU time of the case and of every worker it starts can be told apart from
    # that of the other processes on the machine
    p = subprocess.Popen([sys.executable, str(HERE), "--case", case], env=env, stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, text=True, start_new_session=True)
    seen: dict[int, float] = {}
    while p.poll() is None:
        _session_cpu(p.pid, seen)
        if time.perf_counter() - t > timeout_s:
            p.kill()
        time.sleep(0.25)
    stdout, stderr = p.communicate()
    wall = time.perf_counter() - t
    busy1 = _machine_busy_seconds()
    if p.returncode != 0:
        raise RuntimeError(f"case {case} ({tree}) failed:\n{stderr[-3000:]}")
    out = json.loads(stdout.strip().splitlines()[-1])
    ours = sum(seen.values())        # (a process's last 0.25 s before it ended may be missed)
    others = max(0.0, (busy1 - busy0) - ours) / (wall * os.cpu_count())
    out.update(tree=str(tree), load_before=before, load_after=_load(), wall_s=wall, cpu_s=ours,
               others_share=others, busy_before_share=idle_share, started=time.strftime("%H:%M:%S"))
    return out


def _median(rows: list[dict], key: str) -> float | None:
    vals = [r[key] for r in rows if r.get(key) is not None]
    return statistics.median(vals) if vals else None


def _summary(results: dict) -> dict:
    out = {}
    for code, cases in results.items():
        node, map2, dask2 = cases.get("node", []), cases.get("map2", []), cases.get("dask2", [])
        s = {"per_node_ms": _median(node, "per_node_ms"), "reference_ms": _median(node, "reference_ms"),
             "per_node_over_reference": _median(node, "per_node_over_reference"),
             "flood_1proc_s": _median(node, "flood_s"), "boundaries_1proc_s": _median(node, "boundaries_s"),
             "seams_1proc_s": _median(node, "seam_check_s"),
             "flood_2proc_s": _median(map2, "flood_s"), "boundaries_2proc_s": _median(map2, "boundaries_s"),
             "flood_dask2_s": _median(dask2, "flood_s"), "boundaries_dask2_s": _median(dask2, "boundaries_s")}
        # the share of its processes' time a flood spent solving nodes: measured within one run, so the machine's
        # speed, which drifts between runs, cancels (speed-up = 2 x this share x the 1-process flood time / the
        # node work of the 2-process flood, the latter ratio being the workers' slowdown beside each other)
        for name, rows in (("2proc", map2), ("dask2", dask2)):
            shares = [r["flood_profile"]["busy_s"] / (r["flood_profile"]["processes"] * r["flood_s"])
                      for r in rows if r.get("flood_profile")]
            s[f"flood_busy_share_{name}"] = statistics.median(shares) if shares else None
        per_round = [a["flood_s"] / b["flood_s"] for a, b in zip(node, map2)]
        s["flood_speedup_2proc_per_round"] = per_round
        ceil = [c["ceiling"] for c in cases.get("ceiling", [])]
        s["ceiling_per_round"] = ceil
        s["ceiling"] = statistics.median(ceil) if ceil else None
        s["flood_speedup_over_ceiling_per_round"] = [f / c for f, c in zip(per_round, ceil)]
        for what in ("flood", "boundaries"):
            one = s[f"{what}_1proc_s"]
            for other in ("2proc", "dask2"):
                v = s[f"{what}_{other}_s"]
                s[f"{what}_speedup_{other}"] = one / v if one and v else None
        # the round whose 1- and 2-process runs shared the machine least with other processes
        pairs = [(max(a["others_share"], b["others_share"]), a, b) for a, b in zip(node, map2)]
        if pairs:
            share, a, b = min(pairs, key=lambda x: x[0])
            s["quietest_round"] = {"others_share_max": share, "flood_speedup_2proc": a["flood_s"] / b["flood_s"],
                                   "boundaries_speedup_2proc": a["boundaries_s"] / b["boundaries_s"],
                                   "flood_1proc_s": a["flood_s"], "flood_2proc_s": b["flood_s"],
                                   "boundaries_1proc_s": a["boundaries_s"], "boundaries_2proc_s": b["boundaries_s"]}
        out[code] = s
    if "new" in out and "old" in out:
        out["new_vs_old"] = {k: (out["old"][k] / out["new"][k]) if out["old"].get(k) and out["new"].get(k) else None
                             for k in ("flood_1proc_s", "flood_2proc_s", "boundaries_1proc_s", "boundaries_2proc_s")}
    return out


def _fmt(v, spec=".2f") -> str:
    return "-" if v is None else format(v, spec)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--case", choices=sorted(CASES), help=argparse.SUPPRESS)
    p.add_argument("--old", type=Path, default=None, help="a checkout of the code to compare with (its root)")
    p.add_argument("--rounds", type=int, default=3, help="rounds of every case (default 3; medians reported)")
    p.add_argument("--cases", nargs="+", default=["node", "ceiling", "map2", "dask2"],
                   choices=["node", "ceiling", "map2", "dask2"],
                   help="ceiling: bench_cores.py's measure of what two processes give, once per round (current tree)")
    p.add_argument("--no-levels", action="store_true", help="skip the (untimed) level and pickling profile")
    p.add_argument("--timeout", type=float, default=1800.0, help="seconds per case (default 1800)")
    p.add_argument("--quiet", type=float, default=None, metavar="SHARE",
                   help="before each case wait for a 5-s window in which other processes keep less than SHARE of "
                        "the cores busy (e.g. 0.1), at most --quiet-wait seconds")
    p.add_argument("--quiet-wait", type=float, default=600.0, metavar="S")
    p.add_argument("--out", type=Path, default=HERE.with_name("flooding.json"))
    args = p.parse_args(argv)
    if args.case:
        print(json.dumps(CASES[args.case]()))
        return 0
    trees = {"new": HERE.parents[1]}
    if args.old is not None:
        trees["old"] = args.old.resolve()
    results = {code: {} for code in trees}
    print(f"cores: {os.cpu_count()} (this process may use {len(os.sched_getaffinity(0))}); load average "
          f"{_load()}", flush=True)
    for r in range(args.rounds):
        order = list(trees) if r % 2 == 0 else list(reversed(trees))
        for case in args.cases:
            for code in order:
                if case in ("dask2", "ceiling") and code != "new":
                    continue
                row = _run(case, trees[code], args.timeout, args.quiet, args.quiet_wait)
                results[code].setdefault(case, []).append(row)
                if case == "ceiling":
                    print(f"round {r + 1} ceiling: {row['solves']} warm solves alone {row['alone_s']:.2f} s, two at "
                          f"once {' / '.join(f'{v:.2f}' for v in row['together_s'])} s: two processes give "
                          f"{row['ceiling']:.2f}x one  load {row['load_before']} -> {row['load_after']}", flush=True)
                    continue
                extra = (f"per node {row['per_node_ms']:.3f} ms = {row['per_node_over_reference']:.2f} x "
                         f"(warm solve {row['warm_solve_ms']:.3f} + measures {row['measures_ms']:.3f} ms)"
                         if case == "node" else "")
                print(f"round {r + 1} {case:6s} {code}: flood {row['flood_s']:6.1f} s, seams "
                      f"{_fmt(row.get('seam_check_s'), '.1f')} s, boundaries {_fmt(row.get('boundaries_s'), '.1f')} s"
                      f"  {extra}  load {row['load_before']} -> {row['load_after']}, other processes "
                      f"{100 * row['others_share']:.0f} % of the cores", flush=True)
    levels = None
    if not args.no_levels:
        levels = _run("levels", trees["new"], args.timeout, args.quiet, args.quiet_wait)
        prof, ipc = levels["flood_profile"], levels["ipc"]
        print(f"levels (new, 2 processes, untimed): {prof['levels']} levels (median {prof['median_level']:.0f} "
              f"nodes, largest {prof['largest_level']}), {prof['levels_in_process']} solved in the parent, "
              f"{prof['chunks']} chunks, {prof.get('early_targets', 0)} targets started before their level "
              f"({prof.get('early_used', 0)} of them used); parent: build {prof['build_s']:.2f} s, "
              f"merge {prof['merge_s']:.2f} s; solve wall {prof['solve_wall_s']:.1f} s with {prof['busy_s']:.1f} "
              f"process-seconds of solving; pickling {ipc['pickle_s'] + ipc['unpickle_s']:.2f} s for "
              f"{(ipc['task_bytes'] + ipc['result_bytes']) / 1e6:.1f} MB in {ipc['chunks']} chunks", flush=True)
    summary = _summary(results)
    for code in trees:
        s = summary[code]
        print(f"{code}: per node {_fmt(s['per_node_ms'], '.3f')} ms = {_fmt(s['per_node_over_reference'])} x the "
              f"reference ({_fmt(s['reference_ms'], '.3f')} ms); flood 1 proc {_fmt(s['flood_1proc_s'], '.1f')} s, "
              f"2 proc {_fmt(s['flood_2proc_s'], '.1f')} s ({_fmt(s['flood_speedup_2proc'])} x), Dask 2 "
              f"{_fmt(s['flood_dask2_s'], '.1f')} s ({_fmt(s['flood_speedup_dask2'])} x); boundaries 1 proc "
              f"{_fmt(s['boundaries_1proc_s'], '.1f')} s, 2 proc {_fmt(s['boundaries_2proc_s'], '.1f')} s "
              f"({_fmt(s['boundaries_speedup_2proc'])} x), Dask 2 {_fmt(s['boundaries_dask2_s'], '.1f')} s "
              f"({_fmt(s['boundaries_speedup_dask2'])} x)", flush=True)
    for code in trees:
        s = summary[code]
        if s.get("flood_busy_share_2proc") is not None:
            print(f"{code}: the 2-process flood kept its processes solving {100 * s['flood_busy_share_2proc']:.1f} % of "
                  f"the time (Dask: {_fmt(s.get('flood_busy_share_dask2') and 100 * s['flood_busy_share_dask2'], '.1f')}"
                  f" %); 1 / 2-process flood per round: "
                  + ", ".join(f"{v:.2f}" for v in s["flood_speedup_2proc_per_round"]) + " x"
                  + ("; what two processes gave in the same rounds: "
                     + ", ".join(f"{v:.2f}" for v in s["ceiling_per_round"]) + " x (flood / that: "
                     + ", ".join(f"{v:.2f}" for v in s["flood_speedup_over_ceiling_per_round"]) + ")"
                     if s.get("ceiling_per_round") else ""))
    for code in trees:
        q = summary[code].get("quietest_round")
        if q:
            print(f"{code}, quietest round (other processes at most {100 * q['others_share_max']:.0f} % of the cores): "
                  f"flood {q['flood_1proc_s']:.1f} / {q['flood_2proc_s']:.1f} s = {q['flood_speedup_2proc']:.2f} x, "
                  f"boundaries {q['boundaries_1proc_s']:.1f} / {q['boundaries_2proc_s']:.1f} s = "
                  f"{q['boundaries_speedup_2proc']:.2f} x")
    if "new_vs_old" in summary:
        print("old / new time: " + ", ".join(f"{k} {_fmt(v)}" for k, v in summary["new_vs_old"].items()))
    args.out.write_text(json.dumps({"command": " ".join([Path(sys.executable).name, *sys.argv]),
                                    "cores": os.cpu_count(), "trees": {k: str(v) for k, v in trees.items()},
                                    "summary": summary, "levels": levels, "results": results,
                                    "load_average_at_end": _load()}, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
