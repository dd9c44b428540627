"""Contact-law arithmetic shared by deck rendering, the reference kernel and the tests, and the
one gravity constant (:data:`GRAVITY`).

Everything here is SI. The formulas are the ones LIGGGHTS 3.8 uses, so that a value derived
here and written into a deck reproduces the intended restitution and contact time:

* Linear spring-dashpot (``model hooke/stiffness``, ``absolute_damping off``): the normal force is
  ``F_n = k_n d - gamma_n m_eff v_n`` (LIGGGHTS manual, *gran model hooke/stiffness*), i.e. a
  damped harmonic oscillator of natural frequency ``w0 = sqrt(k_n / m_eff)``. Its closed-form
  solution (Luding 2008, *Introduction to discrete element methods*, Eur. J. Env. Civ. Eng.
  12:785-826, Sect. 2.2) gives the damping ratio for a restitution ``e``

      zeta = -ln(e) / sqrt(pi^2 + ln(e)^2),

  so ``gamma_n = 2 zeta w0`` (units 1/s, because LIGGGHTS multiplies by ``m_eff``), the contact
  time ``t_c = pi / (w0 sqrt(1 - zeta^2))`` and ``e = exp(-zeta w0 t_c)``.
* Hertz (``model hertz``): ``k_n = 4/3 Y* sqrt(R* d)``; the elastic contact time of an impact at
  speed ``v`` is ``t_c = 2.868 (m*^2 / (R* Y*^2 v))^(1/5)`` (Johnson 1985, *Contact Mechanics*,
  Eq. 11.24) and the Rayleigh time ``t_R = pi R sqrt(rho/G) / (0.1631 nu + 0.8766)`` (Li, Xu &
  Thornton 2005, Powder Technol. 160:219-228).

A wall is a body of infinite mass and radius, which is why the effective mass of a particle-wall
contact is the particle mass and ``R*`` is the particle radius.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

#: Standard gravity [m/s2]: the magnitude of every deck's ``fix gravity`` and the g of every
#: formula in the metrics, the verification set-ups and the pictures' speed scale.
GRAVITY = 9.81


def sphere_mass(diameter: float, density: float) -> float:
    """Mass of a sphere [kg] of ``diameter`` [m] and ``density`` [kg/m3]."""
    return density * math.pi * diameter**3 / 6.0


def sphere_inertia(diameter: float, density: float) -> float:
    """Moment of inertia [kg m2] of a solid sphere about a diameter: 2/5 m r^2."""
    return 0.4 * sphere_mass(diameter, density) * (0.5 * diameter) ** 2


def effective_mass(m1: float, m2: float | None) -> float:
    """Reduced mass m1 m2 / (m1 + m2) [kg]; ``m2=None`` stands for a wall (infinite mass)."""
    if m2 is None:
        return m1
    return m1 * m2 / (m1 + m2)


def effective_radius(r1: float, r2: float | None) -> float:
    """Reduced radius r1 r2 / (r1 + r2) [m]; ``r2=None`` stands for a plane. This is also the
    rolling radius A_r of the paper's Eq. 1."""
    if r2 is None:
        return r1
    return r1 * r2 / (r1 + r2)


def damping_ratio(restitution: float) -> float:
    """Damping ratio zeta of the linear spring-dashpot that yields ``restitution`` (Luding 2008)."""
    if not 0.0 < restitution <= 1.0:
        raise ValueError(f"restitution must be in (0, 1], got {restitution}")
    if restitution == 1.0:
        return 0.0
    ln_e = math.log(restitution)
    return -ln_e / math.sqrt(math.pi**2 + ln_e**2)


def hooke_gamma(kn: float, m_eff: float, restitution: float) -> float:
    """``gamman`` [1/s] for LIGGGHTS' hooke/stiffness (damping coefficient per unit m_eff)."""
    return 2.0 * damping_ratio(restitution) * math.sqrt(kn / m_eff)


def hooke_contact_time(kn: float, m_eff: float, restitution: float) -> float:
    """Duration [s] of a linear spring-dashpot contact (half period of the damped oscillator)."""
    zeta = damping_ratio(restitution)
    return math.pi / (math.sqrt(kn / m_eff) * math.sqrt(1.0 - zeta**2))


def hooke_restitution(kn: float, m_eff: float, gamma_n: float) -> float:
    """Inverse of :func:`hooke_gamma`: restitution of a linear contact with ``gamma_n`` [1/s]."""
    w0 = math.sqrt(kn / m_eff)
    zeta = gamma_n / (2.0 * w0)
    if zeta >= 1.0:
        return 0.0
    return math.exp(-zeta * math.pi / math.sqrt(1.0 - zeta**2))


def effective_youngs(y1: float, nu1: float, y2: float | None, nu2: float | None) -> float:
    """Y* = 1 / ((1-nu1^2)/Y1 + (1-nu2^2)/Y2) [Pa]; ``y2=None`` is a rigid wall."""
    inv = (1.0 - nu1**2) / y1
    if y2 is not None:
        inv += (1.0 - nu2**2) / y2
    return 1.0 / inv


def hertz_contact_time(m_eff: float, r_eff: float, y_eff: float, speed: float) -> float:
    """Elastic Hertz impact duration [s] at normal approach ``speed`` [m/s] (Johnson 1985)."""
    return 2.868 * (m_eff**2 / (r_eff * y_eff**2 * speed)) ** 0.2


def hertz_max_overlap(m_eff: float, r_eff: float, y_eff: float, speed: float) -> float:
    """Peak overlap [m] of an elastic Hertz impact: (15 m* v^2 / (16 Y* sqrt(R*)))^(2/5)."""
    return (15.0 * m_eff * speed**2 / (16.0 * y_eff * math.sqrt(r_eff))) ** 0.4


def hertz_max_force(m_eff: float, r_eff: float, y_eff: float, speed: float) -> float:
    """Peak force [N] of an elastic Hertz impact: 4/3 Y* sqrt(R*) d_max^(3/2)."""
    d = hertz_max_overlap(m_eff, r_eff, y_eff, speed)
    return 4.0 / 3.0 * y_eff * math.sqrt(r_eff) * d**1.5


def rayleigh_time(diameter: float, density: float, youngs: float, poisson: float) -> float:
    """Rayleigh wave time [s] across a particle (Li, Xu & Thornton 2005)."""
    shear = youngs / (2.0 * (1.0 + poisson))
    r = 0.5 * diameter
    return math.pi * r * math.sqrt(density / shear) / (0.1631 * poisson + 0.8766)


@dataclass(frozen=True)
class ContactPair:
    """Derived quantities of one contact kind (particle-particle or particle-wall)."""

    m_eff: float
    r_eff: float
    kn: float
    kt: float
    gamma_n: float
    gamma_t: float
    contact_time: float

    def as_dict(self) -> dict[str, float]:
        return asdict(self)


def hooke_pair(
    mass: float,
    radius: float,
    kn: float,
    kt: float,
    restitution: float,
    wall: bool,
    tangential_damping_ratio: float = 1.0,
) -> ContactPair:
    """Linear contact between two equal grains (``wall=False``) or a grain and a wall."""
    m_eff = effective_mass(mass, None if wall else mass)
    r_eff = effective_radius(radius, None if wall else radius)
    gn = hooke_gamma(kn, m_eff, restitution)
    return ContactPair(
        m_eff=m_eff,
        r_eff=r_eff,
        kn=kn,
        kt=kt,
        gamma_n=gn,
        gamma_t=gn * tangential_damping_ratio,
        contact_time=hooke_contact_time(kn, m_eff, restitution),
    )
