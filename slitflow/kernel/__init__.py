"""slitflow's reference DEM contact kernel: pure numpy, readable, vectorised over contacts.

It implements the contact laws slitflow configures in LIGGGHTS 3.8 (linear spring-dashpot and
Hertz normal laws, history tangential spring with Coulomb cap, CDT / EPSD / EPSD2 / EPSD3
rolling resistance) and LIGGGHTS' ``nve/sphere`` integrator, so that ``slitflow verify`` can
check LIGGGHTS and the paper's equations against an independent, inspectable implementation.
See ``docs/contact-laws.md``.
"""

from slitflow.kernel.geometry import Plane, Triangle
from slitflow.kernel.laws import ContactLaw, law_from_settings
from slitflow.kernel.simulation import Simulation

__all__ = ["ContactLaw", "Plane", "Simulation", "Triangle", "law_from_settings"]
