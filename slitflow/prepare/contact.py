"""LIGGGHTS contact settings (pair style arguments and ``property/global`` tables) from SI inputs.

Atom type 1 is the grain, type 2 every wall (domain walls and barrier), so each
``peratomtypepair`` table is 2 x 2: entry (1,1) is particle-particle, (1,2) = (2,1) is
particle-wall, and (2,2) is never used by a contact but must be present.

The deck template ``templates/partials/contact.j2`` renders what :func:`contact_settings` returns,
and the ``verify`` benchmarks use the same function, so the law checked against theory is the law
the studies run.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from slitflow import physics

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


@dataclass(frozen=True)
class Property:
    """One ``fix property/global`` line: ``name`` with ``style`` and numeric values."""

    name: str
    style: str  # "peratomtype", "peratomtypepair" or "scalar"
    values: tuple[float, ...]


@dataclass(frozen=True)
class ContactSettings:
    """What the templates need: the ``pair_style gran`` arguments and the property tables."""

    models: str
    keywords: str
    properties: tuple[Property, ...]
    derived: dict = field(default_factory=dict)


def _pair_table(pp: float, pw: float) -> tuple[float, ...]:
    return (pp, pw, pw, pw)


def _corrected(pair: physics.ContactPair, restitution: float, dt: float, td: float):
    """``pair`` with the damping that gives ``restitution`` in the discrete contact at ``dt``
    (:mod:`slitflow.kernel.restitution`), and the record of the correction."""
    from dataclasses import replace

    from slitflow.kernel.restitution import damping_correction

    record = damping_correction(pair.kn, pair.m_eff, restitution, dt)
    gn = record["gamma_n"]
    return replace(pair, gamma_n=gn, gamma_t=gn * td), record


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
    radius = 0.5 * c.diameter
    props: list[Property] = []
    derived: dict = {"mass": mass, "radius": radius}
    if c.model == "hooke":
        td = 1.0 if c.tangential_damping else 0.0
        pp = physics.hooke_pair(mass, radius, c.kn, c.kt, c.restitution_pp, wall=False,
                                tangential_damping_ratio=td)
        pw = physics.hooke_pair(mass, radius, c.kn, c.kt, c.restitution_pw, wall=True,
                                tangential_damping_ratio=td)
        if c.timestep is not None:
            pp, derived["restitution_correction_pp"] = _corrected(pp, c.restitution_pp,
                                                                  c.timestep, td)
            pw, derived["restitution_correction_pw"] = _corrected(pw, c.restitution_pw,
                                                                  c.timestep, td)
        derived["particle_particle"] = pp.as_dict()
        derived["particle_wall"] = pw.as_dict()
        props += [
            Property("kn", "peratomtypepair", _pair_table(c.kn, c.kn)),
            Property("kt", "peratomtypepair", _pair_table(c.kt, c.kt)),
            Property("gamman", "peratomtypepair", _pair_table(pp.gamma_n, pw.gamma_n)),
            Property("gammat", "peratomtypepair", _pair_table(pp.gamma_t, pw.gamma_t)),
        ]
        normal = "hooke/stiffness"
    else:
        props += [
            Property("youngsModulus", "peratomtype", (c.youngs_modulus, c.wall_youngs_modulus)),
            Property("poissonsRatio", "peratomtype", (c.poisson_ratio, c.wall_poisson_ratio)),
            Property("coefficientRestitution", "peratomtypepair",
                     _pair_table(c.restitution_pp, c.restitution_pw)),
        ]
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
        normal = "hertz"
    props.append(Property("coefficientFriction", "peratomtypepair",
                          _pair_table(c.friction_pp, c.friction_pw)))
    if c.rolling != "off":
        props.append(Property("coefficientRollingFriction", "peratomtypepair",
                              _pair_table(c.rolling_friction_pp, c.rolling_friction_pw)))
    if c.rolling in ("epsd", "epsd3"):
        props.append(Property("coefficientRollingViscousDamping", "peratomtypepair",
                              _pair_table(c.rolling_viscous_damping, c.rolling_viscous_damping)))
    if c.rolling == "epsd3":
        # LIGGGHTS 3.8 reads a scalar "rollingStiffness", not the manual's "coeffRollingStiffness".
        props.append(Property("rollingStiffness", "scalar", (c.rolling_stiffness,)))
    models = f"model {normal} tangential history"
    if c.rolling != "off":
        models += f" rolling_friction {c.rolling}"
    # pair_style takes the keywords right after the models; fix wall/gran only after its
    # "primitive"/"mesh" arguments (LIGGGHTS 3.8 rejects them earlier), hence two strings.
    keywords = (f"tangential_damping {'on' if c.tangential_damping else 'off'}"
                f" limitForce {'on' if c.limit_force else 'off'}")
    return ContactSettings(models=models, keywords=keywords, properties=tuple(props),
                           derived=derived)
