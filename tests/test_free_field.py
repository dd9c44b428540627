"""The free-field companion: a barrier-less case per distinct flow, its gauge at the barrier's
position (real LIGGGHTS, seconds), and alpha_ff / kappa_ff from pairing it with the barrier
cases."""

from __future__ import annotations

import math
import shutil

import numpy as np
import pandas as pd
import pytest

from slitflow import liggghts
from slitflow.io.series import read_series
from slitflow.metrics import free_field
from slitflow.metrics.study import compute_study, fill_f0, replicate_summary
from slitflow.physics import GRAVITY
from slitflow.study import expand
from slitflow.study.derive import FREE_FIELD_GAUGE_MARGIN_D
from slitflow.study.load import StudyError, resolve
from tests.conftest import prepared_study, slitflow_cli

#: The smoke preset's channel with one slit, no closed reference, a sink and the companion.
STUDY = """
[study]
name = "ff"
[geometry]
length = 3.0
width = 0.6
height = 0.5
block_length = 0.8
block_width = 0.5
block_height = 0.4
block_front = 1.0
barrier_x = 1.6
gauge_offset = 0.3
[particles]
count = 150
[sweep]
slopes = [40.0]
slit_over_r = [4.0]
closed_reference = false
free_field = true
[run]
end_time = 0.8
halt_time = 0.0
check_interval = 0.05
delete_distance = 0.5
[output]
dump_interval = 0.1
series_interval = 0.005
thermo_interval = 0.05
restart_interval = 0.4
"""


def test_one_companion_per_distinct_flow():
    s = resolve("[sweep]\nslopes = [30.0]\nslit_over_r = [4.0, 5.0]\nfree_field = true\n"
                "replicates = 2\n[barrier]\nslit_spacing = 0.6\n[sweep.fields]\n"
                "\"barrier.slit_count\" = [1, 2]\n\"contact.friction\" = [0.4, 0.5]\n")
    cases = expand(s)
    free = [c for c in cases if c["case"].get("free_field")]
    # slit count is the barrier's: it does not make another flow; friction and seed do
    assert sorted(c["case"]["id"] for c in free) == [
        f"theta30_free_friction{f}_rep{k}" for f in ("0.4", "0.5") for k in (1, 2)]
    assert all(c["barrier"]["kind"] == "none" and not c["case"]["closed"] for c in free)
    assert all("free_field" not in c["case"] and c["barrier"]["kind"] == "rigid"
               for c in cases if c not in free)
    assert len(cases) == 2 * 2 * 2 * 3 + 4


def test_a_barrier_less_study_has_only_free_cases():
    s = resolve("[sweep]\nslopes = [30.0, 40.0]\n[barrier]\nkind = \"none\"\n")
    assert [c["case"]["id"] for c in expand(s)] == ["theta30_free", "theta40_free"]


def test_companion_of_a_barrier_less_study_is_refused():
    with pytest.raises(StudyError, match="barrier.kind = 'none' has no barrier to remove"):
        resolve("[sweep]\nfree_field = true\n[barrier]\nkind = \"none\"\n")


def test_companion_of_a_barrier_less_study_is_one_line_exit_2(tmp_path):
    (tmp_path / "s.toml").write_text("[sweep]\nslopes = [30.0]\nfree_field = true\n"
                                     "[barrier]\nkind = \"none\"\n")
    res = slitflow_cli("prepare", str(tmp_path / "s.toml"), "--out", str(tmp_path / "out"))
    assert res.returncode == 2
    assert "Traceback" not in res.stderr and len(res.stderr.strip().splitlines()) == 1
    assert "sweep.free_field" in res.stderr and "barrier.kind" in res.stderr
    assert not (tmp_path / "out").exists()


def _pair(**companion):
    keys = dict(slope=30.0, model="hooke", rolling="cdt", seed=1, state="done")
    barrier = dict(keys, case="theta30_Sr4", free_field=False, F_max_N=9000.0, F_st_N=2000.0,
                   deposit_height=0.8, alpha=3.0, kappa=1.5)
    ff = dict(keys, case="theta30_free", free_field=True, F_max_N=math.nan, ff_time=1.2,
              ff_velocity=4.0, ff_depth=0.3, ff_phi=0.5, ff_rho_bulk=1250.0, ff_froude=2.5,
              ff_flux_N=1250.0 * 16.0 * 0.3 * 2.1, ff_width=2.1)
    ff.update(companion)
    other = dict(barrier, case="theta40_Sr4", slope=40.0)
    return pd.DataFrame([barrier, ff, other])


