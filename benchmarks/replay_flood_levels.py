"""Where does the 2-process flood lose against one? Replay the real level tasks of a 200 x 200 spatial JS flood.

    .venv/bin/python benchmarks/replay_flood_levels.py --save /tmp/levels.pkl      # record once (~40 s)
    .venv/bin/python benchmarks/replay_flood_levels.py --load /tmp/levels.pkl [--rounds 2]
    .venv/bin/python benchmarks/replay_flood_levels.py --load /tmp/levels.pkl --ceiling [--rounds 3]

A one-process flood records the tasks of every level of 16 targets or more (the bulk of its work); the
replay then solves exactly those tasks again, without the flood's serial work between levels (claims,
predictions, merging), in several ways, alternating within each round so that all see the same machine:

* ``parent``: in this process, one level after another (the 1-process flood's node work);
* ``pool``: the level-synchronous schedule (the flood's before stop 24, which now also starts the next level's
  nodes early: ``cpr_sim.maps.flood_pool._Pipeline``) on a local pool of ``--processes`` workers (shuffled guided chunks,
  ``cpr_sim.maps.flood_levels._chunks``, ``WorkerPool.map``), and, with ``--variants``, other chunk rules (guided
  remaining / (d n) with a smallest chunk s);
* ``shared``: this process solves chunks too, beside ``--processes - 1`` pool workers that are handed the next
  chunk the moment they finish (a done-callback): the alternative of letting the caller work.

With ``--ceiling``, instead: every level solved in ``--processes`` independent processes at once against one
process alone (each process solves all levels; nothing is shared, there are no level barriers): the speed-up
the same node work reaches on this machine without the flood's synchronisation.

Printed per way: the median wall time over the rounds, the summed chunk times (busy), and parent / way, the
level work's speed-up; with the core count and load average. Nothing is written unless ``--save``.
"""

from __future__ import annotations

import argparse
import os
import pickle
import statistics
import sys
import threading
import time
from pathlib import Path

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")


def record(path: Path, grid_n: int) -> None:
    import cpr_sim.maps.flood as F
    from cpr_sim.energy import build_model
    from cpr_sim.params import load_robot

    model = build_model(load_robot(), variant="spatial")
    levels = []
    orig = F._solve_level

    def keep(model, tasks, rules, profile):
        if tasks.points.shape[0] >= 16:
            levels.append((rules, tasks))
        return orig(model, tasks, rules, profile)

    F._solve_level = keep
    t = time.perf_counter()
    F.flood(model, F.default_grid("js", grid_n), settings=F.FloodSettings(progress=False))
    F._solve_level = orig
    with open(path, "wb") as f:
        pickle.dump(levels, f, protocol=pickle.HIGHEST_PROTOCOL)
    print(f"recorded {len(levels)} levels, {sum(t.points.shape[0] for _, t in levels)} targets "
          f"in {time.perf_counter() - t:.1f} s -> {path}")


def level_parent(model, lv, rules, tasks) -> float:
    import cpr_sim.maps.flood_levels as F

    return F._solve_tasks(model, rules, tasks).seconds


def level_pool(pool, ref, lv, rules, tasks, rule) -> float:
    """The level on ``pool`` (a :class:`~cpr_sim.parallel.WorkerPool`) by the chunk rule ``rule``."""
    import cpr_sim.maps.flood_levels as F

    order, bounds = rule(tasks.points.shape[0], lv + 1)
    ordered = F._subset(tasks, order)
    items = [(ref, rules, F._slice(ordered, int(a), int(b))) for a, b in zip(bounds[:-1], bounds[1:])]
    return sum(r.seconds for r in pool.map(F._solve_chunk, items, star=True))


def level_shared(model, executor, ref, lv, rules, tasks, procs: int) -> float:
    """This process and ``executor``'s workers take the guided chunks in turn, as each becomes free."""
    import cpr_sim.maps.flood_levels as F

    busy = 0.0
    n = tasks.points.shape[0]
    order, bounds = F._chunks(n, procs, lv + 1, False)
    ordered = F._subset(tasks, order)
    lock, nxt, futs = threading.Lock(), [0], []

    def take():
        with lock:
            if nxt[0] >= bounds.size - 1:
                return None
            nxt[0] += 1
            return int(bounds[nxt[0] - 1]), int(bounds[nxt[0]])

    def hand_out(_done=None):
        c = take()
        if c is not None:
            f = executor.submit(F._solve_chunk, ref, rules, F._slice(ordered, *c))
            futs.append(f)
            f.add_done_callback(hand_out)

    for _ in range(procs - 1):
        hand_out()
    while (c := take()) is not None:
        busy += F._solve_tasks(model, rules, F._slice(ordered, *c)).seconds
    i = 0
    while i < len(futs):            # futs grows while the callbacks hand out the last chunks
        busy += futs[i].result().seconds
        i += 1
    return busy


def _replay_alone(path: str) -> tuple[float, float]:
    """(wall, CPU) seconds for every recorded level solved in this process (a ``--ceiling`` process)."""
    import cpr_sim.maps.flood_levels as F
    from cpr_sim.energy import build_model
    from cpr_sim.params import load_robot
    from cpr_sim.parallel import one_blas_thread

    with open(path, "rb") as f:
        levels = pickle.load(f)
    model = build_model(load_robot(), variant="spatial")
    with one_blas_thread():
        F._solve_tasks(model, *levels[0])                  # warm-up: the kernels and the first call
        t, c = time.perf_counter(), time.process_time()
        for rules, tasks in levels:
            F._solve_tasks(model, rules, tasks)
        return time.perf_counter() - t, time.process_time() - c


