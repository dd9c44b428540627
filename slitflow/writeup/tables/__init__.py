"""The write-ups' larger tables, each a function of the archives returning Markdown.

One module per table: ``halt_form`` (the paper cases under the two halt forms), ``graded``
(the graded study beside its monodisperse counterparts), ``design_cells`` (the design
replicates cell by cell and the fits of the two clogging readings), ``fidelity`` (the tables
of the archive and fidelity sections), ``case_series`` the values a finding quotes from a
case file beyond its metrics row, ``design_numbers`` (the numbers of ``docs/design.md``
from the case files, and its per-slope tables), ``design_flow`` (the design-flow archive's
free-field flows, barrier cases and momentum fits), ``design_volume`` (its inlet-Fr-5 cases
beside the event-volume sweep's), ``design_stiff`` (the contact-stiffness
sensitivity run beside its Table-1 cases), ``design_flow_reps`` (the inflow replicates,
S/D 3 at inlet Fr 5 and S/D 5 at inlet Fr 14, seed by seed), ``replicates`` (the
replicate runs seed by seed, the runs the end time stopped, the covariate model refitted)
and ``two_slits`` (the two-slit barriers beside one slit of S and one of S/2). A template
calls them as ``tables.halt_form(A)`` or ``tables.replicates.replicate_table(A)``.
"""

from slitflow.writeup.tables import case_series as case_series
from slitflow.writeup.tables import design_cost as design_cost
from slitflow.writeup.tables import design_flow as design_flow
from slitflow.writeup.tables import design_flow_reps as design_flow_reps
from slitflow.writeup.tables import design_numbers as design_numbers
from slitflow.writeup.tables import design_stiff as design_stiff
from slitflow.writeup.tables import design_volume as design_volume
from slitflow.writeup.tables import fidelity as fidelity
from slitflow.writeup.tables import findings_4_9 as findings_4_9
from slitflow.writeup.tables import replicates as replicates
from slitflow.writeup.tables import two_slits as two_slits
from slitflow.writeup.tables.design_cells import design_cells, design_fits
from slitflow.writeup.tables.graded import graded
from slitflow.writeup.tables.halt_form import halt_form
from slitflow.writeup.tables.markdown import markdown_table

__all__ = ["design_cells", "design_fits", "graded", "halt_form", "markdown_table"]
