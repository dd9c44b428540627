"""Parser tests on dumps that LIGGGHTS wrote (``tests/data``, read without the binary), and on
broken copies of them."""

from __future__ import annotations

import os
import shutil
import warnings
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from slitflow.io import DumpFormatError, dump, iter_frames, read_frames, resolve_dump_paths
from tests import io_fixtures
from tests.io_fixtures import DUMP_COLUMNS

data_case = io_fixtures.data_case  # the committed LIGGGHTS output

STEPS = io_fixtures.STEPS


@pytest.fixture(autouse=True, params=["c-kernel", "pandas"])
def backend(request, monkeypatch):
    """Every test runs with the compiled kernel and with the pandas fallback."""
    from slitflow.io.dump import numkernel

    if request.param == "c-kernel" and not numkernel.available():
        pytest.skip("slitflow.io.dump._numkernel is not built (the pandas path is used)")
    monkeypatch.setattr(dump.reader, "USE_C_KERNEL", request.param == "c-kernel")
    return request.param


def _reference(path: Path) -> list[tuple[int, np.ndarray]]:
    """Independent reader (plain Python) to compare the fast path against."""
    out, lines, i = [], Path(path).read_text().splitlines(), 0
    while i < len(lines):
        assert lines[i] == "ITEM: TIMESTEP"
        step, n = int(lines[i + 1]), int(lines[i + 3])
        rows = [[float(t) for t in ln.split()] for ln in lines[i + 9:i + 9 + n]]
        out.append((step, np.array(rows).reshape(n, len(lines[i + 8].split()) - 2)))
        i += 9 + n
    return out


def _series(case: Path) -> pd.DataFrame:
    return pd.read_csv(case / "post/series.txt", sep=" ")


def test_glob_sorted_numerically_and_counts_match_liggghts(data_case):
    frames = read_frames(str(data_case / "post/particles_*.dump"))
    assert [f.timestep for f in frames] == STEPS
    counts = np.array([f.natoms for f in frames])
    assert counts[0] == 108
    assert np.all(np.diff(counts) <= 0), "grains are only ever deleted"
    assert counts[0] - counts[6] > 10, "fix massflow/mesh deleted grains"
    assert counts[-1] == 0, "a zero-atom frame after the dump threshold"
    # LIGGGHTS' own atom count (fix print, column natoms) agrees up to step 6000
    ser = _series(data_case).set_index("step")["natoms"]
    for f in frames[1:7]:
        assert f.natoms == ser[f.timestep]
        assert len(f["x"]) == f.natoms


def test_values_columns_and_types(data_case):
    paths = resolve_dump_paths(data_case / "post/particles_*.dump")
    for path in paths[::2]:
        (fr,) = read_frames(path)
        ((step, ref),) = _reference(path)
        assert fr.timestep == step and fr.names == DUMP_COLUMNS
        got = np.column_stack([fr[c] for c in DUMP_COLUMNS]) if fr.natoms else ref
        np.testing.assert_array_equal(got, ref)
    fr = read_frames(paths[3])[0]
    assert fr["id"].dtype == np.int64 and fr["type"].dtype == np.int64
    assert fr["x"].dtype == np.float64 and fr["x"].flags.c_contiguous
    assert len(np.unique(fr["id"])) == fr.natoms
    np.testing.assert_allclose(fr["radius"], 0.05)
    np.testing.assert_allclose(fr["mass"], 2500 * 4 / 3 * np.pi * 0.05**3, rtol=1e-4)
    np.testing.assert_array_equal(fr.box, [[0, 3], [0, 2.1], [0, 1.35]])
    assert fr.boundary == "ff ff ff"
    assert fr.stack("x", "y", "z").shape == (fr.natoms, 3)
    empty = read_frames(paths[-1])[0]
    assert empty.natoms == 0 and empty["vx"].shape == (0,) and empty.names == DUMP_COLUMNS


def test_multiframe_file_other_column_order(data_case):
    down = read_frames(data_case / "post/downstream.dump")
    assert [f.timestep for f in down] == STEPS
    assert down[0].natoms == 0 and down[-1].natoms == 0
    assert down[0].names == "x y z id radius vx vy vz type mass".split()
    assert max(f.natoms for f in down) > 50
    for ref, fr in zip(_reference(data_case / "post/downstream.dump"), down, strict=True):
        assert ref[0] == fr.timestep
        if fr.natoms:
            np.testing.assert_array_equal(fr["vx"], ref[1][:, 5])
    # the same grains, as seen by the full per-step dump: ids and positions agree
    for fr in down:
        if fr.natoms == 0:
            continue
        (full,) = read_frames(data_case / f"post/particles_{fr.timestep}.dump")
        assert np.all(fr["vx"] > 0.5)
        pos = dict(zip(full["id"].tolist(), full["x"].tolist(), strict=True))
        assert [pos[i] for i in fr["id"].tolist()] == fr["x"].tolist()


