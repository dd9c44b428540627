"""A quiet, readable console: no third-party warning when a mesh is read, progress lines that
never run together, tables whose columns stay aligned with long case ids, ``status --filter``
and the grains and mass of each case in ``prepare --dry-run``."""

from __future__ import annotations

import threading
import time
import warnings

import numpy as np
import pytest

from slitflow.cli.status import table
from slitflow.runner.progress import say
from tests.conftest import slitflow_cli


def test_reading_an_ascii_stl_raises_no_warning(tmp_path):
    from slitflow.prepare.barrier import plane_mesh, write_stl
    from slitflow.stl import read_triangles

    # a text STL whose bytes 80-84, read as a binary triangle count, overflow 50 n in 32 bits
    path = tmp_path / "m.stl"
    write_stl(path, *plane_mesh(1.0, 0.6, 0.5))
    assert int.from_bytes(path.read_bytes()[80:84], "little") * 50 >= 2**32
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        pts, tris = read_triangles(path)
    assert len(tris) == 2 and np.allclose(pts[:, 0], 1.0)
    with np.errstate(over="raise"):  # the switch is for meshio's call alone
        with pytest.raises(FloatingPointError):
            np.uint32(2**31) * np.uint32(50)


class SlowStream:
    """A stream whose every write takes a moment, so that two threads printing at once would
    interleave between the text and its newline."""

    def __init__(self):
        self.writes: list[str] = []

    def write(self, text: str) -> int:
        time.sleep(0.002)
        self.writes.append(text)
        return len(text)

    def flush(self) -> None:
        pass


def test_progress_lines_from_two_workers_never_run_together():
    stream = SlowStream()

    def worker(name: str):
        for k in range(20):
            say(f"[0:00:0{k % 10}] {name} running", stream)

    threads = [threading.Thread(target=worker, args=(n,))
               for n in ("theta35_open", "theta35_closed")]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    text = "".join(stream.writes)
    lines = text.splitlines()
    assert len(lines) == 40 and all(ln.count("running") == 1 for ln in lines), lines
    assert all(w.endswith("\n") and w.count("\n") == 1 for w in stream.writes)


def test_status_table_stays_aligned_with_long_case_ids():
    sts = [{"id": "theta35_closed_friction0.577_restitution0.25_rep12", "state": "done",
            "reason": "quiescent", "sim_time": 6.5, "target_step": 100, "step": 81,
            "wall_time_s": 237.0, "restarts": 0},
           {"id": "theta35_Sr4", "state": "running", "reason": None, "sim_time": 1.25,
            "target_step": 100, "step": 16, "wall_time_s": 10.0, "restarts": 1,
            "progress": {"steps_per_s": 513.0, "eta_s": 161.0, "run_wall_s": 5.0}},
           {"id": "x", "state": "unknown", "reason": "unreadable", "error": "x/status.json: bad"}]
    lines = table(sts).splitlines()
    head, rows = lines[0], lines[1:4]
    # every column starts where its header starts
    for col in ("state", "reason"):
        at = head.index(col)
        assert all(r[at - 1] == " " and r[at] != " " for r in rows), (col, rows)
    for col in ("wall", "restarts"):  # numbers right-aligned under the header's end
        end = head.index(col) + len(col)
        assert all(r[end - 1] != " " and (len(r) == end or r[end] == " ") for r in rows[:2])
    assert lines[-1] == "1 done, 1 running, 1 unknown"


def test_status_filter_and_dry_run_table(tmp_path):
    toml = tmp_path / "s.toml"
    toml.write_text('preset = "smoke"\n[study]\nname = "s"\n[sweep.fields]\n'
                    '"contact.friction" = [0.4, 0.577]\n')
    res = slitflow_cli("prepare", str(toml), "--out", str(tmp_path / "s"), "--dry-run")
    assert res.returncode == 0 and res.stderr == "", res.stderr
    rows = res.stdout.splitlines()[1:]
    assert len(rows) == 4
    for r in rows:
        assert "150 grains" in r and " kg " in r and r.endswith("would write"), r
    assert len({r.index("150 grains") for r in rows}) == 1  # aligned
    assert not (tmp_path / "s").exists()
    res = slitflow_cli("prepare", str(toml), "--out", str(tmp_path / "s"))
    assert res.returncode == 0, res.stderr
    res = slitflow_cli("status", str(tmp_path / "s"), "--filter", "friction=0.577",
                       "--filter", "closed=false")
    assert res.returncode == 0, res.stderr
    out = res.stdout.splitlines()
    assert [ln.split()[0] for ln in out[1:-1]] == ["theta40_Sr4_friction0.577"]
    assert out[-1] == "1 pending"
    res = slitflow_cli("status", str(tmp_path / "s"), "--filter", "fric=1")
    assert res.returncode == 2 and res.stderr.startswith("error: --filter fric: unknown key")
