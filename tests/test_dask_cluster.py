"""Dask for real: a scheduler and a worker as separate processes on a loopback TCP port.

The worker runs in another working directory than the client, so relative
``--out`` / ``--robot`` / ``--case`` paths only work if the client makes
them absolute before it sends tasks. Results must equal a local run. An
unreachable scheduler must fail within a few seconds with one line.
"""

from __future__ import annotations

import json
import os
import shutil
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest

from cpr_sim.cli import main
from cpr_sim.params import load_robot

DEFAULT_ROBOT = Path(load_robot().path)   # the packaged default robot file

REPO = Path(__file__).resolve().parents[1]
DASK = Path(sys.executable).with_name("dask")


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _wait_port(port: int, timeout_s: float) -> None:
    t0 = time.monotonic()
    while time.monotonic() - t0 < timeout_s:
        with socket.socket() as s:
            if s.connect_ex(("127.0.0.1", port)) == 0:
                return
        time.sleep(0.2)
    raise RuntimeError(f"the dask scheduler did not open port {port} within {timeout_s} s")


@pytest.fixture(scope="module")
def cluster(tmp_path_factory):
    """``dask scheduler`` + one ``dask worker`` (1 thread) in their own folder; yields the address."""
    if not DASK.is_file():
        pytest.fail(f"{DASK} not found: dask[distributed] is a dependency of cpr_sim")
    wd = tmp_path_factory.mktemp("worker_cwd")
    port = _free_port()
    addr = f"tcp://127.0.0.1:{port}"
    env = {**os.environ, "PYTHONPATH": str(REPO) + os.pathsep + os.environ.get("PYTHONPATH", "")}
    sched = subprocess.Popen([str(DASK), "scheduler", "--host", "127.0.0.1", "--port", str(port),
                              "--no-dashboard"], cwd=wd, env=env, stdout=subprocess.DEVNULL,
                             stderr=subprocess.DEVNULL, start_new_session=True)
    worker = None
    try:
        _wait_port(port, 60)
        worker = subprocess.Popen([str(DASK), "worker", addr, "--nworkers", "1", "--nthreads", "1",
                                   "--no-dashboard", "--host", "127.0.0.1"], cwd=wd, env=env,
                                  stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
        from dask.distributed import Client

        with Client(addr, timeout=30) as c:
            c.wait_for_workers(1, timeout=60)
        yield addr, wd
    finally:
        for p in (worker, sched):
            if p is not None:
                p.terminate()
                try:
                    p.wait(timeout=10)
                except subprocess.TimeoutExpired:
                    p.kill()


def _members(path: Path) -> list[dict]:
    return [{k: m[k] for k in ("n_b", "areas", "curves")} for m in json.loads(path.read_text())["members"]]


def test_sweep_on_a_real_cluster_with_relative_paths_equals_the_local_run(cluster, tmp_path, monkeypatch):
    addr, worker_cwd = cluster
    monkeypatch.chdir(tmp_path)
    shutil.copy(DEFAULT_ROBOT, "robot.toml")
    common = ["sweep", "--nb", "2", "8", "--grid", "9", "--robot", "robot.toml", "--no-plot", "--quiet"]
    assert main(common + ["--out", "on_dask", "--scheduler", addr]) == 0
    assert main(common + ["--out", "local", "--workers", "1"]) == 0
    assert (tmp_path / "on_dask" / "nb_008" / "flood.npz").is_file()
    assert not any(worker_cwd.iterdir()), "the worker wrote into its own working directory"
    dask_rows, local_rows = _members(tmp_path / "on_dask" / "sweep.json"), _members(tmp_path / "local" / "sweep.json")
    assert dask_rows == local_rows and len(dask_rows) == 2
    assert json.loads((tmp_path / "on_dask" / "sweep.json").read_text())["ran_on"].startswith("dask tcp://127.0.0.1")


def test_workspace_map_on_a_real_cluster_equals_the_local_run(cluster, tmp_path, monkeypatch):
    """The flood's levels and the boundary chunks go to the Dask worker (the model and the flooded state
    scattered to it once): the same map, bit for bit, as one local process."""
    import numpy as np

    addr, worker_cwd = cluster
    monkeypatch.chdir(tmp_path)
    common = ["workspace", "--space", "js", "--model", "planar", "--grid", "23", "--no-plot", "--quiet"]
    assert main(common + ["--out", "on_dask", "--scheduler", addr]) == 0
    assert main(common + ["--out", "local", "--workers", "1"]) == 0
    assert not any(worker_cwd.iterdir())
    summary = json.loads((tmp_path / "on_dask" / "summary.json").read_text())
    assert summary["timings_s"]["scheduler"] == addr
    for name in ("flood.npz", "curves.npz"):
        a, b = np.load(tmp_path / "on_dask" / name), np.load(tmp_path / "local" / name)
        keys = sorted(k for k in a.files if k != "meta_json")
        assert keys == sorted(k for k in b.files if k != "meta_json") and keys
        for k in keys:
            assert np.array_equal(a[k], b[k], equal_nan=True), (name, k)


def test_unreachable_scheduler_fails_in_seconds_before_any_work(tmp_path, capsys):
    port = _free_port()     # nothing listens there
    for cmd in (["sweep", "--nb", "8", "--grid", "9"], ["validate", "--case", "quick"],
                ["workspace", "--space", "js", "--grid", "9", "--no-plot"]):
        t0 = time.monotonic()
        code = main(cmd + ["--out", str(tmp_path / cmd[0]), "--quiet", "--scheduler", f"tcp://127.0.0.1:{port}",
                           "--scheduler-timeout", "1"])
        dt = time.monotonic() - t0
        err = capsys.readouterr().err
        assert code == 2 and err.count("\n") == 1 and "Traceback" not in err
        assert f"cannot reach the Dask scheduler at tcp://127.0.0.1:{port} within 1 s" in err
        # 1 s timeout + connection set-up; the old code waited 30 s (41 s for validate, which traced curves first)
        assert dt < 8.0, dt
        assert not list((tmp_path / cmd[0]).glob("**/*.json")), "work was done before connecting"


@pytest.mark.slow
def test_validate_on_a_real_cluster_with_relative_paths_equals_the_local_run(cluster, tmp_path, monkeypatch):
    """~3 min: the smallest real case through --scheduler, relative --case and --out, vs --jobs 1."""
    addr, worker_cwd = cluster
    monkeypatch.chdir(tmp_path)
    shutil.copy(REPO / "tests" / "data" / "mini_case.toml", "mini.toml")
    assert main(["validate", "--case", "mini.toml", "--out", "on_dask", "--quiet", "--scheduler", addr]) == 0
    assert main(["validate", "--case", "mini.toml", "--out", "local", "--quiet", "--jobs", "1"]) == 0
    assert not any(worker_cwd.iterdir())

    def results(out: Path) -> dict:
        res = {}
        for p in sorted(out.glob("*/*.json")):
            d = json.loads(p.read_text())
            d.pop("wall_s", None)
            d.pop("message", None)       # carries the wall time of the ramp
            integrity = d.pop("integrity", {})      # digests of records and files that hold wall times
            d["side_files"] = sorted(integrity.get("files", {}))
            res[p.relative_to(out).as_posix()] = d
        return res

    a, b = results(tmp_path / "on_dask"), results(tmp_path / "local")
    assert a == b and any(k.startswith("cases/") for k in a)
