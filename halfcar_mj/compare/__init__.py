"""Controller comparison on one scenario, with the seed paper's claims.

===========  ==============================================================
module       what
===========  ==============================================================
``run``      :func:`compare` (returns a :class:`Comparison`), the renderer call
``claims``   the seed's claims: when they apply, noise floors, verdicts
``extra``    per-run numbers the claims need beyond ``metrics.summary``
``plant``    linear against nonlinear plant: the linear twin, the change table
``plots``    the report's four figures
``write``    CSV, ``metrics.json``, ``report.md`` and the report folder
===========  ==============================================================
"""

from halfcar_mj.compare.claims import Claim, applicability, seed_claims
from halfcar_mj.compare.extra import extra_metrics
from halfcar_mj.compare.run import DEFAULT_CONTROLLERS, TUNED_LABEL, Comparison, compare
from halfcar_mj.compare.write import CSV_COLUMNS, previous_files, write_report

__all__ = ["compare", "Comparison", "Claim", "seed_claims", "applicability", "extra_metrics",
           "write_report", "previous_files", "CSV_COLUMNS", "DEFAULT_CONTROLLERS",
           "TUNED_LABEL"]