def test_deleted_grains_are_the_passed_ones(data_case):
    passed = np.loadtxt(data_case / "post/passed_particles.txt", ndmin=2)
    first, last = read_frames([data_case / "post/particles_0.dump",
                               data_case / "post/particles_6000.dump"])
    gone = set(first["id"].tolist()) - set(last["id"].tolist())
    assert gone == set(passed[:, 0].astype(int).tolist())


def test_small_chunks_and_parts_give_identical_frames(data_case, monkeypatch):
    """Chunk and piece boundaries fall mid-line and mid-frame; nothing may change."""
    path = data_case / "post/downstream.dump"
    ref = read_frames(path)
    monkeypatch.setattr(dump.reader, "_PART", 700)
    for chunk in (97, 4096):
        got = list(dump.DumpReader(path, chunk_size=chunk, threads=2, mmap=False))
        assert [f.timestep for f in got] == [f.timestep for f in ref]
        for a, b in zip(ref, got, strict=True):
            for c in a.names:
                np.testing.assert_array_equal(a[c], b[c])


def test_resolve_paths(data_case, tmp_path):
    for s in (2000, 6000, 300):
        shutil.copy(data_case / f"post/particles_{s * 10 if s == 300 else s}.dump",
                    tmp_path / f"particles_{s}.dump")
    (tmp_path / "particles_boundingBox_2000.dump").write_text("not a dump\n")
    got = resolve_dump_paths([str(tmp_path / "particles_*.dump")])
    assert [p.name for p in got] == ["particles_300.dump", "particles_2000.dump",
                                     "particles_6000.dump"]
    with pytest.raises(FileNotFoundError):
        resolve_dump_paths(tmp_path / "nothing_*.dump")
    with pytest.raises(FileNotFoundError):
        resolve_dump_paths(tmp_path / "missing.dump")


# ---------------------------------------------------------------------------- broken dumps


def _lines(path: Path) -> list[str]:
    return path.read_text().splitlines(keepends=True)


def _frame_starts(lines: list[str]) -> list[int]:
    return [i for i, ln in enumerate(lines) if ln.startswith("ITEM: TIMESTEP")]


def test_truncated_mid_frame(data_case, tmp_path):
    lines = _lines(data_case / "post/downstream.dump")
    starts = _frame_starts(lines)
    k = 3  # frame index that gets cut (it has atoms)
    n = int(lines[starts[k] + 3])
    assert n > 10
    cut = starts[k] + 9 + n // 2
    text = "".join(lines[:cut]) + lines[cut][:7]  # cut in the middle of a number
    bad = tmp_path / "truncated.dump"
    bad.write_text(text)

    got = []
    with pytest.raises(DumpFormatError) as exc:
        for fr in iter_frames(bad):
            got.append(fr.timestep)
    assert got == STEPS[:3], "frames before the broken one are yielded first"
    assert exc.value.path == str(bad) and exc.value.line == cut + 1
    assert f"{bad}:{cut + 1}:" in str(exc.value) and "ends inside a frame" in str(exc.value)

    for use_mmap in (True, False):
        reader = dump.DumpReader(bad, on_error="ignore", mmap=use_mmap, chunk_size=1000)
        assert [f.timestep for f in reader] == STEPS[:3]
        assert len(reader.errors) == 1 and reader.errors[0].line == cut + 1


def test_truncated_in_header(data_case, tmp_path):
    lines = _lines(data_case / "post/downstream.dump")
    starts = _frame_starts(lines)
    bad = tmp_path / "cut_header.dump"
    bad.write_text("".join(lines[:starts[2] + 6]))
    reader = iter_frames(bad, on_error="ignore")
    assert [f.timestep for f in reader] == STEPS[:2]
    assert len(reader.errors) == 1 and "BOX BOUNDS" in reader.errors[0].reason


@pytest.mark.parametrize(
    "how, reason",
    [
        ("garbage", "not a number"),
        ("missing", "expected 13 values"),
        ("extra", "expected 13 values"),
        ("blank", "expected 13 values"),
    ],
)
def test_corrupt_atom_line_in_a_glob(data_case, tmp_path, how, reason):
    for s in (1000, 2000, 3000):
        shutil.copy(data_case / f"post/particles_{s}.dump", tmp_path)
    bad = tmp_path / "particles_2000.dump"
    lines = _lines(bad)
    i = 9 + 100  # 0-based index of an atom line
    if how == "garbage":
        lines[i] = "1 1 0.2 0.3 @#!garbage 0 0 0 0 0 0 0.05 1.3 \n"
    elif how == "missing":
        lines[i] = " ".join(lines[i].split()[:-1]) + " \n"
    elif how == "extra":
        lines[i] = lines[i].rstrip("\n") + "7 \n"
    else:
        lines[i] = "\n"
    bad.write_text("".join(lines))

    with pytest.raises(DumpFormatError) as exc:
        list(iter_frames(str(tmp_path / "particles_*.dump")))
    assert exc.value.line == i + 1 and exc.value.path == str(bad)
    assert reason in exc.value.reason

    reader = iter_frames(str(tmp_path / "particles_*.dump"), on_error="warn")
    with warnings.catch_warnings(record=True) as w:
        warnings.simplefilter("always")
        steps = [f.timestep for f in reader]
    assert steps == [1000, 3000], "the other files are still read"
    assert len(reader.errors) == 1 and any(f"{bad}:{i + 1}" in str(x.message) for x in w)