def ceiling(path: Path, rounds: int, processes: int) -> None:
    """The levels' node work in ``processes`` independent processes at once against one alone: the speed-up the
    flood's node work could reach on this machine with nothing shared and no level barriers."""
    import multiprocessing as mp

    ctx = mp.get_context("spawn")
    ratios = []
    for r in range(rounds):
        with ctx.Pool(1) as pool:
            alone = pool.apply(_replay_alone, (str(path),))[0]
        with ctx.Pool(processes) as pool:
            together = [w for w, _ in pool.map(_replay_alone, [str(path)] * processes)]
        ratios.append(processes * alone / max(together))
        print(f"ceiling round {r + 1}: alone {alone:.2f} s, {processes} at once "
              + " / ".join(f"{w:.2f}" for w in together) + f" s: {ratios[-1]:.3f} x (load average "
              f"{os.getloadavg()[0]:.2f})", flush=True)
    print(f"ceiling: median {statistics.median(ratios):.3f} x over {rounds} rounds; {os.cpu_count()} cores")


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--save", type=Path, default=None, help="record the levels of a 1-process flood into this file")
    p.add_argument("--load", type=Path, default=None, help="replay the levels recorded with --save")
    p.add_argument("--grid", type=int, default=200)
    p.add_argument("--processes", type=int, default=2)
    p.add_argument("--rounds", type=int, default=2)
    p.add_argument("--variants", action="store_true", help="also other guided chunk rules (d, s) = (3, 1), "
                                                            "(2, 1), (4, 2), (1.5, 2)")
    p.add_argument("--ceiling", action="store_true", help="instead: all levels in --processes independent "
                                                           "processes at once against one alone (no barriers)")
    args = p.parse_args(argv)
    if args.save is not None:
        record(args.save, args.grid)
        return 0
    if args.load is None:
        p.error("give --save FILE (record) or --load FILE (replay)")
    if args.ceiling:
        ceiling(args.load, args.rounds, args.processes)
        return 0
    import cpr_sim.maps.flood_levels as F
    from cpr_sim.energy import build_model
    from cpr_sim.maps.flood import flood_pool
    from cpr_sim.params import load_robot
    from cpr_sim.parallel import process_pool, warm_context

    with open(args.load, "rb") as f:
        levels = pickle.load(f)
    model = build_model(load_robot(), variant="spatial")
    n = args.processes
    rules = {"pool: the flood's chunks": lambda size, lv: F._chunks(size, n, lv, False)}
    if args.variants:
        for d, s in ((3.0, 1), (2.0, 1), (4.0, 2), (1.5, 2)):
            rules[f"pool: guided d={d:g} s={s}"] = (lambda size, lv, d=d, s=s: F._chunks(size, n, lv, False, div=d,
                                                                                        smallest=s))
    load0 = os.getloadavg()
    pool = flood_pool(n)
    helper = process_pool(n - 1, context=warm_context("cpr_sim.maps.warm_kernels"))
    try:
        while not pool.ready():
            time.sleep(0.05)
        ref = pool.share(model)
        warm = (ref, levels[0][0], F._slice(levels[0][1], 0, 4))
        pool.map(F._solve_chunk, [warm] * (2 * n), star=True)
        for f in [helper.submit(F._solve_chunk, *warm) for _ in range(2 * n)]:
            f.result()
        ways = {"parent": lambda lv, ru, ta: level_parent(model, lv, ru, ta)}
        for name, rule in rules.items():
            ways[name] = lambda lv, ru, ta, rule=rule: level_pool(pool, ref, lv, ru, ta, rule)
        ways[f"shared: this process + {n - 1} worker(s)"] = lambda lv, ru, ta: level_shared(model, helper, ref, lv,
                                                                                              ru, ta, n)
        names = list(ways)
        times: dict[str, list[tuple[float, float]]] = {}
        for r in range(args.rounds):
            acc = {k: [0.0, 0.0] for k in names}
            for lv, (ru, ta) in enumerate(levels):
                # every way solves the level in turn (rotated), so that all see the same machine
                for j in range(len(names)):
                    k = names[(lv + r + j) % len(names)]
                    t = time.perf_counter()
                    b = ways[k](lv, ru, ta)
                    acc[k][0] += time.perf_counter() - t
                    acc[k][1] += b
            for k in names:
                times.setdefault(k, []).append(tuple(acc[k]))
            print(f"round {r + 1} done (load average {os.getloadavg()[0]:.2f})", file=sys.stderr)
    finally:
        pool.close()
        helper.shutdown()
    base = statistics.median(w for w, _ in times["parent"])
    print(f"{len(levels)} levels, {sum(t.points.shape[0] for _, t in levels)} targets; {os.cpu_count()} cores, "
          f"load average {load0[0]:.2f} -> {os.getloadavg()[0]:.2f}; medians of {args.rounds} rounds")
    for name, rows in times.items():
        w, b = statistics.median(r[0] for r in rows), statistics.median(r[1] for r in rows)
        print(f"  {name:40s} wall {w:6.2f} s  busy {b:6.2f} s  speed-up {base / w:5.3f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
