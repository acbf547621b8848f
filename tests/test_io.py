"""cpr_sim.io and cpr_sim.parallel: atomic files with the usual permissions, readers that name the file,
fingerprints that say what differs, the worker count rule and map_tasks' order."""

from __future__ import annotations

import os
import stat

import numpy as np
import pytest

from cpr_sim.io import (ResultFileError, StaleResultError, check_fingerprint, fingerprint, load_npz, read_json,
                        write_json, write_npz, write_text)
from cpr_sim.parallel import map_tasks, worker_count


def test_atomic_writes_use_the_umask_not_0600_and_leave_no_temporary(tmp_path):
    old = os.umask(0o022)
    try:
        for p in (write_json(tmp_path / "a.json", {"x": np.float64(1.5), "y": np.arange(2)}),
                  write_text(tmp_path / "b.txt", "hi"), write_npz(tmp_path / "c.npz", z=np.zeros(3))):
            assert stat.S_IMODE(p.stat().st_mode) == 0o644, p
    finally:
        os.umask(old)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.json", "b.txt", "c.npz"]
    assert read_json(tmp_path / "a.json") == {"x": 1.5, "y": [0, 1]}


def test_a_failed_write_keeps_the_old_file(tmp_path):
    p = write_json(tmp_path / "a.json", {"v": 1})
    with pytest.raises(TypeError):
        write_json(p, {"v": object()})
    assert read_json(p) == {"v": 1} and len(list(tmp_path.iterdir())) == 1


@pytest.mark.parametrize("data,text", [(b"", "empty file"), (b'{"a": [1', "not valid JSON"),
                                       (b"\xff\xfe\x00", "not a text file")])
def test_read_json_names_the_file(tmp_path, data, text):
    p = tmp_path / "r.json"
    p.write_bytes(data)
    with pytest.raises(ResultFileError, match=rf"r\.json: {text}"):
        read_json(p)


def test_load_npz_names_the_file(tmp_path):
    p = tmp_path / "m.npz"
    write_npz(p, a=np.ones(2))
    raw = p.read_bytes()
    p.write_bytes(raw[:-20])
    with pytest.raises(ResultFileError, match=r"m\.npz: corrupt or truncated npz file"):
        load_npz(p)
    write_npz(p, a=np.ones(2))
    with pytest.raises(ResultFileError, match=r"missing array\(s\) b"):
        load_npz(p, required=("b",))


def test_fingerprint_names_what_differs():
    from cpr_sim import load_robot

    r = load_robot()
    a = fingerprint(robot=r, variant="planar", modes=4, seed=[0.0, -0.45])
    assert fingerprint(robot=load_robot(), variant="planar", modes=4, seed=[0.0, -0.45])["digest"] == a["digest"]
    check_fingerprint(a, a, "D")
    b = fingerprint(robot=r, variant="planar", modes=6, seed=[0.0, -0.45])
    with pytest.raises(StaleResultError, match=r"^D holds results of another number of modes \(number of modes: "
                                               r"modes = 4 there, modes = 6 now\); use another --out or --force$"):
        check_fingerprint(a, b, "D")
    c = fingerprint(robot=r.replace({"chains.connecting_constraints": 16}), variant="planar", modes=4,
                    seed=[0.0, -0.45])
    with pytest.raises(StaleResultError, match=r"another robot parameters .*n_b = 8.* there, .*n_b = 16"):
        check_fingerprint(a, c, "D")
    with pytest.raises(StaleResultError, match="no fingerprint"):
        check_fingerprint(None, a, "D")
    # a robot edited in place (same label: no detail) and another seed: the headline names the part it details
    d = fingerprint(robot=r.replace({"end_effector.mass_kg": 0.4}), variant="planar", modes=4, seed=[0.0, -0.3])
    with pytest.raises(StaleResultError, match=r"^D holds results of another seed \(seed: seed = \[0.0, -0.45\] there, "
                                               r"seed = \[0.0, -0.3\] now\); also differs: robot parameters; use"):
        check_fingerprint(a, d, "D")


def test_results_of_other_code_are_stale(monkeypatch):
    """The package's code is part of every fingerprint: an edited checkout or another release refuses the results
    of the old code (named in the message); a fingerprint of the inputs alone (code=False) does not change."""
    import cpr_sim.io as io

    a = fingerprint(modes=4)
    inputs = fingerprint(modes=4, code=False)
    assert io.source_digest() in a["labels"]["cpr_sim"]
    monkeypatch.setattr(io, "source_digest", lambda: "0123456789ab")
    b = fingerprint(modes=4)
    assert b["digest"] != a["digest"] and fingerprint(modes=4, code=False) == inputs
    with pytest.raises(StaleResultError, match=r"cpr_sim version and code: cpr_sim .* \(code .*\) there, "
                                               r"cpr_sim .* \(code 0123456789ab\) now"):
        check_fingerprint(a, b, "D")


def test_worker_count_rule():
    assert worker_count(None) >= 1 and worker_count(3) == 3
    for bad in (0, -2, 1.5, True):
        with pytest.raises(ValueError, match="--jobs must be"):
            worker_count(bad)


def _square(x: int) -> int:
    return x * x


def test_map_tasks_keeps_item_order_serially_and_in_processes():
    seen = []
    assert map_tasks(_square, range(5), "serial", on_result=lambda i, r: seen.append(i)) == [0, 1, 4, 9, 16]
    assert seen == list(range(5))
    assert map_tasks(_square, range(7), 2) == [i * i for i in range(7)]


def test_remove_temporaries_removes_only_atomic_write_leftovers(tmp_path):
    from cpr_sim.io import remove_temporaries

    (tmp_path / "cases").mkdir()
    left = tmp_path / "cases" / ".T2a_00.json.ab12cd_9.tmp"
    left.write_text("{")
    keep = [tmp_path / ".mine.tmp", tmp_path / "cases" / "T2a_00.json"]
    for k in keep:
        k.write_text("x")
    assert remove_temporaries(tmp_path) == 1 and not left.exists() and all(k.exists() for k in keep)
