"""Scaled and unwrapped coordinates, as LIGGGHTS writes them, become the same positions as x y z.

A short deck drops grains in a box whose origin is not at zero and writes three dumps of the
same frames: ``x y z``, ``xs ys zs`` (box fractions) and ``xu yu zu``; the reader must turn the
last two into the first.
"""

from __future__ import annotations

import numpy as np
import pytest

from slitflow import liggghts
from slitflow.io import iter_frames
from slitflow.prepare import deck

#: After the header every deck shares (templates/partials/header.j2, LIGGGHTS' default sort).
BODY = """region        box block -0.3 0.5 0.2 0.9 -0.1 0.6 units box
create_box    1 box
neighbor      0.002 bin
neigh_modify  delay 0
fix m1 all property/global youngsModulus peratomtype 5.e6
fix m2 all property/global poissonsRatio peratomtype 0.45
fix m3 all property/global coefficientRestitution peratomtypepair 1 0.3
fix m4 all property/global coefficientFriction peratomtypepair 1 0.5
pair_style gran model hertz tangential history
pair_coeff * *
timestep      0.00001
fix gravi all gravity 9.81 vector 0.0 0.0 -1.0
fix floor all wall/gran model hertz tangential history primitive type 1 zplane -0.1
region ins block -0.2 0.4 0.3 0.8 0.2 0.5 units box
fix pts all particletemplate/sphere 15485863 atom_type 1 density constant 2500 radius constant 0.01
fix pdd all particledistribution/discrete 32452843 1 pts 1.0
fix ins all insert/pack seed 49979687 distributiontemplate pdd insert_every once overlapcheck yes all_in yes particles_in_region 60 region ins
fix integr all nve/sphere
dump d1 all custom 200 plain_*.dump id type x y z
dump d2 all custom 200 scaled_*.dump id type xs ys zs
dump d3 all custom 200 unwrapped_*.dump id type xu yu zu
run 600
"""


@pytest.mark.liggghts
def test_scaled_and_unwrapped_coordinates_give_the_positions(tmp_path, has_liggghts):
    header = deck.render("partials/header.j2", {"atom_sort": "default"})
    (tmp_path / "in.scaled").write_text(header + BODY)
    liggghts.run("in.scaled", tmp_path, log="log.scaled", output="out.scaled", timeout=120)

    def frames(stem):
        return [(f.timestep, f["id"].copy(), np.column_stack([f["x"], f["y"], f["z"]]))
                for f in iter_frames(str(tmp_path / f"{stem}_*.dump"))]

    plain = frames("plain")
    # the grains are inserted on the first step: frame 0 is empty, the others hold all 60
    assert [len(ids) for _, ids, _ in plain] == [0, 60, 60, 60]
    for stem in ("scaled", "unwrapped"):
        other = frames(stem)
        assert [s for s, _, _ in other] == [s for s, _, _ in plain]
        for (_, ids_a, xa), (_, ids_b, xb) in zip(plain, other, strict=True):
            order_a, order_b = np.argsort(ids_a), np.argsort(ids_b)
            # LIGGGHTS prints 6 significant digits, so agree to that
            assert np.allclose(xa[order_a], xb[order_b], rtol=0, atol=2e-6), stem