def test_bad_header_value_and_resync(data_case, tmp_path):
    lines = _lines(data_case / "post/downstream.dump")
    starts = _frame_starts(lines)
    lines[starts[2] + 3] = "many\n"  # NUMBER OF ATOMS of frame 2
    bad = tmp_path / "bad_header.dump"
    bad.write_text("".join(lines))
    for use_mmap in (True, False):
        reader = dump.DumpReader(bad, on_error="ignore", mmap=use_mmap, chunk_size=500)
        steps = [f.timestep for f in reader]
        assert steps == [s for s in STEPS if s != STEPS[2]]
        (err,) = reader.errors
        assert err.line == starts[2] + 4 and "number of atoms" in err.reason
        later = [f for f in reader if f.timestep == STEPS[4]][0]
        assert lines[later.line - 1].startswith("ITEM: TIMESTEP")  # line numbers stay right


def test_nan_values_are_data_not_errors(data_case, tmp_path):
    src = data_case / "post/particles_5000.dump"
    lines = _lines(src)
    toks = lines[20].split()
    toks[5] = "nan"
    toks[6] = "-nan"
    lines[20] = " ".join(toks) + " \n"
    bad = tmp_path / "particles_5000.dump"
    bad.write_text("".join(lines))
    (fr,) = read_frames(bad)
    (ref,) = read_frames(src)
    assert np.isnan(fr["vx"][11]) and np.isnan(fr["vy"][11])
    np.testing.assert_array_equal(np.delete(fr["vx"], 11), np.delete(ref["vx"], 11))


def test_wrong_atom_count_declared(data_case, tmp_path):
    lines = _lines(data_case / "post/downstream.dump")
    starts = _frame_starts(lines)
    k = 3
    n = int(lines[starts[k] + 3])
    assert n > 10
    lines[starts[k] + 3] = f"{n + 2}\n"  # frame k claims 2 atoms more than it has
    bad = tmp_path / "count.dump"
    bad.write_text("".join(lines))
    for use_mmap in (True, False):
        reader = dump.DumpReader(bad, on_error="ignore", mmap=use_mmap, chunk_size=700)
        frames = list(reader)
        assert [f.timestep for f in frames] == STEPS[:k] + STEPS[k + 1:]
        (err,) = reader.errors
        assert err.line == starts[k + 1] + 1  # where the next frame's ITEM: TIMESTEP is
        assert [f.line for f in frames[k:]] == [i + 1 for i in starts[k + 1:]]


MEM_PROBE = r"""
import resource, sys
import numpy, pandas  # imported before the baseline
from slitflow.io import dump, iter_frames
dump.reader._RELEASE = 4 << 20
r0 = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
frames = rows = 0
for fr in iter_frames(sys.argv[1], on_error=sys.argv[2]):
    frames += 1
    rows += fr.natoms
r1 = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
print(frames, rows, (r1 - r0) // 1024)
"""


def test_memory_stays_bounded(data_case, tmp_path, backend):
    """A 60 MB dump (LIGGGHTS frames repeated) is streamed: peak RSS grows far less than that."""
    import subprocess
    import sys

    frames = [p.read_bytes() for p in resolve_dump_paths(data_case / "post/particles_*.dump")]
    big = tmp_path / "big.dump"
    rows = nframes = 0
    with open(big, "wb") as f:
        while f.tell() < 60e6:
            for fr in frames:
                head, _, rest = fr.partition(b"\n")
                step, _, rest = rest.partition(b"\n")
                f.write(head + b"\n" + str(nframes).encode() + b"\n" + rest)
                rows += int(rest.split(b"\n")[1])
                nframes += 1
    size_mb = big.stat().st_size / 2**20
    env = dict(os.environ, SLITFLOW_CPARSER="1" if backend == "c-kernel" else "0")
    out = subprocess.run([sys.executable, "-c", MEM_PROBE, str(big), "raise"], check=True,
                         capture_output=True, text=True, timeout=300, env=env).stdout.split()
    assert [int(out[0]), int(out[1])] == [nframes, rows]
    # measured: ~10 MB; ~65 MB if the consumed pages were kept (the whole file)
    assert int(out[2]) < size_mb / 2, f"peak RSS grew {out[2]} MB for a {size_mb:.0f} MB dump"
