"""Progress output: integer totals; in a log (stderr not a terminal) a few plain lines, no carriage returns."""

import io

from cpr_sim.progress import LogProgress, progress_bar


def test_log_progress_writes_few_plain_lines():
    buf = io.StringIO()
    p = LogProgress(770, "mujoco ramp", "sample", interval_s=3600.0, file=buf)
    for _ in range(770):
        p.update(1)
    p.close()
    out = buf.getvalue()
    assert "\r" not in out and out.count("\n") == 1           # only the final line within the interval
    assert out.startswith("mujoco ramp: 770/770 sample (100 %),") and out.rstrip().endswith("(done)")


def test_log_progress_reports_every_interval(monkeypatch):
    import cpr_sim.progress as P

    clock = iter(range(0, 10_000, 4))          # each call to monotonic advances 4 s
    monkeypatch.setattr(P.time, "monotonic", lambda: float(next(clock)))
    buf = io.StringIO()
    p = LogProgress(10, "flood", "node", interval_s=10.0, file=buf)
    for _ in range(10):
        p.update(1)
    p.close()
    lines = buf.getvalue().splitlines()
    assert 3 <= len(lines) <= 5 and all("/10 node" in line for line in lines)


def test_progress_bar_off_a_terminal_is_plain_and_can_be_silent(capsys):
    bar = progress_bar(5.0, "x", "step")          # pytest's stderr is not a TTY
    assert isinstance(bar, LogProgress) and bar.total == 5 and isinstance(bar.total, int)
    bar.update(5)
    bar.close()
    silent = progress_bar(5, "y", "step", enabled=False)
    silent.update(2)
    silent.close()
    err = capsys.readouterr().err
    assert "x: 5/5 step" in err and "y:" not in err
