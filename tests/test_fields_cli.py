"""``slitflow fields`` on a case LIGGGHTS wrote (tests/data/contacts_case): the files it
writes are what xarray and ParaView read, and every bad option is one line, exit 2, nothing
written."""

from __future__ import annotations

import json
import math
import os
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

from slitflow.io import read_frames
from tests.conftest import slitflow_cli

DATA = Path(__file__).parent / "data" / "contacts_case"
STEP = 11034


@pytest.fixture
def case(tmp_path) -> Path:
    dst = tmp_path / "theta40_closed"
    shutil.copytree(DATA, dst)
    return dst


@pytest.fixture(scope="module")
def written(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("fields")
    case = out / "theta40_closed"
    shutil.copytree(DATA, case)
    res = slitflow_cli("fields", str(case), "--dims", "xyz", "--cell", "0.05",
                       "--out", str(out / "F.nc"))
    assert res.returncode == 0, res.stderr
    assert "wrote" in res.stdout
    return out


def test_xarray_opens_the_fields_with_units_and_they_balance_mass_and_momentum(written):
    import xarray as xr

    grains = read_frames(DATA / f"post/particles_{STEP}.dump")[0]
    mass = grains["mass"].sum()
    momentum = np.array([(grains["mass"] * grains[c]).sum() for c in ("vx", "vy", "vz")])
    with xr.open_dataset(written / "F.nc") as ds:
        assert ds.attrs["Conventions"] == "CF-1.8"
        for name in list(ds.data_vars) + ["x", "y", "z", "time"]:
            assert ds[name].attrs.get("units"), name
        assert {ds[c].attrs["axis"] for c in ("x", "y", "z", "time")} == {"X", "Y", "Z", "T"}
        assert ds.density.dims == ("time", "z", "y", "x")
        assert "contact_stress_xz" in ds and "pressure" in ds and "depth" in ds
        assert ds.time.dtype == np.float64  # seconds, not decoded into dates
        dv = float(np.prod([float(ds[c][1] - ds[c][0]) for c in ("x", "y", "z")]))
        last = ds.sel(time=ds.time[-1])
        assert int(last.step) == STEP
        assert float(last.density.sum()) * dv == pytest.approx(mass, rel=5e-3)
        got = [float((last.density * last[f"velocity_{c}"]).sum()) * dv for c in "xyz"]
        assert got == pytest.approx(momentum, rel=5e-3, abs=5e-3 * np.abs(momentum).max())


def test_paraview_opens_the_series_with_the_fields_on_the_cells(written):
    exe = shutil.which("pvpython")
    if exe is None:
        pytest.skip("pvpython not found (apt-get install --no-install-recommends "
                    "python3-paraview)")
    env = {k: v for k, v in os.environ.items()
           if k not in ("PYTHONPATH", "PYTHONHOME", "VIRTUAL_ENV")}
    proc = subprocess.run([exe, str(Path(__file__).parent / "pv_fields_probe.py"),
                           str(written / "F.pvd")], capture_output=True, text=True,
                          timeout=300, env=env)
    lines = [ln for ln in proc.stdout.splitlines() if ln.startswith("RESULT ")]
    assert lines, proc.stdout + proc.stderr
    assert "ERROR" not in proc.stderr, proc.stderr
    got = json.loads(lines[-1][7:])
    assert len(got["times"]) == 2 and got["times"][1] == pytest.approx(STEP * 8.16e-5, rel=0.01)
    assert got["cells"] == [60 * 12 * 10] * 2
    assert got["arrays"]["velocity"] == 3 and got["arrays"]["stress"] == 6
    assert got["ranges"]["density"][1] > 0


def test_pyvista_reads_the_image_cells(written):
    import pyvista as pv

    img = pv.read(written / "F" / f"F_{STEP}.vti")
    assert img.n_cells == 60 * 12 * 10
    rho = img.cell_data["density"]
    vol = float(np.prod(img.spacing))
    mass = read_frames(DATA / f"post/particles_{STEP}.dump")[0]["mass"].sum()
    assert rho.sum() * vol == pytest.approx(mass, rel=1e-9)


BAD = [
    (["--width", "0.01"], "--width 0.01"),  # below a grain radius (0.05 m)
    (["--width", "0.7"], "--width 0.7"),  # above the channel width (0.6 m)
    (["--x", "5", "6"], "--x 5 6"),  # no cell in the domain (x 0 to 3 m)
    (["--times", "3.5"], "--times 3.5"),  # frames at 0 and 0.9 s
    (["--dims", "xw"], "--dims"),
    (["--n", "0"], "--n 0"),
    (["--cell", "-1"], "--cell -1"),
    (["--phi-min", "1.5"], "--phi-min 1.5"),
    (["--dims", "xyz", "--cell", "0.004"], "--times/--cell"),  # 2 frames x 2.8e7 cells
    (["--kernel", "cubic"], "argparse"),
]


@pytest.mark.parametrize("args,named", BAD, ids=[b[1] for b in BAD])
def test_a_bad_option_is_one_line_exit_2_and_nothing_written(case, args, named):
    before = sorted(p.relative_to(case) for p in case.rglob("*"))
    res = slitflow_cli("fields", str(case), *args)
    assert res.returncode == 2, res.stderr
    lines = res.stderr.strip().splitlines()
    if named == "argparse":  # a choice argparse refuses: its usage line and one error line
        assert lines[-1].startswith("slitflow fields: error: argument --kernel"), res.stderr
    else:
        assert len(lines) == 1 and lines[0].startswith(f"error: {named}"), res.stderr
    assert "Traceback" not in res.stderr
    assert sorted(p.relative_to(case) for p in case.rglob("*")) == before


def test_contact_stress_of_a_case_without_contact_output_is_refused(case):
    for f in case.glob("post/*contacts_*.dump"):
        f.unlink()
    before = sorted(case.rglob("*"))
    res = slitflow_cli("fields", str(case), "--contact-stress", "yes")
    assert res.returncode == 2
    assert res.stderr.startswith("error: --contact-stress yes:") and \
        "output.contacts" in res.stderr and len(res.stderr.strip().splitlines()) == 1
    assert sorted(case.rglob("*")) == before
    res = slitflow_cli("fields", str(case), "--no-vti")  # auto: kinetic stress only
    assert res.returncode == 0, res.stderr
    import xarray as xr

    with xr.open_dataset(case / "fields" / "fields.nc") as ds:
        assert "kinetic_stress_xx" in ds and "contact_stress_xx" not in ds
    assert not (case / "fields" / "fields.pvd").exists()


def test_an_archived_case_gives_the_fields_of_its_last_frame(tmp_path):
    arch = Path(__file__).resolve().parent.parent / "docs/reproduction/paper/cases"
    src = arch / "theta40_closed.h5"
    if not src.is_file():
        pytest.skip("the paper archive is not in this checkout")
    res = slitflow_cli("fields", str(src), "--n", "200", "30", "--out", str(tmp_path / "a.nc"),
                       "--no-vti")
    assert res.returncode == 0, res.stderr
    import xarray as xr

    with xr.open_dataset(tmp_path / "a.nc") as ds:
        assert ds.sizes["time"] == 1 and ds.sizes["x"] == 200 and ds.sizes["z"] == 30
        # Table 1: 7640 grains of 0.1 m at 2500 kg/m3 (the dump has 6 digits of each mass)
        m = float(ds.density.sum()) * float(ds.x[1] - ds.x[0]) * float(ds.z[1] - ds.z[0]) * 2.1
        assert m == pytest.approx(7640 * 2500 * math.pi * 0.1**3 / 6, rel=1e-5)
    res = slitflow_cli("fields", str(src), "--contact-stress", "yes",
                       "--out", str(tmp_path / "b.nc"))
    assert res.returncode == 2 and "--contact-stress yes" in res.stderr
    assert not (tmp_path / "b.nc").exists()
