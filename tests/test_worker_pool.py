"""The local :class:`cpr_sim.parallel.WorkerPool` and its ``map``, which the flood and the boundaries use.

What a flood relies on: results in item order whatever order the workers finish in, every ``on_result``
call, messages larger than a pipe holds, a task's exception
raised in the caller with the pool still usable, a killed worker reported as :class:`WorkerDied` in one
line, shared objects read once per worker, and no process left after ``close``. (The interrupt behaviour
is in ``test_interrupts.py``.)
"""

from __future__ import annotations

import os
import time

import numpy as np
import pytest

from cpr_sim.parallel import WorkerDied, WorkerPool, shared


def _slow_square(i: int, delay: float) -> tuple[int, int]:
    time.sleep(delay)
    return i * i, os.getpid()


def _echo(a: np.ndarray) -> np.ndarray:
    return a * 2.0


def _fail_on(i: int) -> int:
    if i == 3:
        raise ValueError(f"item {i} is bad")
    return i


def _die_on(i: int) -> int:
    if i == 2:
        os._exit(3)
    time.sleep(0.05)
    return i


def _read_shared(ref, k: int) -> float:
    return float(shared(ref)[k])


@pytest.fixture
def pool():
    with WorkerPool(2) as p:
        yield p


def test_results_come_back_in_item_order_with_every_on_result(pool):
    # the early items are the slow ones, so the workers finish out of order
    items = [(i, 0.2 if i < 2 else 0.01) for i in range(9)]
    seen = []
    out = pool.map(_slow_square, items, star=True, on_result=lambda i, r: seen.append(i))
    assert [r[0] for r in out] == [i * i for i in range(9)]
    assert sorted(seen) == list(range(9))
    assert len({pid for _, pid in out}) == 2 and os.getpid() not in {pid for _, pid in out}


def test_messages_larger_than_a_pipe_holds(pool):
    # 3 MB each way per item: more than a pipe holds (64 KB to 1 MB)
    arrays = [np.full(400_000, float(k)) for k in range(5)]
    out = pool.map(_echo, arrays)
    for k, a in enumerate(out):
        assert a.shape == (400_000,) and np.all(a == 2.0 * k)


def test_a_task_error_is_raised_here_and_the_pool_stays_usable(pool):
    with pytest.raises(ValueError, match="item 3 is bad"):
        pool.map(_fail_on, range(8))
    assert pool.map(_fail_on, [0, 1, 2]) == [0, 1, 2]


def test_a_killed_worker_is_reported_in_one_line():
    with WorkerPool(2) as p:
        with pytest.raises(WorkerDied) as err:
            p.map(_die_on, range(6))
        assert "\n" not in str(err.value) and "rerun" in str(err.value)
        with pytest.raises(WorkerDied, match="not usable"):
            p.map(_die_on, [0])


def test_shared_objects_reach_every_worker_and_close_leaves_no_process():
    p = WorkerPool(2)
    ref = p.share(np.arange(10.0))
    assert p.map(_read_shared, [(ref, k) for k in range(10)], star=True) == [float(k) for k in range(10)]
    assert p.ready()
    pids = p.pids()
    assert len(pids) == 2
    p.close()
    assert p.pids() == []
    for pid in pids:            # reaped: no such process any more
        with pytest.raises(ProcessLookupError):
            os.kill(pid, 0)


def test_workers_that_cannot_start_say_why_in_one_line(tmp_path):
    """A script that floods on workers outside `if __name__ == "__main__":` makes every worker re-run it and
    fail while starting: the flood says so (not "killed or out of memory")."""
    import subprocess
    import sys

    script = tmp_path / "no_main_guard.py"
    script.write_text("from cpr_sim.energy import build_model\n"
                      "from cpr_sim.maps.flood import FloodSettings, default_grid, flood\n"
                      "from cpr_sim.params import load_robot\n"
                      "model = build_model(load_robot('rfrfr_paper_eq15'), variant='planar')\n"
                      "state = flood(model, default_grid('js', 121), settings=FloodSettings(progress=False), "
                      "workers=2)\n"
                      "print('flooded')\n")
    out = subprocess.run([sys.executable, str(script)], capture_output=True, text=True, timeout=600,
                         cwd=tmp_path)
    assert out.returncode != 0 and "flooded" not in out.stdout
    said = [ln for ln in out.stderr.splitlines() if ln.startswith("cpr_sim.parallel.WorkerDied:")]
    assert said and '__name__ == "__main__"' in said[-1], out.stderr[-2000:]
