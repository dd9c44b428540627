"""Every example deck of Debian's ``liggghts-doc`` that runs here, run briefly, and every dump
it wrote converted to HDF5 and ParaView (``docs/dump-formats.md`` records the table).

Why: ``slitflow convert`` is offered for any LIGGGHTS dump, so it is tested on what LIGGGHTS'
own tutorials write -- ``custom/vtk`` files with a column listed twice, ``mesh/stl`` and
``mesh/vtk`` files of moving and stressed meshes, SPH columns -- not only on slitflow's decks.
The decks are copied into tmp_path, their ``run N`` lines cut to a couple of hundred steps and
their dump intervals to 50 steps. Besides the decks as shipped, a few are also run with their
``custom/vtk`` line turned into ``dump custom`` (the text dump with the repeated column), with
one file per step and MPI rank (``%``, 2 ranks), and gzip-compressed.

The atom count of every converted frame is checked against the count written in the source
file (``NUMBER OF ATOMS``, ``POINTS``/``POLYGONS``, facets), read independently here.
"""

from __future__ import annotations

import contextlib
import glob
import gzip
import io
import os
import re
import shutil
import subprocess
from pathlib import Path

import h5py
import pytest

from slitflow import liggghts
from slitflow.cli import main as slitflow_main

pytestmark = [pytest.mark.liggghts]

SRC = Path("/usr/share/doc/liggghts/examples/LIGGGHTS/Tutorials_public")
STEPS, EVERY = 200, 50
#: Decks not run, with the reason (docs/dump-formats.md repeats it).
SKIP = {
    "ParScale/fluidizedBedTempParScale/in.DEM": "an include file of the two decks beside it",
    "ParScale/fluidizedBedTempParScale/in.liggghts_run":
        "continues from in.liggghts_init's restart file and needs the ParScale coupling",
    "ParScale/fluidizedBedTempParScale/pascal/in.pascal": "ParScale's input, not a LIGGGHTS deck",
    "ParScale/heatTransferBed_paScal/pascal/in.pascal": "ParScale's input, not a LIGGGHTS deck",
    "ParScale/heatTransferBed_paScal/in.liggghts":
        "LIGGGHTS 3.8 stops: 'invalid radius random style' (a ParScale-era template)",
    "contactModels/in.oldModels": "LIGGGHTS 3.8 stops: 'Invalid pair style' (pre-3.0 syntax)",
    "superquadric/in.particle_particle":
        "LIGGGHTS 3.8 stops: 'Invalid atom style' (superquadric is not in Debian's build)",
    "insert_stream/in.insert_stream_reset_timestep": "needs the restart file of a full "
                                                     "in.insert_stream run",
    "hydrogel_multicontact/in.hydrogel_multicontact":
        "7 s of CPU even at 200 steps; in.hydrogel_default writes the same dump styles",
}
DECKS = sorted(p.relative_to(SRC).as_posix() for p in SRC.rglob("in.*")) if SRC.is_dir() else []
#: (deck, how): extra runs of shipped decks with the dump line changed.
VARIANTS = [("cohesion/in.cohesion", "custom"), ("sph_1/in.sph_1", "custom"),
            ("packing/in.packing", "mpi2"), ("meshGran/in.meshGran", "gzip")]

_RUN = re.compile(r"^(\s*run\s+)(\S+)(.*)$")
_DUMP = re.compile(r"^(\s*dump\s+\S+\s+\S+\s+(\S+)\s+)(\S+)(\s+)(\S+)(.*)$")


def rewrite(text: str, how: str = "") -> str:
    """Short runs: every ``run N`` at most STEPS steps (``upto`` targets shifted to match),
    every dump every EVERY steps; ``how`` changes the ``custom/vtk`` dump lines."""
    out, cur = [], 0
    for line in text.splitlines():
        code = line.split("#")[0]
        m = _RUN.match(code)
        if m:
            if "upto" in m.group(3).split():
                cur += STEPS
                line = f"{m.group(1)}{cur}{m.group(3)}"
            else:
                n = int(m.group(2)) if m.group(2).isdigit() else STEPS
                n = min(n, STEPS)
                cur += n
                line = f"{m.group(1)}{n}{m.group(3)}"
        m = _DUMP.match(code)
        if m:
            style, fname = m.group(2), m.group(5)
            if how in ("custom", "mpi2") and style == "custom/vtk":
                style = "custom"
                stem = fname.rsplit(".", 1)[0]
                fname = (stem.replace("*", "") + ".dump" if how == "custom"
                         else stem + ".%.dump")
                head = m.group(1).replace("custom/vtk", "custom")
            else:
                head = m.group(1)
            line = f"{head}{EVERY}{m.group(4)}{fname}{m.group(6)}"
        out.append(line)
    return "\n".join(out) + "\n"


