"""A wheel installed outside the checkout works: package data found, outputs in the current directory.

The wheel is built from a copy of the source tree (so the checkout gets no
``build/`` or ``*.egg-info``), installed with ``--no-deps`` into a fresh
virtual environment whose only link to this one is a ``.pth`` file naming this
environment's site-packages (found from ``sysconfig`` at run time): that gives
the dependencies without the editable checkout, whose own ``.pth`` files are
not processed from a plain path entry. Every command runs from an empty
directory with ``PYTHONPATH`` removed, and the test checks that the imported
``cpr_sim`` is the wheel's.

In the default run ``NUMBA_DISABLE_JIT=1``: a fresh install compiles the
kernels for 2-5 minutes, which belongs to the slow variant
(``-m slow``: a fresh kernel cache, the compile notice and the first solve).
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import sysconfig
import venv
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
_IGNORE = shutil.ignore_patterns(".git", ".venv", "out", "runs", "build", "dist", "*.egg-info", "__pycache__",
                                 ".pytest_cache", ".benchmarks", "tests", "docs", "benchmarks")


@pytest.fixture(scope="module")
def installed(tmp_path_factory):
    """(venv bin directory, clean environment) of a fresh venv holding only the wheel."""
    root = tmp_path_factory.mktemp("wheel")
    # a PYTHONPATH naming a checkout would make pip take cpr_sim as installed already (its egg-info)
    clean = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "PYTHONHOME", "VIRTUAL_ENV")}
    src = root / "src"
    shutil.copytree(REPO, src, ignore=_IGNORE)
    wheels = root / "wheels"
    subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps", "--no-build-isolation", "--quiet",
                    "-w", str(wheels), str(src)], check=True, capture_output=True, timeout=600)
    (wheel,) = wheels.glob("cpr_sim-*.whl")
    env_dir = root / "venv"
    venv.EnvBuilder(with_pip=False).create(env_dir)
    vpy = env_dir / ("Scripts" if os.name == "nt" else "bin") / "python"
    subprocess.run([sys.executable, "-m", "pip", "--python", str(vpy), "install", "--no-deps", "--no-index",
                    "--quiet", str(wheel)], check=True, capture_output=True, timeout=600, env=clean)
    site = subprocess.run([str(vpy), "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"],
                          check=True, capture_output=True, text=True).stdout.strip()
    here = {sysconfig.get_paths()["purelib"], sysconfig.get_paths()["platlib"]}
    Path(site, "_cpr_sim_test_dependencies.pth").write_text("\n".join(sorted(here)) + "\n")
    return vpy.parent, clean, root


def _run(bindir: Path, env: dict, cwd: Path, *args: str, **extra_env: str) -> subprocess.CompletedProcess:
    exe = bindir / args[0]
    out = subprocess.run([str(exe), *args[1:]], cwd=cwd, env={**env, **extra_env}, capture_output=True,
                         text=True, timeout=900)
    assert out.returncode == 0, out.stderr[-2000:]
    return out


def test_installed_wheel_runs_from_an_empty_directory(installed, tmp_path):
    bindir, env, root = installed
    work = tmp_path / "empty"
    work.mkdir()
    where = _run(bindir, env, work, "python", "-c",
                 "import cpr_sim, cpr_sim.validation.cases as c; print(cpr_sim.__file__); print(c.case_names()); "
                 "print(c.load_case('quick').name)").stdout.split("\n")
    assert Path(where[0]).is_relative_to(root / "venv") and not Path(where[0]).is_relative_to(REPO), where[0]
    assert where[1] == "['full', 'quick']" and where[2] == "quick"

    res = json.loads(_run(bindir, env, work, "cpr-sim", "solve", "--q-a", "-40", "-140", "--json",
                          NUMBA_DISABLE_JIT="1").stdout)
    assert res["success"] and Path(res["robot"]).is_relative_to(root / "venv")
    _run(bindir, env, work, "cpr-sim", "export-mjcf")
    assert [p.name for p in work.iterdir()] == ["rfrfr_prototype.xml"]   # in the current directory, nothing else
    assert "--case" in _run(bindir, env, work, "cpr-sim", "validate", "--case", "quick", "--help").stdout
    assert not list((root / "venv").rglob("*.nbi"))   # nothing compiled into the installed package


@pytest.mark.slow
def test_first_run_of_a_fresh_install_compiles_once_and_says_so(installed, tmp_path):
    bindir, env, _ = installed
    cache = tmp_path / "cache"
    first = _run(bindir, env, tmp_path, "cpr-sim", "solve", "--q-a", "-40", "-140", "--json",
                 CPR_SIM_CACHE_DIR=str(cache))
    assert "compiling numerical kernels (once" in first.stderr
    second = _run(bindir, env, tmp_path, "cpr-sim", "solve", "--q-a", "-40", "-140", "--json",
                  CPR_SIM_CACHE_DIR=str(cache))
    assert second.stderr == "" and json.loads(second.stdout) == json.loads(first.stdout)
    assert any(cache.rglob("*.newton_kernel-*.nbi"))      # numba: <module>.<function>-<line>.<python>.nbi
