"""Ctrl-C (SIGINT to the process group) and SIGTERM stop long commands within 5 s and keep finished work.

The process boundary matters here (the signal reaches the parent and its
worker processes), so these tests start real processes in their own
process group. The fast test drives :func:`cpr_sim.parallel.map_tasks` and a
:class:`cpr_sim.parallel.WorkerPool` with tasks that write a file and then sleep for a minute: exiting within 5 s
means nobody waited for a running task. The slow test interrupts a real
``cpr-sim validate`` with worker processes, reruns it and compares with an
uninterrupted run.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
MINI_CASE = REPO / "tests" / "data" / "mini_case.toml"
#: the issue's requirement; the measured exits were 1.1-2.3 s (SIGTERM / SIGINT, validate, 2 workers)
EXIT_WITHIN_S = 5.0


def _sigint_default() -> None:
    """In the child: SIGINT at its default, so that Python installs its handler even when the test run itself
    was started with SIGINT ignored (a background job of a non-interactive shell inherits SIG_IGN)."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def _env() -> dict:
    return {**os.environ, "PYTHONPATH": str(REPO) + os.pathsep + os.environ.get("PYTHONPATH", "")}


def _wait_for(pred, timeout_s: float, proc: subprocess.Popen) -> None:
    t0 = time.monotonic()
    while not pred():
        if proc.poll() is not None:
            raise AssertionError(f"the process ended early (status {proc.returncode}): {proc.stderr.read()}")
        if time.monotonic() - t0 > timeout_s:
            os.killpg(proc.pid, signal.SIGKILL)
            raise AssertionError(f"nothing happened within {timeout_s} s")
        time.sleep(0.1)


def _stop(proc: subprocess.Popen, sig: int) -> tuple[int, float]:
    os.killpg(proc.pid, sig)
    t0 = time.monotonic()
    try:
        rc = proc.wait(timeout=30)
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
        raise AssertionError("the process did not stop within 30 s of the signal") from None
    return rc, time.monotonic() - t0


def _group_alive(pgid: int) -> list[int]:
    """Running (not zombie) processes of group ``pgid``, from /proc."""
    alive = []
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        if int(fields[2]) == pgid and fields[0] != "Z":
            alive.append(int(stat.parent.name))
    return alive


SCRIPT = textwrap.dedent("""
    import sys, time
    from pathlib import Path
    from cpr_sim.cli import _on_sigterm
    import signal
    from cpr_sim.parallel import map_tasks

    def task(i):
        Path(sys.argv[1], f"{i}.done").write_text("x")
        if i > 0:
            time.sleep(60)
        return i

    if __name__ == "__main__":
        signal.signal(signal.SIGTERM, _on_sigterm)
        try:
            if sys.argv[2] == "map_tasks":
                map_tasks(task, range(6), 2)
            else:
                from cpr_sim.parallel import WorkerPool
                with WorkerPool(2) as pool:
                    pool.map(task, range(6))
        except KeyboardInterrupt:
            print("stopped", file=sys.stderr)
            sys.exit(130)
""")


@pytest.mark.parametrize("how", ["map_tasks", "WorkerPool"])
@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM], ids=["SIGINT", "SIGTERM"])
def test_process_pool_stops_at_once_and_leaves_no_workers(tmp_path, sig, how):
    script = tmp_path / "run.py"
    script.write_text(SCRIPT)
    proc = subprocess.Popen([sys.executable, str(script), str(tmp_path), how], env=_env(), start_new_session=True, preexec_fn=_sigint_default,
                            stderr=subprocess.PIPE, text=True)
    _wait_for(lambda: len(list(tmp_path.glob("*.done"))) >= 2, 60, proc)
    rc, dt = _stop(proc, sig)
    assert rc == 130 and dt < EXIT_WITHIN_S, (rc, dt, proc.stderr.read())
    assert "stopped" in proc.stderr.read()
    time.sleep(0.5)
    assert not _group_alive(proc.pid), "worker processes outlived the interrupted parent"
    assert (tmp_path / "0.done").is_file()


def _task_results(out: Path) -> dict[str, dict]:
    """Task results without what differs between runs of the same inputs (timings)."""
    res = {}
    for p in sorted(out.glob("*/*.json")):
        d = json.loads(p.read_text())
        d.pop("wall_s", None)
        integrity = d.pop("integrity", {})          # digests of records and files that hold wall times
        d["side_files"] = sorted(integrity.get("files", {}))
        if "message" in d:
            d["message"] = d["message"].split(" wall")[0].split("simulated in")[0]
        res[p.relative_to(out).as_posix()] = d
    return res


@pytest.mark.slow
@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM], ids=["SIGINT", "SIGTERM"])
def test_validate_with_workers_stops_within_5s_and_resumes_to_the_same_results(tmp_path, sig):
    """~4 min: an interrupted `cpr-sim validate --jobs 2` of a small real case, its rerun, an uninterrupted run."""
    out = tmp_path / "interrupted"
    cmd = [sys.executable, "-m", "cpr_sim", "validate", "--case", str(MINI_CASE), "--quiet", "--jobs", "2"]
    proc = subprocess.Popen(cmd + ["--out", str(out)], env=_env(), start_new_session=True, preexec_fn=_sigint_default, stderr=subprocess.PIPE,
                            text=True)
    _wait_for(lambda: any((out / d).is_dir() and any((out / d).glob("*.json")) for d in ("cases", "stable")),
              300, proc)
    finished = set(_task_results(out))
    rc, dt = _stop(proc, sig)
    assert rc == (130 if sig == signal.SIGINT else 143) and dt < EXIT_WITHIN_S, (rc, dt)
    assert "results saved so far are kept" in proc.stderr.read()
    time.sleep(0.5)
    assert not _group_alive(proc.pid)
    kept = {k: (out / k).stat().st_mtime_ns for k in finished}
    subprocess.run(cmd + ["--out", str(out)], env=_env(), check=True, capture_output=True)
    assert all((out / k).stat().st_mtime_ns == t for k, t in kept.items()), "finished tasks were recomputed"
    ref = tmp_path / "uninterrupted"
    subprocess.run(cmd + ["--out", str(ref)], env=_env(), check=True, capture_output=True)
    assert _task_results(out) == _task_results(ref)


def test_validate_with_worker_processes_stops_within_5s_while_tasks_run(tmp_path):
    """The default-suite variant (~40 s): SIGINT to `cpr-sim validate --jobs 2` once its engine tasks run in
    worker processes (the curves are written first); it must exit 130 within 5 s and leave no worker behind."""
    out = tmp_path / "v"
    proc = subprocess.Popen([sys.executable, "-m", "cpr_sim", "validate", "--case", str(MINI_CASE), "--quiet",
                             "--jobs", "2", "--out", str(out)], env=_env(), start_new_session=True, preexec_fn=_sigint_default,
                            stderr=subprocess.PIPE, text=True)
    _wait_for(lambda: (out / "reference" / "curves.json").is_file(), 300, proc)
    time.sleep(3.0)                       # the two workers have started their ramps
    rc, dt = _stop(proc, signal.SIGINT)
    assert rc == 130 and dt < EXIT_WITHIN_S, (rc, dt)
    assert proc.stderr.read().strip().endswith("results saved so far are kept (rerun the same command to resume)")
    time.sleep(0.5)
    assert not _group_alive(proc.pid)