def test_pairing_gives_alpha_ff_of_the_undisturbed_flow():
    df = _pair()
    assert free_field.pair_free_field(df) == ["theta30_Sr4"]
    r = df.set_index("case").loc["theta30_Sr4"]
    # rho_b v^2 h w = 1250 * 4^2 * 0.3 * 2.1 = 12600 N; F_max 9000 N
    assert r["alpha_ff"] == pytest.approx(9000.0 / 12600.0)
    ref = 0.5 * 1250.0 * GRAVITY * math.cos(math.radians(30.0)) * 0.8**2 * 2.1
    assert r["kappa_ff"] == pytest.approx(2000.0 / ref)
    assert r["alpha_ff_over_alpha"] == pytest.approx(9000.0 / 12600.0 / 3.0)
    assert r["companion"] == "theta30_free" and r["ff_time"] == 1.2
    unpaired = df.set_index("case").loc["theta40_Sr4"]  # another slope: another flow
    assert math.isnan(unpaired["alpha_ff"]) and pd.isna(unpaired["companion"])


def test_pairing_ignores_barrier_axes_but_not_the_others():
    df = _pair().assign(**{"barrier.slit_count": [2, math.nan, 2], "contact.friction": 0.4})
    assert free_field.pair_free_field(df) == ["theta30_Sr4"]
    df = _pair().assign(**{"contact.friction": [0.4, 0.5, 0.4]})
    assert free_field.pair_free_field(df) == []


def test_companion_takes_no_f0_and_no_replicate_group():
    row = dict(slope=30.0, model="hooke", rolling="cdt", replicate=1, seed=1, state="done",
               slit_count=1, slit_spacing=0.0, F0_N=math.nan, F_over_F0=math.nan)
    df = pd.DataFrame([dict(row, case="theta30_closed", closed=True, slit_over_r=0.0,
                            F_max_N=10.0, free_field=False, jammed=math.nan),
                       dict(row, case="theta30_free", closed=False, slit_over_r=math.nan,
                            F_max_N=math.nan, free_field=True, jammed=math.nan)])
    fill_f0(df)
    assert df["F0_N"].tolist()[0] == 10.0 and math.isnan(df["F0_N"].tolist()[1])
    assert replicate_summary(df)["closed"].tolist() == [True]


def test_free_field_flow_takes_the_row_of_peak_momentum_flux():
    t = [0.0, 0.1, 0.2, 0.3]
    flow = free_field.free_field_flow(t, [0, 5, 9, 9], [0.0, 3.0, 2.5, -1.0],
                                      [0.0, 0.2, 0.4, 0.5], [0.0, 0.3, 0.5, 0.6],
                                      density=2500.0, width=2.0, slope_deg=30.0)
    # M = rho_s phi v^2 h w: 2500*0.3*9*0.2*2 = 2700 at 0.1, 2500*0.5*6.25*0.4*2 = 6250 at
    # 0.2; the row at 0.3 moves upslope
    assert flow.time == 0.2 and flow.flux == pytest.approx(6250.0)
    assert flow.froude == pytest.approx(2.5 / math.sqrt(GRAVITY * 0.4 * math.cos(math.pi / 6)))
    none = free_field.free_field_flow(t, [0] * 4, [0.0] * 4, [0.0] * 4, [0.0] * 4,
                                      density=2500.0, width=2.0, slope_deg=30.0)
    assert none.flag and math.isnan(none.flux)


@pytest.fixture(scope="module")
def ff_ran(has_liggghts, tmp_path_factory):
    """The study above prepared with the real command and both cases run by LIGGGHTS."""
    base = tmp_path_factory.mktemp("ff")
    study = prepared_study(base, "ff", STUDY)
    for case in ("theta40_Sr4", "theta40_free"):
        liggghts.run("in.slitflow", study / case, output="out.txt", timeout=300)
    return study


def test_companion_deck_has_no_barrier_and_a_free_field_gauge(ff_ran):
    free, slit = ff_ran / "theta40_free", ff_ran / "theta40_Sr4"
    deck = (free / "in.slitflow").read_text()
    assert "f_barrier" not in deck and "mesh/surface/stress" not in deck
    region = next(line.split() for line in deck.splitlines()
                  if line.startswith("region free_field block"))
    # 2 D either side of the thin plate's plane at barrier_x = 1.6 m
    assert [float(v) for v in region[3:5]] == pytest.approx([1.4, 1.8])
    assert "fix sink" in deck and "fix passed" in deck
    assert not (free / "meshes" / "barrier.stl").exists()
    assert "ff_count" not in (slit / "in.slitflow").read_text()


