"""LIGGGHTS contact settings (pair style arguments and ``property/global`` tables) from SI inputs.

Monodisperse: atom type 1 is the grain, type 2 every wall (domain walls and barrier), so each
``peratomtypepair`` table is 2 x 2: entry (1,1) is particle-particle, (1,2) = (2,1) is
particle-wall, and (2,2) is never used by a contact but must be present. With a size
distribution in K classes (``ContactInput.diameters``), types 1..K are the classes and K + 1
the walls; the tables are (K + 1) x (K + 1), and the linear law's damping of every entry is
solved for that pair's effective mass (``gamman`` multiplies the pair's m_eff in LIGGGHTS'
``hooke/stiffness``, so one value cannot serve two pairs of different masses). The wall-wall
entry repeats the last class's grain-wall value.

The deck template ``templates/partials/contact.j2`` renders what :func:`contact_settings` returns,
and the ``verify`` benchmarks use the same function, so the law checked against theory is the law
the studies run.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

from slitflow import physics
from slitflow.prepare.damping import damping_correction

NORMAL_MODELS = ("hooke", "hertz")
ROLLING_MODELS = ("off", "cdt", "epsd", "epsd2", "epsd3")


@dataclass(frozen=True)
class ContactInput:
    """SI contact parameters of one grain species against itself and against the walls."""

    model: str  # "hooke" or "hertz"
    diameter: float
    density: float
    kn: float = 1.0e6
    kt: float = 1.0e6 * 2.0 / 7.0
    restitution_pp: float = 0.2
    restitution_pw: float = 0.2
    friction_pp: float = 0.577
    friction_pw: float = 0.577
    rolling: str = "cdt"
    rolling_friction_pp: float = 0.0678
    rolling_friction_pw: float = 0.1356
    rolling_viscous_damping: float = 0.3
    rolling_stiffness: float = 2.25
    youngs_modulus: float = 1.0e8
    poisson_ratio: float = 0.25
    wall_youngs_modulus: float = 1.0e8
    wall_poisson_ratio: float = 0.25
    tangential_damping: bool = True
    limit_force: bool = False
    #: Timestep [s] at which the linear law's damping is solved so that the restitution of the
    #: discrete (velocity Verlet) contact equals the input; None keeps the closed-form damping.
    timestep: float | None = None
    #: Diameters [m] of the size classes (atom types 1..K) of a distribution; empty: one grain
    #: of ``diameter`` (type 1).
    diameters: tuple[float, ...] = ()

    @property
    def sizes(self) -> tuple[float, ...]:
        """The grain diameter of each grain atom type."""
        return tuple(self.diameters) or (self.diameter,)


@dataclass(frozen=True)
class Property:
    """One ``fix property/global`` line: ``name`` with ``style`` and numeric values."""

    name: str
    style: str  # "peratomtype", "peratomtypepair" or "scalar"
    values: tuple[float, ...]

    @property
    def ntypes(self) -> int:
        """Number of atom types a ``peratomtypepair`` table covers (its side)."""
        return math.isqrt(len(self.values))


@dataclass(frozen=True)
class ContactSettings:
    """What the templates need: the ``pair_style gran`` arguments and the property tables."""

    models: str
    keywords: str
    properties: tuple[Property, ...]
    derived: dict = field(default_factory=dict)


def _pair_table(pp: float, pw: float, n: int = 2) -> tuple[float, ...]:
    """n x n table: grain-grain ``pp`` among types 1..n-1, ``pw`` wherever type n is."""
    return tuple(pw if (i == n - 1 or j == n - 1) else pp for i in range(n) for j in range(n))


def _table(n: int, value) -> tuple[float, ...]:
    """n x n symmetric table of ``value(i, j)`` (0-based, i <= j), wall-wall = (n-2, n-1)."""
    def v(i: int, j: int) -> float:
        i, j = min(i, j), max(i, j)
        return value(n - 2, n - 1) if i == n - 1 else value(i, j)

    return tuple(v(i, j) for i in range(n) for j in range(n))


def _corrected(pair: physics.ContactPair, restitution: float, dt: float, td: float):
    """``pair`` with the damping that gives ``restitution`` in the discrete contact at ``dt``
    (:mod:`slitflow.prepare.damping`), and the record of the correction."""
    record = damping_correction(pair.kn, pair.m_eff, restitution, dt)
    gn = record["gamma_n"]
    return replace(pair, gamma_n=gn, gamma_t=gn * td), record


def _hooke_pairs(c: ContactInput, td: float) -> dict:
    """(i, j) -> (ContactPair, correction record or None), 0-based grain types, j = K the wall."""
    sizes = c.sizes
    k = len(sizes)
    masses = [physics.sphere_mass(d, c.density) for d in sizes]
    out = {}
    for i in range(k):
        for j in range(i, k + 1):
            wall = j == k
            e = c.restitution_pw if wall else c.restitution_pp
            m_eff = physics.effective_mass(masses[i], None if wall else masses[j])
            r_eff = physics.effective_radius(0.5 * sizes[i], None if wall else 0.5 * sizes[j])
            gn = physics.hooke_gamma(c.kn, m_eff, e)
            pair = physics.ContactPair(m_eff=m_eff, r_eff=r_eff, kn=c.kn, kt=c.kt, gamma_n=gn,
                                       gamma_t=gn * td,
                                       contact_time=physics.hooke_contact_time(c.kn, m_eff, e))
            record = None
            if c.timestep is not None:
                pair, record = _corrected(pair, e, c.timestep, td)
            out[(i, j)] = (pair, record)
    return out


def _pair_records(c: ContactInput, pairs: dict) -> list[dict]:
    """Per type pair (1-based types), the diameters and the derived contact, for case.json."""
    k = len(c.sizes)
    rows = []
    for (i, j), (pair, record) in pairs.items():
        row = {"types": [i + 1, j + 1], "diameters": [c.sizes[i], None if j == k
                                                      else c.sizes[j]],
               "wall": j == k, **pair.as_dict()}
        if record is not None:
            row["restitution_correction"] = record
        rows.append(row)
    return rows


def contact_settings(c: ContactInput) -> ContactSettings:
    """Translate :class:`ContactInput` into LIGGGHTS' vocabulary.

    Hooke: ``model hooke/stiffness`` takes ``kn``, ``kt`` and ``gamman``/``gammat`` (per unit
    effective mass, see :mod:`slitflow.physics`), derived separately for the particle-particle
    (m/2) and particle-wall (m) effective masses so that both contacts have the input
    restitution. With ``timestep`` set, that damping is solved for the discrete contact
    LIGGGHTS integrates at that timestep instead (the closed form holds only as dt -> 0);
    ``derived`` records both. Hertz: ``model hertz`` takes Young's modulus, Poisson's ratio and the
    restitution directly and derives its damping itself (Tsuji-type, LIGGGHTS manual).
    """
    if c.model not in NORMAL_MODELS:
        raise ValueError(f"contact model must be one of {NORMAL_MODELS}, got {c.model!r}")
    if c.rolling not in ROLLING_MODELS:
        raise ValueError(f"rolling model must be one of {ROLLING_MODELS}, got {c.rolling!r}")
    mass = physics.sphere_mass(c.diameter, c.density)
    derived: dict = {"mass": mass, "radius": 0.5 * c.diameter}
    n = len(c.sizes) + 1
    if c.model == "hooke":
        props, normal = _hooke_properties(c, n, derived), "hooke/stiffness"
    else:
        props, normal = _hertz_properties(c, n, derived), "hertz"
    props += _friction_properties(c, n)
    models = f"model {normal} tangential history"
    if c.rolling != "off":
        models += f" rolling_friction {c.rolling}"
    # pair_style takes the keywords right after the models; fix wall/gran only after its
    # "primitive"/"mesh" arguments (LIGGGHTS 3.8 rejects them earlier), hence two strings.
    keywords = (f"tangential_damping {'on' if c.tangential_damping else 'off'}"
                f" limitForce {'on' if c.limit_force else 'off'}")
    return ContactSettings(models=models, keywords=keywords, properties=tuple(props),
                           derived=derived)


def _hooke_properties(c: ContactInput, n: int, derived: dict) -> list[Property]:
    """Stiffness and damping per atom-type pair of the linear law (and their record in
    ``derived``): the damping of each pair solved for its effective mass (and, with a
    timestep, for the discrete contact)."""
    td = 1.0 if c.tangential_damping else 0.0
    pairs = _hooke_pairs(c, td)
    pp, rec_pp = pairs[(0, 0)]
    pw, rec_pw = pairs[(0, n - 1)]
    if c.timestep is not None:
        derived["restitution_correction_pp"] = rec_pp
        derived["restitution_correction_pw"] = rec_pw
    derived["particle_particle"] = pp.as_dict()
    derived["particle_wall"] = pw.as_dict()
    if c.diameters:
        derived["pairs"] = _pair_records(c, pairs)
    return [
        Property("kn", "peratomtypepair", _pair_table(c.kn, c.kn, n)),
        Property("kt", "peratomtypepair", _pair_table(c.kt, c.kt, n)),
        Property("gamman", "peratomtypepair",
                 _table(n, lambda i, j: pairs[(i, j)][0].gamma_n)),
        Property("gammat", "peratomtypepair",
                 _table(n, lambda i, j: pairs[(i, j)][0].gamma_t)),
    ]


def _hertz_properties(c: ContactInput, n: int, derived: dict) -> list[Property]:
    """Young's modulus, Poisson's ratio and restitution of the Hertz law (LIGGGHTS derives its
    damping); the effective constants of both contacts go to ``derived``."""
    mass, radius = derived["mass"], derived["radius"]
    derived["particle_particle"] = {
        "m_eff": mass / 2.0,
        "r_eff": radius / 2.0,
        "y_eff": physics.effective_youngs(c.youngs_modulus, c.poisson_ratio,
                                          c.youngs_modulus, c.poisson_ratio),
    }
    derived["particle_wall"] = {
        "m_eff": mass,
        "r_eff": radius,
        "y_eff": physics.effective_youngs(c.youngs_modulus, c.poisson_ratio,
                                          c.wall_youngs_modulus, c.wall_poisson_ratio),
    }
    return [
        Property("youngsModulus", "peratomtype",
                 (c.youngs_modulus,) * (n - 1) + (c.wall_youngs_modulus,)),
        Property("poissonsRatio", "peratomtype",
                 (c.poisson_ratio,) * (n - 1) + (c.wall_poisson_ratio,)),
        Property("coefficientRestitution", "peratomtypepair",
                 _pair_table(c.restitution_pp, c.restitution_pw, n)),
    ]


def _friction_properties(c: ContactInput, n: int) -> list[Property]:
    """Sliding friction, and the rolling model's coefficients."""
    props = [Property("coefficientFriction", "peratomtypepair",
                      _pair_table(c.friction_pp, c.friction_pw, n))]
    if c.rolling != "off":
        props.append(Property("coefficientRollingFriction", "peratomtypepair",
                              _pair_table(c.rolling_friction_pp, c.rolling_friction_pw, n)))
    if c.rolling in ("epsd", "epsd3"):
        props.append(Property("coefficientRollingViscousDamping", "peratomtypepair",
                              _pair_table(c.rolling_viscous_damping, c.rolling_viscous_damping,
                                          n)))
    if c.rolling == "epsd3":
        # LIGGGHTS 3.8 reads a scalar "rollingStiffness", not the manual's "coeffRollingStiffness".
        props.append(Property("rollingStiffness", "scalar", (c.rolling_stiffness,)))
    return props
