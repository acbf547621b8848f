"""Where the compiled kernels are cached, and the one-line notice when they must be compiled."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numba
import pytest

from cpr_sim.energy.kernels import cache as nc
from cpr_sim.energy.kernels import newton as newton_kernel

PACKAGE_DIR = Path(nc.__file__).resolve().parent


def test_cache_root_follows_the_environment(monkeypatch, tmp_path):
    for var in ("NUMBA_CACHE_DIR", "CPR_SIM_CACHE_DIR", "XDG_CACHE_HOME"):
        monkeypatch.delenv(var, raising=False)
    if sys.platform.startswith("linux"):
        assert nc.cache_root() == Path.home() / ".cache" / "cpr_sim" / "numba"
        monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "xdg"))
        assert nc.cache_root() == tmp_path / "xdg" / "cpr_sim" / "numba"
    monkeypatch.setenv("CPR_SIM_CACHE_DIR", str(tmp_path / "mine"))
    assert nc.cache_root() == tmp_path / "mine"
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path / "numba"))   # the user's numba setting wins
    assert nc.cache_root() == tmp_path / "numba"


def test_kernels_cache_outside_the_package_and_only_they_do():
    nc.compile_kernels()   # loads from the cache, or compiles it (once per checkout)
    path = Path(newton_kernel.newton_kernel.stats.cache_path)
    assert path == nc.module_cache_dir() and PACKAGE_DIR not in path.parents
    assert any(path.glob("newton.newton_kernel-*.nbi"))
    assert nc.is_warm()
    assert numba.config.CACHE_DIR == os.environ.get("NUMBA_CACHE_DIR", "")  # other numba code: numba's default


_SMALL_KERNEL = "import numpy as np; from cpr_sim.energy.kernels import newton; newton._max_abs(np.ones(3))"


def _run_small_kernel(env: dict) -> str:
    env = {**os.environ, **env}
    env.pop("NUMBA_CACHE_DIR", None)
    out = subprocess.run([sys.executable, "-c", _SMALL_KERNEL], env=env, capture_output=True, text=True,
                         timeout=300)
    assert out.returncode == 0, out.stderr
    return out.stderr


def test_a_compile_says_so_in_one_line_a_cache_hit_says_nothing(tmp_path):
    """A fresh cache: the first (small) kernel that compiles prints the notice; the same call again loads it."""
    cache = {"CPR_SIM_CACHE_DIR": str(tmp_path / "fresh")}
    err = _run_small_kernel(cache)
    assert err.count("\n") == 1 and "compiling numerical kernels (once, about a minute" in err
    assert str(tmp_path / "fresh") in err
    assert _run_small_kernel(cache) == ""


@pytest.mark.skipif(os.environ.get("CPR_SIM_CACHE_DIR") is not None, reason="the environment sets the cache")
def test_setup_entry_point_reports_a_warm_cache(capsys):
    nc.compile_kernels()
    nc.main()
    assert "already compiled" in capsys.readouterr().err
