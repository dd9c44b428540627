"""The verification benchmarks: set-ups, theory and the quantities compared.

Chung & Ooi (2011), *Benchmark tests for verifying discrete element modelling codes at particle
impact level*, Granular Matter 13:643-656, tests 1, 2, 3 and 6, and the paper's own linear law
(Table 1: kN = 1e6 N/m, kS = 2/7 kN, e = 0.2, mu = 0.577, mu_r = 0.0678 / 0.1356, D = 0.1 m,
rho = 2500 kg/m3) in sliding, rolling and spinning tests on a plane and in a static column of
stacked spheres.

One module per benchmark (two for the elastic impacts, which share one module), each
registering itself in :data:`BENCHMARKS` (:mod:`.base`); the set-ups they share are in
:mod:`.setups`. :data:`MODULES` fixes the order ``slitflow verify`` runs and reports them in.
(The package is the verification suite; the repository's ``benchmarks/`` folder is something
else: speed and cost runs.)
"""

from __future__ import annotations

from slitflow.verify.suite.base import BENCHMARKS, MODULES, Benchmark, Result, register

__all__ = ["BENCHMARKS", "MODULES", "Benchmark", "Result", "register"]
