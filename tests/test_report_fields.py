"""The report's Fields section: fields files that ``slitflow fields`` wrote from cases LIGGGHTS
ran (tests/data/contacts_case, with contact output; an archived Table-1 case without) become
the section's table and figures; a damaged file is a note, not a stopped report."""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from PIL import Image

from slitflow.report.fields_section import fields_figures, find_field_files, markdown_section
from tests.conftest import paper_subset, slitflow_cli

DATA = Path(__file__).parent / "data" / "contacts_case"


@pytest.fixture(scope="module")
def contact_fields(tmp_path_factory) -> Path:
    base = tmp_path_factory.mktemp("fields_contacts")
    case = base / "theta40_closed"
    shutil.copytree(DATA, case)
    res = slitflow_cli("fields", str(case), "--dims", "xz", "--no-vti")
    assert res.returncode == 0, res.stderr
    return case / "fields" / "fields.nc"


def _ink(png: Path) -> float:
    """Share of pixels that are not the white background."""
    a = np.asarray(Image.open(png).convert("L"), dtype=float)
    return float((a < 200).mean())


def test_a_case_folder_fields_file_gives_the_statics_row_and_a_four_panel_figure(
        contact_fields, tmp_path):
    import xarray as xr

    files = find_field_files(tmp_path, {"theta40_closed": contact_fields.parent.parent})
    assert files == {"theta40_closed": contact_fields}
    with xr.open_dataset(contact_fields, engine="h5netcdf") as ds:
        t_last = float(ds["time"][-1])
        last = ds.isel(time=-1)
        weight = np.asarray(last["normal_weight"])
        bed = np.asarray(last["bed_normal_stress"])
        deep = (np.asarray(last["depth"]) >= 2 * ds.attrs["d50_m"]) & (weight > 0)
        want = bed[deep].sum() / weight[deep].sum()
        assert "approach_x_m" in ds.attrs and "barrier_x_m" in ds.attrs
    metrics = pd.DataFrame({"case": ["theta40_closed"], "design_time": [t_last]})
    records, figures = fields_figures(files, metrics, tmp_path / "figures")
    (rec,) = records
    assert rec.contact_stress and rec.note is None
    assert rec.statics.shape[1] > 0 and np.isfinite(want)
    assert rec.statics_ratio == pytest.approx(want, rel=1e-12)
    png = figures["Fields of theta40_closed"][0]
    assert png.is_file() and _ink(png) > 0.05
    lines = "\n".join(markdown_section(records, tmp_path))
    assert "## Fields" in lines
    assert f"| theta40_closed | {contact_fields.as_posix()} | 2 | lucy, 0.1 | yes | " \
           f"{want:.3f} (columns " in lines
    assert "![Fields of theta40_closed](figures/fig_fields_theta40_closed.png)" in lines


def test_the_report_of_an_archive_shows_its_fields_and_notes_a_damaged_file(tmp_path):
    arch = paper_subset(tmp_path / "arch", ["theta40_closed", "theta40_Sr10"])
    (arch / "fields").mkdir()
    res = slitflow_cli("fields", str(arch / "cases" / "theta40_closed.h5"), "--dims", "xz",
                       "--out", str(arch / "fields" / "theta40_closed.nc"), "--no-vti")
    assert res.returncode == 0, res.stderr
    (arch / "fields" / "theta40_Sr10.nc").write_bytes(b"not a netcdf file")
    res = slitflow_cli("report", str(arch), "--out", str(tmp_path / "rep"), "--no-pictures",
                       timeout=900)
    assert res.returncode == 0, res.stderr
    md = (tmp_path / "rep" / "report.md").read_text()
    section = md.split("## Fields", 1)[1].split("\n## ", 1)[0]
    assert "| theta40_closed |" in section and "| no | no contact stress |" in section
    assert "theta40_Sr10.nc: not a readable fields file" in section
    png = tmp_path / "rep" / "figures" / "fig_fields_theta40_closed.png"
    assert png.is_file() and _ink(png) > 0.05
    assert not (tmp_path / "rep" / "figures" / "fig_fields_theta40_Sr10.png").exists()