def dump_lines(deck: str) -> list[tuple[str, str]]:
    """(style, file pattern) of every dump line of a deck."""
    out = []
    for line in deck.splitlines():
        m = _DUMP.match(line.split("#")[0])
        if m:
            out.append((m.group(2), m.group(5)))
    return out


def run_deck(rel: str, tmp: Path, how: str = "") -> tuple[Path, str]:
    src = SRC / rel
    work = tmp / (rel.replace("/", "_") + (f"-{how}" if how else ""))
    shutil.copytree(src.parent, work)
    deck = work / src.name
    deck.write_text(rewrite(deck.read_text(), how))
    (work / "post").mkdir(exist_ok=True)
    for f in (work / "post").iterdir():
        if f.is_file():
            f.unlink()
    cmd = liggghts.command(src.name, "log.lammps", ranks=2 if how == "mpi2" else 1)
    res = subprocess.run(cmd, cwd=work, capture_output=True, text=True, timeout=120,
                         stdin=subprocess.DEVNULL)
    err = next((ln for ln in res.stdout.splitlines() if ln.startswith("ERROR")), "")
    assert res.returncode == 0, f"{rel}: liggghts exit {res.returncode}: {err}"
    return work, deck.read_text()


def source_counts(files: list[str]) -> list[int]:
    """Rows per frame as the source files declare them, read without slitflow.io."""
    counts = []
    for f in files:
        raw = Path(f).read_bytes()
        text = (gzip.decompress(raw) if raw[:2] == b"\x1f\x8b" else raw).decode("latin-1")
        if text.startswith("ITEM:"):
            counts += [int(n) for n in re.findall(r"ITEM: NUMBER OF ATOMS\n(\d+)", text)]
        elif text.lstrip().startswith("solid"):
            counts.append(text.count("facet normal"))
        else:
            m = re.search(r"^POLYGONS (\d+) (\d+)", text, re.MULTILINE)
            counts.append(int(m.group(1)) - 1 if m else
                          int(re.search(r"^POINTS (\d+)", text, re.MULTILINE).group(1)))
    return counts


def convert(files: list[str], fmt: str, out: Path) -> tuple[int, str]:
    buf_out, buf_err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(buf_out), contextlib.redirect_stderr(buf_err):
        rc = slitflow_main(["convert", *files, "--to", fmt, "--out", str(out)])
    return rc, (buf_out.getvalue() + buf_err.getvalue()).strip()


def check_dumps(work: Path, deck_text: str, tmp: Path, label: str) -> list[str]:
    """Convert every dump the deck wrote; returns table rows."""
    rows = []
    lines = dump_lines(deck_text)
    for style, fname in lines:
        files = set(glob.glob(str(work / fname.replace("%", "*"))))
        for _, other in lines:  # 'x*.vtk' also matches 'x_mesh*.vtk' of another dump line
            if other != fname:
                narrower = set(glob.glob(str(work / other.replace("%", "*"))))
                if narrower < files:
                    files -= narrower
        files = sorted((f for f in files if "boundingBox" not in f),
                       key=lambda f: [int(x) for x in re.findall(r"\d+", os.path.basename(f))])
        if label.endswith("gzip"):
            for f in files:
                Path(f + ".gz").write_bytes(gzip.compress(Path(f).read_bytes()))
                os.unlink(f)
            files = [f + ".gz" for f in files]
        assert files, f"{label}: dump {style} {fname} wrote no file"
        expect = source_counts(files)
        if style == "custom" and "%" in fname:  # ranks of one step are merged into one frame
            per_step: dict[int, int] = {}
            for f, n in zip(files, expect, strict=True):
                step = int(re.findall(r"\d+", os.path.basename(f))[-2])
                per_step[step] = per_step.get(step, 0) + n
            expect = [per_step[s] for s in sorted(per_step)]
        results = []
        for fmt in ("h5", "pvd"):
            out = tmp / f"conv-{label.replace('/', '_')}-{fmt}-{len(rows)}"
            rc, msg = convert(files, fmt, out)
            assert "Traceback" not in msg
            assert rc == 0, f"{label}: {style} {fname} --to {fmt}: {msg}"
            n = int(re.search(r"\((\d+) frames", msg).group(1))
            assert n == len(expect), f"{label} {fname}: {n} frames, files declare {len(expect)}"
            if fmt == "h5":
                with h5py.File(next(out.glob("*.h5"))) as h5:
                    got = h5["frames/count"][...].tolist()
                assert got == expect, f"{label} {fname}: rows per frame {got} != {expect}"
            else:
                assert len(list(out.rglob("*.vtp"))) == n
            results.append(fmt)
        note = " (repeated column dropped)" if "listed more than once" in msg else ""
        rows.append(f"| {label} | `dump {style}` `{fname}` | {len(files)} | "
                    f"{len(expect)} | {min(expect)}-{max(expect)} | h5, pvd: ok{note} |")
    return rows


