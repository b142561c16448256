"""The design of a contact-transition law for a rig (docs/robust-law.md): a seeded search over
law families inside the structure of Fig. 2, and the evaluation of a law over the stability
map, the constraints and the Monte Carlo of the rig's spread, all through
:func:`contact_rs.sweep` (deterministic whatever the thread count or the executor).

For a rig of your own (a :class:`contact_rs.Scenario` with its inertia, link, amplifier,
sensors and command range)::

    import contact_rs as cr
    from contact_rs import design as crd

    rig = cr.Scenario.robust("steel", inertia=0.003)        # a heavier link
    d = crd.design(rig, ["sponge", "cardboard", "steel"])   # minutes; budget="tiny": seconds
    d.law                                                   # the rig with the law found
    d.evaluation.map, d.evaluation.monte_carlo              # its map (against the bound), MC
    crd.evaluate(d.law, held_out=crd.MapSpec.held_out())    # any law, on any map

:func:`design` and :func:`evaluate` return typed results (:mod:`~contact_rs.design.results`)
with a readable ``repr``, ``to_rows()`` and ``to_table()``; bad arguments raise
``ValueError`` subclasses of :mod:`contact_rs.exceptions` naming the argument.

The command line, from the clone: ``python -m contact_rs.design {search,evaluate,figures}``
(``--write`` / ``--check`` the generated blocks of docs/robust-law.md).

The modules, one job each:

- :mod:`~contact_rs.design.api` - :func:`design` and :func:`evaluate`;
- :mod:`~contact_rs.design.results` - their results;
- :mod:`~contact_rs.design.candidates` - the law families and the search's product designs;
- :mod:`~contact_rs.design.constraints` - the figures of merit and their limits;
- :mod:`~contact_rs.design.stability_map` - the map's points and the laws' results there;
- :mod:`~contact_rs.design.montecarlo` - the rig's spread;
- :mod:`~contact_rs.design.search` - the seeded search;
- :mod:`~contact_rs.design.laws` - the laws compared (eq. (24), eq. (15), the preset);
- :mod:`~contact_rs.design.report`, :mod:`~contact_rs.design.timing`,
  :mod:`~contact_rs.design.tables` - the document's tables;
- :mod:`~contact_rs.design.document` - the generated blocks of docs/robust-law.md;
- :mod:`~contact_rs.design.figures` - the figures (matplotlib, the ``design`` extra).

Nothing here needs more than numpy to import: tqdm (the progress bars), scipy (the bound) and
matplotlib (the figures) come with the ``design`` extra and are imported only when used.
"""

from __future__ import annotations

from .api import design, evaluate, spec_of
from .candidates import Candidate
from .constraints import PROJECT, FiguresOfMerit, Spec, evaluate_constraints, velocity_reference
from .laws import ETA, configurations
from .montecarlo import mc_draws, monte_carlo
from .results import Design, Evaluation, MapReport, MapSpec, MonteCarloReport, NominalReport
from .search import FULL, QUICK, TINY, Budget
from .stability_map import MapPoint, MapResult, at_point, evaluate_map, map_points

__all__ = [
    "ETA",
    "FULL",
    "PROJECT",
    "QUICK",
    "TINY",
    "Budget",
    "Candidate",
    "Design",
    "Evaluation",
    "FiguresOfMerit",
    "MapPoint",
    "MapReport",
    "MapResult",
    "MapSpec",
    "MonteCarloReport",
    "NominalReport",
    "Spec",
    "at_point",
    "configurations",
    "design",
    "evaluate",
    "evaluate_constraints",
    "evaluate_map",
    "map_points",
    "mc_draws",
    "monte_carlo",
    "spec_of",
    "velocity_reference",
]
