"""The design of a contact-transition law for a rig (docs/robust-law.md): a seeded search over
law families inside the structure of Fig. 2, and the evaluation of a law over the stability
map, the constraints and the Monte Carlo of the rig's spread, all through
:func:`contact_rs.sweep` (deterministic whatever the thread count or the executor).

The command line, from the clone: ``python -m contact_rs.design {search,evaluate,figures}``
(``--write`` / ``--check`` the generated blocks of docs/robust-law.md).

The modules, one job each:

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

Nothing here needs more than numpy to import; matplotlib is imported only by the figures.
"""

from __future__ import annotations

from .candidates import Candidate
from .constraints import FiguresOfMerit, evaluate_constraints, velocity_reference
from .laws import ETA, configurations
from .montecarlo import mc_draws, monte_carlo
from .stability_map import MapPoint, MapResult, at_point, evaluate_map, map_points

__all__ = [
    "ETA",
    "Candidate",
    "FiguresOfMerit",
    "MapPoint",
    "MapResult",
    "at_point",
    "configurations",
    "evaluate_constraints",
    "evaluate_map",
    "map_points",
    "mc_draws",
    "monte_carlo",
    "velocity_reference",
]