@pytest.mark.skipif(not DECKS, reason="liggghts-doc is not installed (apt-get install "
                                      "liggghts-doc)")
def test_every_example_deck_converts(tmp_path, has_liggghts, capsys):
    table = ["| deck | dump | files | frames | rows per frame | result |",
             "|---|---|---|---|---|---|"]
    for rel in DECKS:
        if rel in SKIP:
            table.append(f"| {rel} | - | - | - | - | skipped: {SKIP[rel]} |")
            continue
        work, text = run_deck(rel, tmp_path)
        if not dump_lines(text):
            table.append(f"| {rel} | (no dump line) | - | - | - | nothing to convert |")
            continue
        table += check_dumps(work, text, tmp_path, rel)
    for rel, how in VARIANTS:
        if how != "mpi2":  # test_the_per_rank_dump_of_two_ranks_converts, in the serial pass
            work, text = run_deck(rel, tmp_path, how)
            table += check_dumps(work, text, tmp_path, f"{rel} {how}")
    assert not set(SKIP) - set(DECKS), "a skipped deck is no longer shipped"
    report = "\n".join(table)
    with capsys.disabled():
        print("\n" + report)
    if os.environ.get("SLITFLOW_CORPUS_TABLE"):
        Path(os.environ["SLITFLOW_CORPUS_TABLE"]).write_text(report + "\n")
    assert sum("ok" in r for r in table) >= 20


@pytest.mark.skipif(not DECKS, reason="liggghts-doc is not installed")
@pytest.mark.serial  # two MPI ranks spin while they wait: no other test beside them
def test_the_per_rank_dump_of_two_ranks_converts(tmp_path, has_liggghts, capsys):
    """The ``mpi2`` variants: a ``%`` dump written by two ranks, one file per rank and step,
    read back as one frame per step (its row goes at the end of ``SLITFLOW_CORPUS_TABLE``)."""
    rows = []
    for rel, how in VARIANTS:
        if how == "mpi2":
            work, text = run_deck(rel, tmp_path, how)
            rows += check_dumps(work, text, tmp_path, f"{rel} {how}")
    with capsys.disabled():
        print("\n" + "\n".join(rows))
    if os.environ.get("SLITFLOW_CORPUS_TABLE"):
        with open(os.environ["SLITFLOW_CORPUS_TABLE"], "a") as out:
            out.write("\n".join(rows) + "\n")
    assert rows and all("ok" in r for r in rows), rows


@pytest.mark.skipif(not DECKS, reason="liggghts-doc is not installed")
def test_tutorial_dump_with_repeated_column_and_truncated_copy(tmp_path, has_liggghts):
    """cohesion's own dump line (``id type type x y z ...``) as a text dump: every frame with
    its 250 atoms; a copy cut in the middle of a frame keeps every whole frame."""
    work, _ = run_deck("cohesion/in.cohesion", tmp_path, "custom")
    dump = work / "post/cohesion_.dump"
    assert "ITEM: ATOMS id type type x" in dump.read_text()
    expect = source_counts([str(dump)])
    for fmt in ("h5", "pvd"):
        rc, msg = convert([str(dump)], fmt, tmp_path / f"full-{fmt}")
        assert rc == 0 and "listed more than once" in msg and msg.count("more than once") == 1
    with h5py.File(tmp_path / "full-h5/cohesion_.h5") as h5:
        assert h5["frames/count"][...].tolist() == expect == [250] * len(expect)
        assert "type_2" not in h5["particles"] and h5["particles/type"].shape == (250 * 8,)
    text = dump.read_bytes()
    cut = text.find(b"ITEM: TIMESTEP", len(text) // 2) + 3000  # inside the atoms of a frame
    bad = tmp_path / "cut.dump"
    bad.write_bytes(text[:cut])
    whole = text[:cut].count(b"ITEM: TIMESTEP") - 1
    for fmt in ("h5", "pvd"):
        rc, msg = convert([str(bad)], fmt, tmp_path / f"cut-{fmt}")
        assert rc == 0, msg
        assert f"skipped: {bad}:" in msg and "file ends inside a frame" in msg
        assert f"({whole} frames" in msg
    with h5py.File(tmp_path / "cut-h5/cut.h5") as h5:
        assert h5["frames/count"][...].tolist() == [250] * whole
