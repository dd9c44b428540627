"""The format registry: every format registers itself once, and each one recognises its own
files, and no other format's, from their first bytes.

The samples are what LIGGGHTS writes (a short run of the io fixture's deck with every dump
style slitflow reads: ``custom``, ``custom/vtk``, ``mesh/stl``, ``mesh/vtk``, and a gzip copy of
the text dump) and what slitflow writes from them (``convert --to h5`` and ``--to pvd``).
"""

from __future__ import annotations

import gzip
import shutil
from pathlib import Path

import pytest

from slitflow import liggghts
from slitflow.io import formats
from slitflow.io.formats import (
    FORMATS,
    Format,
    WriteResult,
    get_format,
    get_writer,
    guess_format,
    read_any,
    register_format,
)
from slitflow.registry import DuplicateNameError
from tests import io_fixtures

#: The dump lines added to the io fixture's deck, and a short run instead of its two runs.
DUMPS = """\
dump dv all custom/vtk 500 post/grains_*.vtk id type x y z vx vy vz radius
dump ds all mesh/stl 500 post/barrier_*.stl barrier
dump dm all mesh/vtk 500 post/barrier_*.vtk stress barrier
run 1000
"""


@pytest.fixture(scope="module")
def samples(tmp_path_factory, has_liggghts) -> dict[str, Path]:
    """One file of each kind: format name -> a file of it (``lammps_gz``: a gzip text dump)."""
    root = io_fixtures.write_case(tmp_path_factory.mktemp("formats") / "case")
    deck = root / "in.slitflow"
    text = deck.read_text()
    deck.write_text(text[:text.index("run 6000")] + DUMPS)
    liggghts.run("in.slitflow", root, output="out.txt", timeout=300)
    post = root / "post"
    gz = post / "particles_1000.dump.gz"
    with open(post / "particles_1000.dump", "rb") as src, gzip.open(gz, "wb") as dst:
        shutil.copyfileobj(src, dst)
    out = {
        "lammps": post / "particles_1000.dump",
        "lammps_gz": gz,
        "vtk": post / "grains_1000.vtk",
        "vtk_mesh": post / "barrier_1000.vtk",
        "stl": post / "barrier_1000.stl",
    }
    for name in ("h5", "pvd"):
        res = get_writer(name).write([out["lammps"]], root / name, "particles", 5e-5)
        assert isinstance(res, WriteResult) and res.n_frames == 1 and res.path.is_file()
        out[name] = res.path
    for kind, path in out.items():
        assert path.is_file() and path.stat().st_size > 0, kind
    return out


def _kind(sample: str) -> str:
    return sample.split("_")[0]


def test_the_built_in_formats_are_registered_once_each():
    assert FORMATS.names() == ["lammps", "vtk", "stl", "pvd", "h5"]
    assert [n for n, f in FORMATS.items() if f.writable] == ["pvd", "h5"]
    assert all(isinstance(f, Format) and f.name == n and f.description for n, f in FORMATS.items())


def test_a_duplicate_name_is_refused_and_the_first_stays():
    h5 = get_format("h5")

    class Impostor(Format):
        name = "h5"
        description = "not slitflow's HDF5"

        def can_open_head(self, head: bytes) -> bool:
            return True

    with pytest.raises(DuplicateNameError, match="format 'h5' is registered twice"):
        register_format(Impostor())
    assert get_format("h5") is h5
    with pytest.raises(DuplicateNameError):
        register_format(type(h5)())
    with pytest.raises(TypeError):
        register_format("h5")  # type: ignore[arg-type]


@pytest.mark.liggghts
def test_each_reader_recognises_its_own_files_and_not_the_others(samples):
    claims = {(name, sample): fmt.can_open(path)
              for name, fmt in FORMATS.items() for sample, path in samples.items()}
    wrong = [(n, s, got) for (n, s), got in claims.items() if got != (n == _kind(s))]
    assert not wrong, f"(format, sample, claimed) that are wrong: {wrong}"
    for sample, path in samples.items():
        assert guess_format(path).name == _kind(sample), sample


@pytest.mark.liggghts
def test_read_any_reads_every_readable_kind_by_content(samples, tmp_path):
    for sample, path in samples.items():
        fmt = guess_format(path)
        if not fmt.readable:
            with pytest.raises(formats.UnknownFormatError, match="written by slitflow"):
                read_any(path)
            continue
        renamed = tmp_path / f"{sample}.data"  # the name says nothing
        shutil.copy(path, renamed)
        frames = list(read_any(renamed))
        assert len(frames) == 1 and frames[0].natoms > 0, sample
    grains = list(read_any(samples["lammps"]))[0]
    for sample in ("lammps_gz", "h5", "vtk"):
        other = list(read_any(samples[sample]))[0]
        assert other.natoms == grains.natoms and other.timestep == grains.timestep, sample


def test_a_file_no_format_claims(tmp_path):
    junk = tmp_path / "notes.txt"
    junk.write_text("a study's notes, not a dump\n")
    assert guess_format(junk) is None
    assert not any(f.can_open(junk) for f in FORMATS.values())
    assert not get_format("h5").can_open(tmp_path / "missing.h5")
    with pytest.raises(formats.UnknownFormatError, match="unknown format 'xyz'"):
        get_format("xyz")
    with pytest.raises(formats.UnknownFormatError, match=r"known: h5, pvd"):
        get_writer("lammps")