def test_free_field_gauge_shows_the_flow(ff_ran):
    s = read_series(ff_ran / "theta40_free" / "post" / "series.txt")
    assert {"ff_count", "ff_vx", "ff_depth", "ff_phi"} <= set(s.columns)
    assert (s["fx"] == 0).all()
    flowing = s[s["ff_count"] > 0]
    assert len(flowing) > 20  # the surge takes a tenth of a second and more to pass
    assert s["ff_count"].iloc[0] == 0  # the block starts upstream of the window
    assert (flowing["ff_vx"].max() > 1.0)  # downslope, at metres per second
    D, L, W = 0.1, 0.1 * (2 * FREE_FIELD_GAUGE_MARGIN_D), 0.6
    assert flowing["ff_depth"].min() >= 0.5 * D and flowing["ff_depth"].max() <= 0.5 + 1e-9
    assert ((flowing["ff_phi"] > 0) & (flowing["ff_phi"] < 0.74)).all()
    # the deck's mass / rho_s route is the count of equal grains: phi = n (pi D^3 / 6) / (L W h)
    phi = flowing["ff_count"] * math.pi * D**3 / 6 / (L * W * flowing["ff_depth"])
    assert np.allclose(flowing["ff_phi"], phi, rtol=1e-6)


def test_report_pairs_the_barrier_case_with_its_companion(ff_ran, tmp_path):
    study = tmp_path / "ff"
    shutil.copytree(ff_ran, study)
    df, _ = compute_study(study)
    rows = df.set_index("case")
    ff, slit = rows.loc["theta40_free"], rows.loc["theta40_Sr4"]
    assert bool(ff["free_field"]) and math.isnan(ff["F_max_N"]) and math.isnan(ff["alpha"])
    assert ff["ff_phi"] > 0 and ff["ff_velocity"] > 0 and ff["ff_froude"] > 0
    assert slit["companion"] == "theta40_free" and slit["F_max_N"] > 0
    assert slit["alpha_ff"] == pytest.approx(slit["F_max_N"] / ff["ff_flux_N"])
    assert slit["ff_time"] == ff["ff_time"]
    assert list(replicate_summary(df)["slit_over_r"]) == [pytest.approx(4.0)]


#: A barrier-less study: a block 30 D long and 3 D high on a short channel, whose body passes
#: the free-field gauge for about a second.
LONG_BLOCK = """
[study]
name = "long"
[geometry]
length = 6.0
width = 0.5
height = 0.6
block_length = 3.0
block_width = 0.5
block_height = 0.3
block_front = 3.2
barrier_x = 4.4
gauge_offset = 0.3
[particles]
count = 450
[barrier]
kind = "none"
[sweep]
slopes = [35.0]
[run]
end_time = 2.0
halt_time = 0.0
check_interval = 0.1
delete_distance = 0.5
[output]
dump_interval = 0.5
series_interval = 0.01
thermo_interval = 0.1
restart_interval = 1.0
"""


def test_long_block_passes_the_free_field_gauge_at_a_plateau_depth(has_liggghts, tmp_path):
    study = prepared_study(tmp_path, "long", LONG_BLOCK)
    assert [p.name for p in study.iterdir() if p.is_dir()] == ["theta35_free"]
    liggghts.run("in.slitflow", study / "theta35_free", output="out.txt", timeout=300)
    s = read_series(study / "theta35_free" / "post" / "series.txt")
    n, h = s["ff_count"].to_numpy(float), s["ff_depth"].to_numpy(float)
    body = n >= 0.7 * n.max()  # the block's body in the window, not its front or tail
    t = s["time"].to_numpy(float)[body]
    assert t.max() - t.min() > 0.5
    # the body's depth is steady to a few per cent (max z + r of single grains: not smoother)
    assert np.std(h[body]) / np.mean(h[body]) < 0.05
    assert 0.5 * 0.3 < np.median(h[body]) < 1.5 * 0.3  # of the order of the block's height
    phi = s["ff_phi"].to_numpy(float)[body]
    assert ((phi > 0.1) & (phi < 0.74)).all()


def test_companion_resumes_from_a_restart_with_its_free_field_gauge(ff_ran, tmp_path):
    case = tmp_path / "theta40_free"
    shutil.copytree(ff_ran / "theta40_free", case)
    before = read_series(case / "post" / "series.txt")
    restart = sorted((case / "restart").glob("restart_*.bin"))[0]
    step = int(restart.stem.split("_")[1])
    series = case / "post" / "series.txt"
    kept = [ln for ln in series.read_text().splitlines(keepends=True)
            if ln.startswith("#") or not ln[0].isdigit() or int(ln.split()[0]) <= step]
    series.write_text("".join(kept))
    liggghts.run("in.resume", case, output="resume.txt", timeout=300,
                 variables={"restart_file": f"restart/{restart.name}", "passed_mass0": "0",
                            "passed_count0": "0", "quiet0": "0"})
    after = read_series(series)
    assert {"ff_count", "ff_phi"} <= set(after.columns) and (after["fx"] == 0).all()
    assert after["step"].iloc[-1] == before["step"].iloc[-1]
    resumed = after[after["step"] > step].set_index("step")
    ref = before.set_index("step").loc[resumed.index]
    assert (resumed["ff_count"] > 0).any()
    # the grains at the restart step carry on: the same count in the window, row by row
    assert np.allclose(resumed["ff_count"].iloc[:10], ref["ff_count"].iloc[:10])
